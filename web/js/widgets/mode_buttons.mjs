// Mode switch (disabled / hold / guide) and fault reset. The server validates every transition
// and says why it refuses one; the buttons a transition cannot be made to are disabled (in
// fault only the reset, Guide only from hold), with the reason in their title.
import { confirmDialog } from '../confirm_dialog.mjs';
import { setHidden, setText } from '../dom.mjs';
import { reportRefusal, toast } from '../toast.mjs';

const MODES = [
  { mode: 'disabled', label: 'Disable', title: 'power stages off (the platform sinks: no brakes)' },
  { mode: 'hold', label: 'Hold', title: 'joint impedance around the reference' },
  { mode: 'guide', label: 'Guide', title: 'hand-guiding: move the platform by hand (only from hold)' },
];

// Why the robot cannot go from `from` to `to` now ('' when it can).
function blockedReason(from, to) {
  if (from === 'fault') return 'in fault: reset the fault first';
  if (to === 'guide' && from !== 'hold' && from !== 'guide') return 'guide starts from hold';
  if ((from === 'jog' || from === 'playback') && to !== 'hold') return `${from} is running: stop it first`;
  return '';
}

export class ModeButtons {
  constructor(root, connection) {
    this.connection = connection;
    this.mode = '';
    root.innerHTML = `
      <div class="segmented" data-ref="modes">${MODES.map((m) =>
        `<button type="button" data-mode="${m.mode}" title="${m.title}">${m.label}</button>`).join('')}</div>
      <div class="row fault-row" data-ref="fault" hidden>
        <span class="badge fault">fault</span><span data-ref="faultText"></span>
        <button type="button" class="primary small" data-ref="reset">Reset fault</button>
      </div>`;
    this.buttons = [...root.querySelectorAll('[data-mode]')];
    this.faultRow = root.querySelector('[data-ref="fault"]');
    this.faultText = root.querySelector('[data-ref="faultText"]');
    for (const b of this.buttons) {
      b.addEventListener('click', async () => {
        // The robot has no brakes: disabling lets the platform sink. Ask first.
        if (b.dataset.mode === 'disabled' && this.mode !== 'disabled' && !(await confirmDialog({
          title: 'Disable the drives?', ok: 'Disable', danger: true,
          html: '<p>The power stages switch off. The robot has no brakes: <b>the platform sinks under its own weight</b>. Support it first.</p>',
        }))) return;
        connection.send('set_mode', { mode: b.dataset.mode })
          .then(() => toast(`Mode: ${b.dataset.mode}`, 'ok'))
          .catch((e) => reportRefusal(`Switching to ${b.dataset.mode}`, e));
      });
    }
    root.querySelector('[data-ref="reset"]').addEventListener('click', () => {
      connection.send('reset_fault').then(() => toast('Fault reset: back to hold', 'ok'))
        .catch((e) => reportRefusal('Resetting the fault', e));
    });
  }

  update(state) {
    if (state.mode === this.mode && state.mode !== 'fault') return;
    this.mode = state.mode;
    for (const b of this.buttons) {
      b.classList.toggle('current', b.dataset.mode === state.mode);
      const reason = b.dataset.mode === state.mode ? '' : blockedReason(state.mode, b.dataset.mode);
      b.classList.toggle('blocked', Boolean(reason));
      b.disabled = Boolean(reason);
      b.title = reason ? `${MODES.find((m) => m.mode === b.dataset.mode).title} — not now: ${reason}`
        : MODES.find((m) => m.mode === b.dataset.mode).title;
    }
    const fault = state.mode === 'fault';
    setHidden(this.faultRow, !fault);
    if (fault) {
      const f = state.fault;
      setText(this.faultText, f ? `${f.code}: ${f.text}${f.detail ? ` — ${f.detail}` : ''}` : 'latched');
    }
  }
}
