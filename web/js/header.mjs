// The header (connection, role and take-over, mode, fault, STOP) and the banners under it
// (offline and reconnecting, viewer, fault), plus the operator-only state of every
// `.needs-operator` control on the page.
//
// STOP is above everything: the button, Esc and the space bar send `estop` whatever dialog,
// toast or page is showing, for the operator and for viewers alike (the station lets every
// client stop; only the operator can reset the fault). STOP also cancels open dialogs. The
// space bar stops unless the focus is in a text field (where it types a space); it never
// activates the focused button, so a habitual space for STOP cannot confirm a dialog.
import { cancelAllDialogs } from './confirm_dialog.mjs';
import { $, $$, esc, setHidden, setText } from './dom.mjs';
import { onFrame } from './frame_loop.mjs';
import { reportRefusal, toast } from './toast.mjs';

// Fields where the space bar types: it does not stop there (Esc still does).
const typesSpace = (target) =>
  target?.isContentEditable || target?.tagName === 'TEXTAREA' ||
  (target?.tagName === 'INPUT' && !['button', 'checkbox', 'radio', 'range', 'submit', 'reset', 'color', 'file']
    .includes(target.type));

export function setupHeader(connection, model) {
  const conn = $('#hdr-connection');
  const role = $('#hdr-role');
  const take = $('#hdr-take');
  const mode = $('#hdr-mode');
  const fault = $('#hdr-fault');
  const stop = $('#hdr-stop');
  const offline = $('#banner-offline');
  const viewer = $('#banner-viewer');
  const faultBanner = $('#banner-fault');

  const estop = () => {
    cancelAllDialogs();
    connection.send('estop').then(() => toast('STOP: damped stop engaged', 'ok'))
      .catch((e) => reportRefusal('STOP', e));
  };
  stop.addEventListener('click', estop);
  // Capture phase on the window: before any other handler, whatever has the focus.
  window.addEventListener('keydown', (e) => {
    const space = e.key === ' ' || e.code === 'Space';
    if (e.key !== 'Escape' && !(space && !typesSpace(e.target))) return;
    if (e.ctrlKey || e.metaKey || e.altKey) return;
    e.preventDefault();
    e.stopImmediatePropagation();
    if (!e.repeat) estop();
  }, { capture: true });
  // A space released on a focused button would click it: it was a STOP, not a click.
  window.addEventListener('keyup', (e) => {
    if ((e.key === ' ' || e.code === 'Space') && !typesSpace(e.target)) {
      e.preventDefault();
      e.stopImmediatePropagation();
    }
  }, { capture: true });
  take.addEventListener('click', () => {
    connection.send('take_control').then(() => toast('You are the operator now', 'ok'))
      .catch((e) => reportRefusal('Take control', e));
  });

  let wasOpen = false;
  connection.addEventListener('status', ({ detail }) => {
    const open = detail.status === 'open';
    conn.className = `pill ${open ? 'ok' : detail.status === 'closed' ? 'bad' : 'wait'}`;
    setText(conn.lastElementChild, open ? 'connected' : detail.status === 'closed' ? 'offline' : 'connecting');
    document.body.classList.toggle('offline', !open);
    stop.disabled = !open;
    stop.title = open ? 'damped stop of all motion (Esc or space)' : 'not connected: STOP cannot reach the station';
    if (open) {
      setHidden(offline, true);
      if (wasOpen) toast('Reconnected to the station', 'ok');
      wasOpen = true;
    } else if (detail.status === 'closed') {
      offline.textContent = connection.everConnected
        ? `Connection to the station lost — reconnecting (attempt ${detail.attempt})… The pose and the 3D view show the last known state; commands and STOP cannot reach the robot until it is back.`
        : `Cannot reach the station — retrying (attempt ${detail.attempt})…`;
      setHidden(offline, false);
      setText(mode, '–');
      mode.dataset.mode = '';
    }
    updateRole();
  });

  const updateRole = () => {
    const operator = model.isOperator;
    setText(role.firstElementChild, operator ? 'operator' : 'viewer');
    role.className = `pill ${operator ? 'ok' : ''}`;
    role.title = operator ? 'this browser holds the operator lease' : 'this browser watches (and may STOP)';
    setHidden(take, operator || !model.hasToken || !connection.open);
    // Operator-only controls sit in <fieldset class="needs-operator">: disabling the fieldset
    // disables every control inside it, also those a page adds later.
    for (const node of $$('.needs-operator')) node.disabled = !operator;
    document.body.classList.toggle('is-operator', operator);
    if (!connection.open || operator) {
      setHidden(viewer, true);
    } else if (!model.hasToken) {
      viewer.innerHTML = '<span><b>Viewer.</b> You can watch and STOP, but not command the robot. To operate it, open the ' +
        'address that <code>krhr</code> printed at start (it carries <code>?token=…</code>), or ask the operator for it.</span>';
      setHidden(viewer, false);
    } else {
      viewer.innerHTML = model.otherOperator
        ? '<span><b>Viewer.</b> Another client is the operator. You can watch and STOP.</span> <button class="small primary" data-take>Take control</button>'
        : '<span><b>Viewer.</b> Nobody is the operator now.</span> <button class="small primary" data-take>Take control</button>';
      viewer.querySelector('[data-take]').onclick = () => take.click();
      setHidden(viewer, false);
    }
  };
  model.addEventListener('role', updateRole);
  model.addEventListener('hello', updateRole);
  let lastRole = model.role;
  model.addEventListener('role', () => {
    if (lastRole === 'operator' && model.role === 'viewer' && connection.open && model.leaseHolder) {
      toast('Another client took control: this browser is a viewer now', 'error');
    }
    lastRole = model.role;
  });
  model.addEventListener('event', ({ detail: e }) => {
    if (e.kind === 'fault') toast(`Fault ${e.code}: ${e.text}`, 'error');
  });

  onFrame((s) => {
    if (!s) return;
    setText(mode, s.mode);
    if (mode.dataset.mode !== s.mode) mode.dataset.mode = s.mode;
    // The pill is short (the banner under the header says it all), so STOP never moves.
    const f = s.mode === 'fault' && s.fault ? `fault ${s.fault.code}: ${s.fault.text}` : '';
    setHidden(fault, !f);
    setText(fault, f ? `fault ${s.fault.code}` : '');
    fault.title = s.fault?.detail ? `${f} — ${s.fault.detail}` : f;
    const key = f ? `${s.fault.code}|${s.fault.detail ?? ''}` : '';
    if (f && faultBanner.dataset.key !== key) {
      faultBanner.dataset.key = key;
      faultBanner.innerHTML = `<span><b>Fault ${esc(s.fault.code)}:</b> ${esc(s.fault.text)}` +
        `${s.fault.detail ? ` — <b>${esc(s.fault.detail)}</b>` : ''}. The robot is in a damped stop. ` +
        'Make the situation safe, then reset the fault (Operate page); it returns to hold where it is.</span>';
    }
    if (!f) faultBanner.dataset.key = '';
    setHidden(faultBanner, !f);
  });
  updateRole();
}
