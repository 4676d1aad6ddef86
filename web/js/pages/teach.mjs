// Teach: guide the robot by hand (or drag it in simulation), record waypoints, edit the list
// (every edit can be undone), save and load programs, see the path in 3D, play it back, move
// to its start hold-to-run. The program lives in the server (the "program" message after every
// change); this page shows it and sends the teach commands of the protocol. Unsaved edits are
// protected: New, Load and leaving the page ask first. Waypoints are numbered from 1 here and
// in every message; the protocol's indices start at 0.
import { choiceDialog } from '../confirm_dialog.mjs';
import { esc, mount, setHidden, setText, typingInto } from '../dom.mjs';
import { deg, mm, rpyOfQuat } from '../format.mjs';
import { onFrame } from '../frame_loop.mjs';
import { get } from '../rest.mjs';
import { RobotView } from '../robot_view.mjs';
import { attachSimHand } from '../sim_hand.mjs';
import { reportRefusal, toast } from '../toast.mjs';
import { holdToRun } from '../widgets/hold_to_run.mjs';
import { ModeButtons } from '../widgets/mode_buttons.mjs';

// Hold-to-run heartbeats: the server stops after 300 ms without one; every 50 ms leaves margin for
// a busy page.
const HEARTBEAT_MS = 50;
// Playback starts only this close to its first waypoint (the controller's play_start_tolerance).
const START_TOLERANCE_M = 0.005;
const START_TOLERANCE_RAD = 0.05;
// Playback states in which nothing runs (a finished path is idle until the next command).
const resting = (state) => state === 'idle' || state === 'finished';

// Distance (m) and angle (rad) from the measured pose to a waypoint.
function offsetTo(pose, w) {
  const d = Math.hypot(pose.p[0] - w.p[0], pose.p[1] - w.p[1], pose.p[2] - w.p[2]);
  const [a, b] = [pose.quat_wxyz, w.quat_wxyz];
  const dot = Math.min(1, Math.abs(a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3]));
  return { d, angle: 2 * Math.acos(dot) };
}

