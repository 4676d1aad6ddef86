// The header (connection, role and take-over, mode, fault, STOP) and the banners under it
// (offline and reconnecting, viewer, fault), plus the operator-only state of every
// `.needs-operator` control on the page.
import { $, $$, esc, setHidden, setText, typingInto } from './dom.mjs';
import { onFrame } from './frame_loop.mjs';
import { reportRefusal, toast } from './toast.mjs';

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
    connection.send('estop').then(() => toast('Stop: damped stop engaged', 'ok'))
      .catch((e) => reportRefusal('Stop', e));
  };
  stop.addEventListener('click', estop);
  document.addEventListener('keydown', (e) => {
    if (e.key === 'Escape' && !e.defaultPrevented && !document.querySelector('dialog[open]') &&
        !typingInto(e.target) && model.isOperator) {
      estop();
    }
  });
  take.addEventListener('click', () => {
    connection.send('take_control').then(() => toast('You are the operator now', 'ok'))
      .catch((e) => reportRefusal('Take control', e));
  });

  let wasOpen = false;
  connection.addEventListener('status', ({ detail }) => {
    const open = detail.status === 'open';
    conn.className = `pill ${open ? 'ok' : detail.status === 'closed' ? 'bad' : 'wait'}`;
    setText(conn.lastElementChild, open ? 'connected' : detail.status === 'closed' ? 'offline' : 'connecting');
    if (open) {
      setHidden(offline, true);
      if (wasOpen) toast('Reconnected to the station', 'ok');
      wasOpen = true;
    } else if (detail.status === 'closed') {
      offline.textContent = connection.everConnected
        ? `Connection to the station lost — reconnecting (attempt ${detail.attempt})… Commands are not possible until it is back.`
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
    role.title = operator ? 'this browser holds the operator lease' : 'this browser only watches';
    setHidden(take, operator || !model.hasToken || !connection.open);
    // Operator-only controls sit in <fieldset class="needs-operator">: disabling the fieldset
    // disables every control inside it, also those a page adds later.
    for (const node of $$('.needs-operator')) node.disabled = !operator;
    document.body.classList.toggle('is-operator', operator);
    if (!connection.open || operator) {
      setHidden(viewer, true);
    } else if (!model.hasToken) {
      viewer.innerHTML = '<b>Viewer.</b> You can watch but not command the robot. To operate it, open the ' +
        'URL that <code>krhr</code> printed at start (it carries <code>?token=…</code>), or ask the operator for it.';
      setHidden(viewer, false);
    } else {
      viewer.innerHTML = '<b>Viewer.</b> Another client holds the operator lease. ' +
        '<button class="small primary" data-take>Take control</button>';
      viewer.querySelector('[data-take]').onclick = () => take.click();
      setHidden(viewer, false);
    }
  };
  model.addEventListener('role', updateRole);
  model.addEventListener('hello', updateRole);
  model.addEventListener('event', ({ detail: e }) => {
    if (e.kind === 'lease' && e.role === 'viewer' && e.holder) toast(`Operator lease taken over: ${e.text}`, 'error');
    if (e.kind === 'fault') toast(`Fault ${e.code}: ${e.text}`, 'error');
  });

  onFrame((s) => {
    if (!s) return;
    setText(mode, s.mode);
    if (mode.dataset.mode !== s.mode) mode.dataset.mode = s.mode;
    const f = s.mode === 'fault' && s.fault ? `fault ${s.fault.code}: ${s.fault.text}` : '';
    setHidden(fault, !f);
    setText(fault, f);
    fault.title = f;
    if (f && faultBanner.dataset.code !== String(s.fault.code)) {
      faultBanner.dataset.code = String(s.fault.code);
      faultBanner.innerHTML = `<b>Fault ${esc(s.fault.code)}:</b> ${esc(s.fault.text)}. The robot is in a damped stop. ` +
        'Make the situation safe, then reset the fault (Operate page).';
    }
    if (!f) faultBanner.dataset.code = '';
    setHidden(faultBanner, !f);
  });
  updateRole();
}
