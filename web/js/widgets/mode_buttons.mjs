// Mode switch (disabled / hold / guide) and fault reset. The server validates every transition
// and says why it refuses one; the current mode is highlighted from the live state.
import { confirmDialog } from '../confirm_dialog.mjs';
import { setHidden, setText } from '../dom.mjs';
import { reportRefusal, toast } from '../toast.mjs';

const MODES = [
  { mode: 'disabled', label: 'Disable', title: 'power stages off (the platform sinks: no brakes)' },
  { mode: 'hold', label: 'Hold', title: 'joint impedance around the reference' },
  { mode: 'guide', label: 'Guide', title: 'hand-guiding: move the platform by hand (only from hold)' },
];

export class ModeButtons {
  constructor(root, connection) {
    this.connection = connection;
    root.innerHTML = `
      <div class="segmented" data-ref="modes">${MODES.map((m) =>
        `<button type="button" data-mode="${m.mode}" title="${m.title}">${m.label}</button>`).join('')}</div>
      <div class="row" data-ref="fault" style="margin-top:10px" hidden>
        <span class="badge fault">fault</span><span data-ref="faultText"></span>
        <button type="button" class="primary small" data-ref="reset" style="margin-left:auto">Reset fault</button>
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
          .catch((e) => reportRefusal(`Mode ${b.dataset.mode}`, e));
      });
    }
    root.querySelector('[data-ref="reset"]').addEventListener('click', () => {
      connection.send('reset_fault').then(() => toast('Fault reset: back to hold', 'ok'))
        .catch((e) => reportRefusal('Reset fault', e));
    });
  }

  update(state) {
    this.mode = state.mode;
    for (const b of this.buttons) b.classList.toggle('current', b.dataset.mode === state.mode);
    const fault = state.mode === 'fault';
    setHidden(this.faultRow, !fault);
    if (fault) setText(this.faultText, state.fault ? `${state.fault.code}: ${state.fault.text}` : 'latched');
  }
}