export class TeachPage {
  constructor(root, { connection, model }) {
    this.connection = connection;
    this.model = model;
    this.visible = false;
    this.playback = { state: 'idle', waypoint: -1, progress: 0, speed_scale: 1 };
    this.refs = mount(root, `
      <div class="layout teach">
        <div class="stack">
          <div class="card flush viewport teach-view" data-ref="viewport">
            <div class="overlay tl"><div class="glass"><b data-ref="progName">unsaved program</b>
              <span class="muted" data-ref="progState"></span>
              <div class="muted">path: purple tube, waypoints numbered, <span class="start-key">start green</span></div></div></div>
            <div class="overlay tr"><button type="button" class="small" data-ref="framePath" title="turn the camera to the taught path">Frame the path</button></div>
          </div>
          <div class="card"><div class="card-head"><h2>Waypoints</h2><span class="right"><span class="muted" data-ref="count">0</span>
              <fieldset class="needs-operator inline"><button type="button" class="small" data-ref="undo" disabled title="take back the last edit (Ctrl+Z)">Undo</button></fieldset></span></div>
            <fieldset class="needs-operator"><div class="table-scroll"><table class="wp-table">
              <thead><tr><th>#</th><th class="r">x mm</th><th class="r">y mm</th><th class="r">z mm</th>
                <th class="r">roll °</th><th class="r">pitch °</th><th class="r">yaw °</th><th class="r">grip mm</th><th>dwell s</th><th></th></tr></thead>
              <tbody data-ref="list"></tbody></table></div></fieldset></div>
        </div>
        <div class="stack">
          <div class="card"><div class="card-head"><h2>Guide and record</h2></div>
            <fieldset class="needs-operator">
              <div data-ref="modes"></div>
              <div class="row" style="margin-top:10px">
                <button type="button" class="primary" data-ref="record" title="record the current pose as a waypoint (W)">Record waypoint<kbd>W</kbd></button>
                <label class="inline" title="dwell of the new waypoint">dwell <input type="number" data-ref="dwell" min="0" step="0.1" value="0" style="width:64px"> s</label>
              </div>
            </fieldset>
            <p class="muted" style="margin:8px 0 0">Switch to <b>Guide</b>, move the platform by hand${''}
              <span data-ref="simNote" hidden>(or drag it in the 3D view)</span>, record each pose.</p></div>
          <div class="card"><div class="card-head"><h2>Program</h2></div>
            <fieldset class="needs-operator">
              <div class="row"><input type="text" data-ref="name" placeholder="program name" style="flex:1">
                <button type="button" data-ref="save">Save</button>
                <button type="button" data-ref="newProg" title="start an empty program">New</button></div>
              <div class="row" style="margin-top:8px"><select data-ref="programs" style="flex:1"><option value="">saved programs…</option></select>
                <button type="button" data-ref="load">Load</button></div>
            </fieldset></div>
          <div class="card"><div class="card-head"><h2>Playback</h2><span class="right muted num" data-ref="pbState">idle</span></div>
            <fieldset class="needs-operator">
              <div class="row">
                <button type="button" class="primary" data-ref="play">Play</button>
                <button type="button" data-ref="pause">Pause</button>
                <button type="button" data-ref="resume">Resume</button>
                <button type="button" data-ref="step" title="one segment">Step</button>
                <button type="button" class="danger" data-ref="stop">Stop</button>
              </div>
              <div class="row" style="margin-top:10px">
                <label class="inline" style="flex:1">speed <input type="range" min="0.05" max="1" step="0.05" value="1" data-ref="speed" style="flex:1"></label>
                <span class="num" data-ref="speedText" style="width:48px;text-align:right">100 %</span></div>
              <div class="progress" style="margin-top:10px"><div data-ref="progress"></div></div>
              <div class="to-start" data-ref="toStartBox">
                <button type="button" class="hold-run" data-ref="toStart" title="hold to move to the first waypoint at reduced speed">Move to start (hold)</button>
                <span class="muted" data-ref="toStartNote">the robot must be at waypoint 1 to play</span></div>
            </fieldset></div>
        </div>
      </div>`);
    const r = this.refs;
    this.modes = new ModeButtons(r.modes, connection);
    this.view = null;
    this.#wire();
    model.addEventListener('hello', (e) => {
      if (!this.view) {
        this.view = new RobotView(r.viewport, e.detail.robot ?? {});
        attachSimHand(this.view, connection, model);
      }
      setHidden(r.simNote, !e.detail.simulated);
      this.#renderProgram();
    });
    model.addEventListener('program', () => this.#renderProgram());
    // Leaving the page (reload, close, another address) with unsaved edits asks first.
    window.addEventListener('beforeunload', (e) => {
      if (!this.#unsaved) return;
      e.preventDefault();
      e.returnValue = '';
    });
    onFrame((s) => this.#frame(s));
  }

  show() {
    this.visible = true;
    this.pendingShow = true;
    this.#loadProgramList();
  }

  hide() {
    this.visible = false;
  }

  // Unsaved edits of the program this browser may lose (only the operator edits it).
  get #unsaved() {
    const prog = this.model.program;
    return Boolean(this.model.isOperator && prog && !prog.saved && prog.waypoints?.length);
  }

  #cmd(name, args = {}, what = name, ok = null) {
    return this.connection.send(name, args)
      .then((ack) => { if (ok) toast(ok, 'ok'); return ack; })
      .catch((e) => { reportRefusal(what, e); throw e; });
  }

  // Asks before discarding unsaved edits; resolves true to go on (saved or discarded).
  async #mayDiscard(doing) {
    if (!this.#unsaved) return true;
    const prog = this.model.program;
    const n = prog.waypoints.length;
    const name = prog.name || this.refs.name.value.trim();
    const choices = [{ value: 'cancel', label: 'Cancel' }, { value: 'discard', label: 'Discard changes', kind: 'danger' }];
    if (name) choices.push({ value: 'save', label: `Save as “${name}” first`, kind: 'primary' });
    const answer = await choiceDialog({
      title: 'Unsaved changes',
      html: `<p>The program ${prog.name ? `<b>${esc(prog.name)}</b>` : '(not saved yet)'} has unsaved changes (${n} waypoint${n === 1 ? '' : 's'}).
             ${esc(doing)} discards them.</p>${name ? '' : '<p class="muted">Give it a name to save it first.</p>'}`,
      choices, cancelValue: 'cancel',
    });
    if (answer === 'save') {
      try {
        await this.#cmd('save_program', { name }, 'Saving the program', `Program “${name}” saved`);
        this.#loadProgramList();
        return true;
      } catch {
        return false;
      }
    }
    return answer === 'discard';
  }

  #record() {
    if (!this.model.isOperator) return;
    const dwell = Number(this.refs.dwell.value) || 0;
    this.#cmd('record_waypoint', dwell > 0 ? { dwell } : {}, 'Recording a waypoint')
      .then((ack) => toast(`Waypoint ${Number.isInteger(ack.index) ? ack.index + 1 : ''} recorded`, 'ok'))
      .catch(() => {});
  }

