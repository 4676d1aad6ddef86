// Teach: guide the robot by hand (or drag it in simulation), record waypoints, edit the list,
// save and load programs, see the path in 3D, play it back, move to its start hold-to-run.
// The program lives in the server (the "program" message after every change); this page only
// shows it and sends the teach commands of the protocol.
import { esc, mount, setHidden, setText, typingInto } from '../dom.mjs';
import { mm } from '../format.mjs';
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
// Playback states in which nothing runs (a finished path is idle until the next command).
const resting = (state) => state === 'idle' || state === 'finished';

export class TeachPage {
  constructor(root, { connection, model }) {
    this.connection = connection;
    this.model = model;
    this.visible = false;
    this.playback = { state: 'idle', waypoint: -1, progress: 0, speed_scale: 1 };
    this.refs = mount(root, `
      <div class="layout">
        <div class="card flush viewport" data-ref="viewport">
          <div class="overlay tl"><div class="glass"><b data-ref="progName">unsaved program</b>
            <span class="muted" data-ref="progState"></span><div class="muted">purple: taught path, start marked larger</div></div></div>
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
          <div class="card"><div class="card-head"><h2>Waypoints</h2><span class="right muted" data-ref="count">0</span></div>
            <fieldset class="needs-operator"><table class="wp-table">
              <thead><tr><th>#</th><th class="r">x</th><th class="r">y</th><th class="r">z</th><th class="r">grip</th><th>dwell s</th><th></th></tr></thead>
              <tbody data-ref="list"></tbody></table></fieldset></div>
          <div class="card"><div class="card-head"><h2>Program</h2></div>
            <fieldset class="needs-operator">
              <div class="row"><input type="text" data-ref="name" placeholder="program name" style="flex:1">
                <button type="button" data-ref="save">Save</button>
                <button type="button" data-ref="newProg" title="empty the program being edited">New</button></div>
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
              <div class="row" style="margin-top:10px">
                <button type="button" class="hold-run" data-ref="toStart" title="hold to move to the first waypoint at reduced speed">Move to start (hold)</button>
                <span class="muted" data-ref="toStartNote">robot must be at the start to play</span></div>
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

  #cmd(name, args = {}, what = name, ok = null) {
    return this.connection.send(name, args)
      .then((ack) => { if (ok) toast(ok, 'ok'); return ack; })
      .catch((e) => { reportRefusal(what, e); throw e; });
  }

  #record() {
    if (!this.model.isOperator) return;
    const dwell = Number(this.refs.dwell.value) || 0;
    this.#cmd('record_waypoint', dwell > 0 ? { dwell } : {}, 'Record waypoint')
      .then((ack) => toast(`Waypoint ${Number.isInteger(ack.index) ? ack.index + 1 : ''} recorded`, 'ok'))
      .catch(() => {});
  }

  #wire() {
    const r = this.refs;
    r.record.addEventListener('click', () => this.#record());
    document.addEventListener('keydown', (e) => {
      if (!this.visible || e.repeat || e.ctrlKey || e.metaKey || e.altKey || typingInto(e.target)) return;
      if (e.key === 'w' || e.key === 'W') { e.preventDefault(); this.#record(); }
    });
    r.save.addEventListener('click', () => {
      const name = r.name.value.trim();
      if (!name) { toast('Give the program a name first', 'error'); r.name.focus(); return; }
      this.#cmd('save_program', { name }, 'Save program', `Program “${name}” saved`)
        .then(() => this.#loadProgramList()).catch(() => {});
    });
    r.newProg.addEventListener('click', () => this.#cmd('new_program', {}, 'New program').catch(() => {}));
    r.load.addEventListener('click', () => {
      const name = r.programs.value;
      if (!name) return;
      this.#cmd('load_program', { name }, 'Load program', `Program “${name}” loaded`).catch(() => {});
    });
    r.play.addEventListener('click', () => this.#cmd('play', {}, 'Play').catch(() => {}));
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
      if (b.dataset.act === 'up' && index > 0) this.#cmd('move_waypoint', { from: index, to: index - 1 }, 'Move waypoint').catch(() => {});
      if (b.dataset.act === 'down' && index < n - 1) this.#cmd('move_waypoint', { from: index, to: index + 1 }, 'Move waypoint').catch(() => {});
      if (b.dataset.act === 'del') this.#cmd('delete_waypoint', { index }, 'Delete waypoint').catch(() => {});
    });
    r.list.addEventListener('change', (e) => {
      if (!e.target.matches('input[data-dwell]')) return;
      const index = Number(e.target.closest('tr').dataset.index);
      const dwell = e.target.valueAsNumber;
      this.#cmd('update_waypoint', { index, dwell }, 'Dwell').catch(() => this.#renderProgram());
    });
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
    setText(r.count, `${wps.length}`);
    setText(r.progName, prog?.name ? prog.name : 'unsaved program');
    setText(r.progState, prog ? (prog.saved ? ' · saved' : ' · unsaved changes') : '');
    if (prog?.name && document.activeElement !== r.name) r.name.value = prog.name;
    r.list.innerHTML = wps.length ? wps.map((w, i) => `
      <tr data-index="${i}">
        <td class="num">${i + 1}</td>
        <td class="num r">${mm(w.p[0])}</td><td class="num r">${mm(w.p[1])}</td><td class="num r">${mm(w.p[2])}</td>
        <td class="num r">${mm(w.gripper)}</td>
        <td><input type="number" data-dwell min="0" step="0.1" value="${Number(w.dwell ?? 0)}" aria-label="dwell of waypoint ${i + 1}"></td>
        <td class="actions"><button type="button" class="icon small" data-act="up" title="move up" ${i === 0 ? 'disabled' : ''}>↑</button>
          <button type="button" class="icon small" data-act="down" title="move down" ${i === wps.length - 1 ? 'disabled' : ''}>↓</button>
          <button type="button" class="icon small danger" data-act="del" title="delete">✕</button></td>
      </tr>`).join('') : '<tr><td colspan="7" class="muted">No waypoints yet: record the first one.</td></tr>';
    this.view?.setPath(wps, resting(this.playback.state) ? -1 : this.playback.waypoint);
    this.#updateButtons();
  }

  #updateButtons() {
    const r = this.refs;
    const st = this.playback.state;
    const n = this.model.program?.waypoints?.length ?? 0;
    r.play.disabled = n === 0 || !resting(st);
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
      this.modes.update(s);
      const pb = s.playback ?? { state: 'idle', waypoint: -1, progress: 0, speed_scale: Number(this.refs.speed.value) };
      const changed = pb.state !== this.playback.state || pb.waypoint !== this.playback.waypoint;
      this.playback = pb;
      if (changed) {
        const n = this.model.program?.waypoints?.length ?? 0;
        setText(this.refs.pbState, resting(pb.state) || pb.waypoint < 0 ? pb.state : `${pb.state.replace('_', ' ')} · waypoint ${pb.waypoint + 1} of ${n}`);
        this.view.setPath(this.model.program?.waypoints ?? [], resting(pb.state) ? -1 : pb.waypoint);
        this.#updateButtons();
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