  #undo() {
    if (!this.model.isOperator || !this.model.program?.undo) return;
    this.#cmd('undo', {}, 'Undo').then((ack) => toast(`Undone: ${ack.undone}`, 'ok')).catch(() => {});
  }

  #wire() {
    const r = this.refs;
    r.record.addEventListener('click', () => this.#record());
    r.framePath.addEventListener('click', () => this.view?.frameOn(this.model.program?.waypoints ?? []));
    r.undo.addEventListener('click', () => this.#undo());
    document.addEventListener('keydown', (e) => {
      if (!this.visible || e.repeat || e.altKey || typingInto(e.target)) return;
      if ((e.ctrlKey || e.metaKey) && (e.key === 'z' || e.key === 'Z')) { e.preventDefault(); this.#undo(); return; }
      if (e.ctrlKey || e.metaKey) return;
      if (e.key === 'w' || e.key === 'W') { e.preventDefault(); this.#record(); }
    });
    r.save.addEventListener('click', () => {
      const name = r.name.value.trim();
      if (!name) { toast('Give the program a name first', 'error'); r.name.focus(); return; }
      this.#cmd('save_program', { name }, 'Saving the program', `Program “${name}” saved`)
        .then(() => this.#loadProgramList()).catch(() => {});
    });
    r.newProg.addEventListener('click', async () => {
      if (!(await this.#mayDiscard('Starting a new program'))) return;
      this.#cmd('new_program', {}, 'New program').then(() => { r.name.value = ''; }).catch(() => {});
    });
    r.load.addEventListener('click', async () => {
      const name = r.programs.value;
      if (!name) { toast('Choose a saved program first', 'error'); return; }
      if (!(await this.#mayDiscard(`Loading “${name}”`))) return;
      this.frameNext = true; // show the loaded path
      this.#cmd('load_program', { name }, 'Loading the program', `Program “${name}” loaded`).catch(() => { this.frameNext = false; });
    });
    r.play.addEventListener('click', () => this.#play());
    r.pause.addEventListener('click', () => this.#cmd('pause', {}, 'Pause').catch(() => {}));
    r.resume.addEventListener('click', () => this.#cmd('resume', {}, 'Resume').catch(() => {}));
    r.step.addEventListener('click', () => this.#cmd('step', {}, 'Step').catch(() => {}));
    r.stop.addEventListener('click', () => this.#cmd('stop', {}, 'Stop').catch(() => {}));
    r.speed.addEventListener('input', () => setText(r.speedText, `${Math.round(r.speed.value * 100)} %`));
    r.speed.addEventListener('change', () => this.#cmd('set_speed', { scale: Number(r.speed.value) }, 'Speed').catch(() => {}));
    let refused = false;
    holdToRun(r.toStart, {
      periodMs: HEARTBEAT_MS,
      start: () => {
        refused = false;
        this.connection.send('move_to_start', {}).catch((e) => { refused = true; reportRefusal('Move to start', e); });
      },
      tick: () => { if (!refused) this.connection.post('heartbeat', {}); },
      stop: () => { if (!refused && this.playback.state === 'to_start') this.connection.post('stop', {}); },
    });
    r.list.addEventListener('click', (e) => {
      const b = e.target.closest('button[data-act]');
      if (!b) return;
      const index = Number(b.closest('tr').dataset.index);
      const n = this.model.program?.waypoints?.length ?? 0;
      const num = index + 1;
      if (b.dataset.act === 'up' && index > 0) {
        this.#cmd('move_waypoint', { from: index, to: index - 1 }, `Moving waypoint ${num}`)
          .then(() => toast(`Waypoint ${num} is now ${num - 1} (Undo takes it back)`, 'ok')).catch(() => {});
      }
      if (b.dataset.act === 'down' && index < n - 1) {
        this.#cmd('move_waypoint', { from: index, to: index + 1 }, `Moving waypoint ${num}`)
          .then(() => toast(`Waypoint ${num} is now ${num + 1} (Undo takes it back)`, 'ok')).catch(() => {});
      }
      if (b.dataset.act === 'del') {
        this.#cmd('delete_waypoint', { index }, `Deleting waypoint ${num}`)
          .then(() => toast(`Waypoint ${num} deleted (Undo brings it back)`, 'ok')).catch(() => {});
      }
    });
    r.list.addEventListener('change', (e) => {
      if (!e.target.matches('input[data-dwell]')) return;
      const index = Number(e.target.closest('tr').dataset.index);
      const dwell = e.target.valueAsNumber;
      this.#cmd('update_waypoint', { index, dwell }, `Dwell of waypoint ${index + 1}`).catch(() => this.#renderProgram());
    });
  }

  // Play from waypoint 1; if the robot is not there, offer Move to start instead.
  #play() {
    const wps = this.model.program?.waypoints ?? [];
    const s = this.latest;
    if (wps.length && s?.pose) {
      const { d, angle } = offsetTo(s.pose, wps[0]);
      if (d > START_TOLERANCE_M || angle > START_TOLERANCE_RAD) {
        this.#offerMoveToStart(d, angle);
        return;
      }
    }
    this.#cmd('play', {}, 'Play').catch((e) => {
      if (/move to the start/.test(e.message)) this.#offerMoveToStart(null, null);
    });
  }

  #offerMoveToStart(d, angle) {
    const r = this.refs;
    r.toStartBox.classList.add('offer');
    setText(r.toStartNote, d === null
      ? 'not at waypoint 1: hold Move to start, then Play'
      : `${(d * 1000).toFixed(0)} mm and ${deg(angle, 0)}° from waypoint 1: hold Move to start, then Play`);
    toast('Not at the start: hold “Move to start”, then press Play', 'info');
    r.toStart.focus();
  }

  async #loadProgramList() {
    try {
      const data = await get('/api/programs');
      const list = Array.isArray(data) ? data : data?.programs ?? [];
      const sel = this.refs.programs;
      const keep = sel.value;
      sel.innerHTML = '<option value="">saved programs…</option>' + list.map((p) =>
        `<option value="${esc(p.name)}">${esc(p.name)}${p.waypoint_count != null ? ` (${p.waypoint_count})` : ''}</option>`).join('');
      if ([...sel.options].some((o) => o.value === keep)) sel.value = keep;
    } catch {
      // No programs endpoint (yet): the list stays empty; loading by name still works.
    }
  }

  #renderProgram() {
    const r = this.refs;
    const prog = this.model.program;
    const wps = prog?.waypoints ?? [];
    setText(r.count, `${wps.length} waypoint${wps.length === 1 ? '' : 's'}`);
    setText(r.progName, prog?.name ? prog.name : 'unsaved program');
    setText(r.progState, prog ? (prog.saved ? ' · saved' : ' · unsaved changes') : '');
    if (prog?.name && document.activeElement !== r.name) r.name.value = prog.name;
    r.framePath.disabled = !wps.length;
    r.undo.disabled = !prog?.undo;
    r.undo.title = prog?.undo ? `Undo ${prog.undo} (Ctrl+Z)` : 'nothing to undo';
    setText(r.undo, prog?.undo ? `Undo ${prog.undo}` : 'Undo');
    r.list.innerHTML = wps.length ? wps.map((w, i) => {
      const [roll, pitch, yaw] = rpyOfQuat(w.quat_wxyz);
      return `
      <tr data-index="${i}">
        <td class="num">${i + 1}</td>
        <td class="num r">${mm(w.p[0])}</td><td class="num r">${mm(w.p[1])}</td><td class="num r">${mm(w.p[2])}</td>
        <td class="num r">${deg(roll)}</td><td class="num r">${deg(pitch)}</td><td class="num r">${deg(yaw)}</td>
        <td class="num r">${mm(w.gripper)}</td>
        <td><input type="number" data-dwell min="0" step="0.1" value="${Number(w.dwell ?? 0)}" aria-label="dwell of waypoint ${i + 1}"></td>
        <td class="actions"><button type="button" class="icon small" data-act="up" title="move waypoint ${i + 1} up" aria-label="move waypoint ${i + 1} up" ${i === 0 ? 'disabled' : ''}>↑</button>
          <button type="button" class="icon small" data-act="down" title="move waypoint ${i + 1} down" aria-label="move waypoint ${i + 1} down" ${i === wps.length - 1 ? 'disabled' : ''}>↓</button>
          <button type="button" class="icon small danger" data-act="del" title="delete waypoint ${i + 1} (Undo brings it back)" aria-label="delete waypoint ${i + 1}">✕</button></td>
      </tr>`;
    }).join('') : '<tr><td colspan="10" class="muted">No waypoints yet: record the first one.</td></tr>';
    this.view?.setPath(wps, resting(this.playback.state) ? -1 : this.playback.waypoint);
    if (this.frameNext && wps.length && prog?.saved) {
      this.frameNext = false;
      this.view?.frameOn(wps);
    }
    this.#updateButtons();
  }

  #updateButtons() {
    const r = this.refs;
    const st = this.playback.state;
    const n = this.model.program?.waypoints?.length ?? 0;
    r.play.disabled = n < 2 || !resting(st);
    r.play.title = n < 2 ? 'record at least two waypoints' : 'play from waypoint 1';
    r.pause.disabled = st !== 'running';
    r.resume.disabled = st !== 'paused';
    r.step.disabled = n === 0 || !(st === 'paused' || resting(st));
    r.stop.disabled = resting(st);
    r.toStart.disabled = n === 0 || !(resting(st) || st === 'to_start');
    r.record.disabled = !resting(st);
  }

  #frame(s) {
    if (!this.view) return;
    if (s) this.latest = s;
    if (!this.visible) return; // another page is shown: nothing to draw
    s ??= this.pendingShow ? this.latest : null;
    this.pendingShow = false;
    if (s) {
      this.view.update(s);
      this.view.setForce(s.pose.p, s.sim_hand?.active ? s.sim_hand.force : null);
      this.modes.update(s);
      const pb = s.playback ?? { state: 'idle', waypoint: -1, progress: 0, speed_scale: Number(this.refs.speed.value) };
      const changed = pb.state !== this.playback.state || pb.waypoint !== this.playback.waypoint;
      const wasToStart = this.playback.state === 'to_start';
      this.playback = pb;
      if (changed) {
        const n = this.model.program?.waypoints?.length ?? 0;
        setText(this.refs.pbState, resting(pb.state) || pb.waypoint < 0 ? pb.state : `${pb.state.replace('_', ' ')} · waypoint ${pb.waypoint + 1} of ${n}`);
        this.view.setPath(this.model.program?.waypoints ?? [], resting(pb.state) ? -1 : pb.waypoint);
        this.#updateButtons();
        if (wasToStart && pb.state === 'finished') {
          this.refs.toStartBox.classList.remove('offer');
          setText(this.refs.toStartNote, 'at waypoint 1: press Play');
          toast('At the start: press Play', 'ok');
        }
      }
      this.refs.progress.style.width = `${Math.round((pb.progress ?? 0) * 100)}%`;
      if (document.activeElement !== this.refs.speed && Number.isFinite(pb.speed_scale) && s.playback) {
        this.refs.speed.value = pb.speed_scale;
        setText(this.refs.speedText, `${Math.round(pb.speed_scale * 100)} %`);
      }
    }
    this.view.frame();
  }
}
