// Review: the recorded sessions, a session's stacked plots with a shared cursor and zoom, mode
// bands and event markers, the 3D robot at the cursor's instant, the events, notes, CSV and MCAP
// export of the visible range and a second session overlaid (aligned at the starts).
// A review link (#review?session=3&t=12.5) opens the same view at the same instant.
import { confirmDialog } from '../confirm_dialog.mjs';
import { esc, mount, setHidden, setText } from '../dom.mjs';
import { dateTime, deg, duration, mm, rpyOfQuat } from '../format.mjs';
import { onFrame } from '../frame_loop.mjs';
import { api, get } from '../rest.mjs';
import { RobotView } from '../robot_view.mjs';
import { replaceRouteParams } from '../router.mjs';
import { reportRefusal, toast } from '../toast.mjs';
import { MODE_COLORS, SessionPlots, columnsByName } from '../widgets/session_plots.mjs';

const FIELDS = 'p,q,gripper,margins,torque,mode,theta';
const MAX_POINTS = 2000;

export class ReviewPage {
  constructor(root, { connection, model }) {
    this.connection = connection;
    this.model = model;
    this.visible = false;
    this.sessions = [];
    this.sessionId = null;
    this.detail = null;
    this.main = null; // {t (relative), tAbs, cols, mode, t0}
    this.compare = null;
    this.events = [];
    this.cursorT = null;
    this.pinnedT = null;
    this.pendingT = null;
    this.zoom = null;
    this.refs = mount(root, `
      <div class="layout review">
        <div class="stack">
          <div class="card"><div class="card-head"><h2>Sessions</h2>
            <span class="right"><button type="button" class="small" data-ref="refresh">Refresh</button></span></div>
            <div class="sessions-list"><table>
              <thead><tr><th>#</th><th>started</th><th class="r">length</th><th>end</th></tr></thead>
              <tbody data-ref="list"><tr><td colspan="4" class="muted">loading…</td></tr></tbody></table></div>
            <div class="row spread" style="margin-top:8px"><button type="button" class="small" data-ref="prev">‹ newer</button>
              <span class="muted" data-ref="pageText"></span><button type="button" class="small" data-ref="next">older ›</button></div></div>
        </div>
        <div class="stack" data-ref="main">
          <div class="card" data-ref="empty"><p class="muted" style="margin:0">Choose a session on the left.</p></div>
          <div class="card" data-ref="head" hidden>
            <div class="card-head"><h2 data-ref="title">Session</h2>
              <span class="right">
                <label class="inline">compare with <select data-ref="compare"><option value="">–</option></select></label>
                <button type="button" class="small" data-ref="export" title="CSV of the visible time range">Export CSV</button>
                <button type="button" class="small" data-ref="exportMcap" title="MCAP of the visible time range (samples, events, parameter changes): opens in Foxglove and PlotJuggler">Export MCAP</button>
                <button type="button" class="small" data-ref="zoomOut" title="show the whole session (or double-click a plot)">Whole session</button>
              </span></div>
            <div class="row muted" data-ref="facts"></div>
            <div class="mode-key" style="margin-top:6px">${Object.entries(MODE_COLORS).map(([m, c]) =>
              `<span><i style="background:${c};opacity:.45"></i>${m}</span>`).join('')}
              <span class="muted">· drag to zoom · click to pin an instant · double-click: whole session</span></div>
          </div>
          <div class="layout" data-ref="body" hidden style="grid-template-columns:minmax(0,1fr) 340px">
            <div class="card"><div class="plots" data-ref="plots"></div></div>
            <div class="stack">
              <div class="card flush viewport small" data-ref="replay">
                <div class="overlay tl"><div class="glass num" data-ref="instant">–</div></div>
                <div class="overlay bl"><div class="glass muted" data-ref="replayNote">the robot at the cursor (links recomputed from the recorded joints)</div></div></div>
              <div class="card"><div class="card-head"><h2>At the cursor</h2></div>
                <div class="readout" data-ref="readout"></div></div>
              <div class="card"><div class="card-head"><h2>Events</h2><span class="right"><span class="muted" data-ref="eventCount"></span>
                <select data-ref="eventKind" title="show only one kind"><option value="">all kinds</option></select></span></div>
                <div class="events-list"><table><tbody data-ref="events"></tbody></table></div></div>
              <div class="card"><div class="card-head"><h2>Notes</h2></div>
                <fieldset class="needs-operator"><textarea data-ref="notes" placeholder="operator notes on this session"></textarea>
                <div class="row" style="margin-top:6px"><button type="button" class="small" data-ref="saveNotes">Save notes</button>
                  <button type="button" class="small danger" data-ref="delete" style="margin-left:auto">Delete session</button></div></fieldset></div>
            </div>
          </div>
        </div>
      </div>`);
    const r = this.refs;
    this.page = 1;
    this.perPage = 25;
    this.plots = new SessionPlots(r.plots, {
      onCursor: (t) => this.#setCursor(t),
      onPin: (t) => this.#pin(t),
      onZoom: (min, max) => this.#zoomTo(min, max),
    });
    this.replay = null;
    r.refresh.addEventListener('click', () => this.#loadList());
    r.prev.addEventListener('click', () => { if (this.page > 1) { this.page -= 1; this.#loadList(); } });
    r.next.addEventListener('click', () => { this.page += 1; this.#loadList(); });
    r.list.addEventListener('click', (e) => {
      const tr = e.target.closest('tr[data-id]');
      if (tr) this.#open(Number(tr.dataset.id));
    });
    r.events.addEventListener('click', (e) => {
      const tr = e.target.closest('tr[data-t]');
      if (tr) this.#jumpTo(Number(tr.dataset.t));
    });
    r.eventKind.addEventListener('change', () => this.#renderEvents());
    r.compare.addEventListener('change', () => this.#loadCompare(r.compare.value ? Number(r.compare.value) : null));
    r.export.addEventListener('click', () => this.#export('csv'));
    r.exportMcap.addEventListener('click', () => this.#export('mcap'));
    r.zoomOut.addEventListener('click', () => this.#zoomTo(null, null));
    r.saveNotes.addEventListener('click', () => this.#saveNotes());
    r.delete.addEventListener('click', () => this.#delete());
    model.addEventListener('hello', (e) => { this.robot = e.detail.robot ?? {}; });
    onFrame(() => this.replay?.frame());
  }

  show(params) {
    this.visible = true;
    const id = params.get('session');
    const t = params.get('t');
    if (t !== null && Number.isFinite(Number(t))) this.pendingT = Number(t);
    this.#loadList().then(() => {
      if (id && Number(id) !== this.sessionId) this.#open(Number(id));
      else if (!this.sessionId && this.sessions.length) this.#open(this.sessions[0].id);
      else if (this.pendingT !== null && this.main) this.#applyPendingT();
    });
  }

  hide() {
    this.visible = false;
  }

  async #loadList() {
    try {
      const data = await get(`/api/sessions?page=${this.page}&per_page=${this.perPage}`);
      this.sessions = data.sessions ?? [];
      const pages = Math.max(1, Math.ceil((data.total ?? this.sessions.length) / this.perPage));
      if (this.page > pages) this.page = pages;
      setText(this.refs.pageText, `page ${this.page} of ${pages} · ${data.total ?? this.sessions.length} sessions`);
      this.refs.prev.disabled = this.page <= 1;
      this.refs.next.disabled = this.page >= pages;
      this.#renderList();
      this.#renderCompareOptions();
    } catch (e) {
      this.refs.list.innerHTML = `<tr><td colspan="4" class="muted">sessions unavailable: ${esc(e.message)}</td></tr>`;
    }
  }

  #renderList() {
    this.refs.list.innerHTML = this.sessions.length ? this.sessions.map((s) => `
      <tr class="selectable ${s.id === this.sessionId ? 'selected' : ''}" data-id="${s.id}" title="${esc(s.sample_count)} samples">
        <td class="num">${s.id}</td><td>${esc(dateTime(s.started_at))}</td>
        <td class="num r">${esc(duration(s.duration_s))}</td>
        <td>${s.running ? '<span class="badge run">running</span>' : esc(s.end_reason ?? '–')}
          ${s.fault_count ? `<span class="badge fault" title="faults">${s.fault_count} fault${s.fault_count > 1 ? 's' : ''}</span>` : ''}</td>
      </tr>`).join('') : '<tr><td colspan="4" class="muted">no sessions</td></tr>';
  }

  #renderCompareOptions() {
    const sel = this.refs.compare;
    const keep = sel.value;
    sel.innerHTML = '<option value="">–</option>' + this.sessions.filter((s) => s.id !== this.sessionId)
      .map((s) => `<option value="${s.id}">#${s.id} · ${esc(dateTime(s.started_at))}</option>`).join('');
    if ([...sel.options].some((o) => o.value === keep)) sel.value = keep;
  }

  async #fetchSamples(id, t0, range) {
    const q = new URLSearchParams({ fields: FIELDS, max_points: String(MAX_POINTS) });
    if (range) {
      q.set('from', String(t0 + range.min));
      q.set('to', String(t0 + range.max));
    }
    const s = await get(`/api/sessions/${id}/samples?${q}`);
    const start = t0 ?? (s.t.length ? s.t[0] : 0);
    const modes = this.model.hello?.modes ?? [];
    return {
      t0: start,
      tAbs: s.t,
      t: s.t.map((v) => v - start),
      cols: columnsByName(s),
      mode: (s.mode ?? []).map((m) => (typeof m === 'number' ? modes[m] ?? String(m) : m)),
      decimated: s.decimated,
      sourceRows: s.source_rows,
    };
  }

  async #open(id) {
    const r = this.refs;
    this.sessionId = id;
    this.zoom = null;
    this.compare = null;
    r.compare.value = '';
    this.#renderList();
    this.#renderCompareOptions();
    setHidden(r.empty, true);
    setHidden(r.head, false);
    setHidden(r.body, false);
    setText(r.title, `Session ${id}`);
    try {
      const [detail, events, main] = await Promise.all([
        get(`/api/sessions/${id}`), get(`/api/sessions/${id}/events`), this.#fetchSamples(id, null, null)]);
      if (this.sessionId !== id) return;
      this.detail = detail;
      this.main = main;
      this.events = (events.events ?? []).map((e) => ({ ...e, tRel: e.t - main.t0 }));
      this.#renderHead();
      this.#renderEvents();
      r.notes.value = detail.notes ?? '';
      r.delete.disabled = Boolean(detail.running);
      if (!this.replay) {
        this.replay = new RobotView(r.replay, this.robot ?? {});
      }
      this.#draw();
      if (this.pendingT !== null) this.#applyPendingT();
      else this.#pin(main.t.length ? main.t[main.t.length - 1] : 0, false);
      replaceRouteParams('review', { session: id, ...(this.pinnedT !== null ? { t: this.pinnedT.toFixed(3) } : {}) });
    } catch (e) {
      toast(`Session ${id}: ${e.message}`, 'error');
    }
  }

  #applyPendingT() {
    const t = this.pendingT;
    this.pendingT = null;
    this.#pin(t, true);
    this.plots.moveCursor(t);
  }

  #renderHead() {
    const d = this.detail;
    const m = this.main;
    const parts = [
      `started ${dateTime(d.started_at)}`, d.running ? 'running' : `ended ${dateTime(d.ended_at)} (${d.end_reason ?? '–'})`,
      `length ${duration(d.duration_s)}`, `${d.sample_count ?? m.sourceRows ?? '–'} samples at ${d.log_hz ?? d.sample_rate_hz ?? '–'} Hz`,
      `${d.fault_count ?? 0} faults`, d.software_version ? `krhr ${d.software_version}` : '',
      m.decimated ? `plotted: ${m.t.length} points (min/max per bucket)` : `plotted: ${m.t.length} points`,
    ].filter(Boolean);
    this.refs.facts.innerHTML = parts.map((p) => `<span>${esc(p)}</span>`).join('<span>·</span>');
  }

  #renderEvents() {
    const sel = this.refs.eventKind;
    const kinds = [...new Set(this.events.map((e) => e.kind))].sort();
    const keep = kinds.includes(sel.value) ? sel.value : '';
    sel.innerHTML = '<option value="">all kinds</option>' + kinds.map((k) => `<option value="${esc(k)}">${esc(k.replace('_', ' '))}</option>`).join('');
    sel.value = keep;
    const shown = keep ? this.events.filter((e) => e.kind === keep) : this.events;
    setText(this.refs.eventCount, keep ? `${shown.length} of ${this.events.length}` : `${this.events.length}`);
    this.refs.events.innerHTML = shown.length ? shown.map((e) => `
      <tr class="selectable" data-t="${e.tRel}" title="${esc(e.text)}">
        <td class="num muted">${e.tRel.toFixed(2)}</td><td><span class="kind ${esc(e.kind)}">${esc(e.kind.replace('_', ' '))}</span></td>
        <td>${esc(e.name)}${e.kind === 'param_change' && e.new_value != null ? ` <span class="num muted">${esc(fmtNum(e.old_value))} → ${esc(fmtNum(e.new_value))}</span>` : ''}
          <div class="muted">${esc(e.text)}${e.role ? ` · ${esc(e.role)}` : ''}</div></td></tr>`).join('')
      : '<tr><td class="muted">no events</td></tr>';
  }

  #draw() {
    const levels = { warn: this.model.paramValue('margin_warn', NaN), stop: this.model.paramValue('margin_stop', NaN) };
    this.plots.setData({
      main: this.main, compare: this.compare,
      events: this.events.map((e) => ({ t: e.tRel, kind: e.kind, name: e.name })),
      levels, range: this.zoom,
    });
    if (this.pinnedT !== null) this.plots.pin(this.pinnedT);
  }

  async #zoomTo(min, max) {
    if (!this.main) return;
    this.zoom = min === null ? null : { min, max };
    try {
      const id = this.sessionId;
      const [main, compare] = await Promise.all([
        this.#fetchSamples(id, this.main.t0, this.zoom),
        this.compare ? this.#fetchSamples(this.compare.id, this.compare.t0, this.zoom) : null]);
      if (id !== this.sessionId) return;
      this.main = main;
      if (compare) this.compare = { ...compare, id: this.compare.id };
      this.#draw();
    } catch (e) {
      toast(`Zoom: ${e.message}`, 'error');
    }
  }

  async #loadCompare(id) {
    if (id === null) {
      this.compare = null;
      this.#draw();
      return;
    }
    try {
      const s = await this.#fetchSamples(id, null, null);
      const data = this.zoom ? await this.#fetchSamples(id, s.t0, this.zoom) : s;
      this.compare = { ...data, id };
      this.#draw();
    } catch (e) {
      toast(`Session ${id}: ${e.message}`, 'error');
    }
  }

  // Index of the sample at or just before t (relative).
  #indexAt(t) {
    const ts = this.main?.t;
    if (!ts?.length) return -1;
    let lo = 0, hi = ts.length - 1;
    if (t <= ts[0]) return 0;
    if (t >= ts[hi]) return hi;
    while (hi - lo > 1) {
      const mid = (lo + hi) >> 1;
      if (ts[mid] <= t) lo = mid; else hi = mid;
    }
    return lo;
  }

  #setCursor(t) {
    this.cursorT = t;
    this.#showInstant(t ?? this.pinnedT);
  }

  #pin(t, fromUser = true) {
    this.pinnedT = t;
    this.plots.pin(t);
    this.#showInstant(t);
    if (fromUser && this.sessionId !== null) replaceRouteParams('review', { session: this.sessionId, t: t.toFixed(3) });
  }

  #jumpTo(t) {
    const range = this.plots.range;
    if (range && (t < range.min || t > range.max)) {
      const half = Math.max(1, (range.max - range.min) / 2);
      this.#zoomTo(Math.max(0, t - half), t + half).then(() => { this.#pin(t); this.plots.moveCursor(t); });
    } else {
      this.#pin(t);
      this.plots.moveCursor(t);
    }
  }

  // Links are not recorded, only the joints: the station computes the bodies of the recorded
  // theta (GET /api/kinematics/bodies). One request at a time; the latest cursor position wins.
  #replayLinks(theta) {
    this.pendingTheta = theta;
    if (this.linksBusy) return;
    this.linksBusy = true;
    const next = () => {
      const angles = this.pendingTheta;
      this.pendingTheta = null;
      get(`/api/kinematics/bodies?theta=${angles.join(',')}`)
        .then((r) => this.replay?.update(r))
        .catch(() => {})
        .finally(() => {
          if (this.pendingTheta) next();
          else this.linksBusy = false;
        });
    };
    next();
  }

  #showInstant(t) {
    if (t === null || !this.main || !this.replay) return;
    const i = this.#indexAt(t);
    if (i < 0) return;
    const c = this.main.cols;
    const at = (name) => c[name]?.[i];
    const p = [at('p_x'), at('p_y'), at('p_z')];
    const q = [at('q_w'), at('q_x'), at('q_y'), at('q_z')];
    if (p.some((v) => v == null) || q.some((v) => v == null)) return;
    const gripper = { opening: at('gripper_opening') ?? 0.04, offset: at('gripper_offset') ?? 0 };
    const theta = Array.from({ length: 9 }, (_, j) => at(`theta_${j + 1}`));
    if (theta.every((v) => v != null)) {
      this.#replayLinks(theta);
    } else {
      this.replay.update({ pose: { p, quat_wxyz: q }, gripper });
    }
    const mode = this.main.mode[i] ?? '–';
    setText(this.refs.instant, `t ${this.main.t[i].toFixed(3)} s · ${mode}`);
    const [roll, pitch, yaw] = rpyOfQuat(q);
    const cell = (label, value, unit) => `<div class="cell"><span>${label}</span><b>${value}</b><i class="unit">${unit}</i></div>`;
    this.refs.readout.innerHTML = cell('x', mm(p[0]), 'mm') + cell('y', mm(p[1]), 'mm') + cell('z', mm(p[2]), 'mm') +
      cell('roll', deg(roll), '°') + cell('pitch', deg(pitch), '°') + cell('yaw', deg(yaw), '°') +
      cell('gripper', mm(gripper.opening), 'mm') + cell('platform', fmtNum(at('platform_inv_cond')), '') + cell('mode', esc(mode), '');
  }

  #export(format) {
    if (!this.main) return;
    const range = this.plots.range;
    // CSV: the plotted fields; MCAP: everything (its channels are picked in the viewer).
    const q = new URLSearchParams(format === 'csv' ? { fields: FIELDS } : {});
    let suffix = '';
    if (range) {
      const from = this.main.t0 + Math.max(0, range.min), to = this.main.t0 + range.max;
      q.set('from', from.toFixed(3));
      q.set('to', to.toFixed(3));
      suffix = `_${from.toFixed(1)}-${to.toFixed(1)}s`;
    }
    const a = document.createElement('a');
    a.href = `/api/sessions/${this.sessionId}/export.${format}?${q}`;
    a.download = `krhr-session-${this.sessionId}${suffix}.${format}`;
    document.body.append(a);
    a.click();
    a.remove();
  }

  async #saveNotes() {
    try {
      await api('PATCH', `/api/sessions/${this.sessionId}`, { notes: this.refs.notes.value });
      toast('Notes saved', 'ok');
    } catch (e) {
      reportRefusal('Notes', e);
    }
  }

  async #delete() {
    const id = this.sessionId;
    const ok = await confirmDialog({
      title: `Delete session ${id}?`, danger: true, ok: 'Delete',
      html: '<p>Its samples, events and black boxes are removed from the database for good.</p>',
    });
    if (!ok) return;
    try {
      await api('DELETE', `/api/sessions/${id}`);
      toast(`Session ${id} deleted`, 'ok');
      this.sessionId = null;
      this.main = null;
      setHidden(this.refs.head, true);
      setHidden(this.refs.body, true);
      setHidden(this.refs.empty, false);
      replaceRouteParams('review', {});
      this.#loadList();
    } catch (e) {
      reportRefusal('Delete', e);
    }
  }
}

function fmtNum(v) {
  if (v == null || !Number.isFinite(Number(v))) return '–';
  const x = Number(v);
  return Math.abs(x) >= 100 ? x.toFixed(1) : Math.abs(x) >= 1 ? x.toFixed(3) : x.toPrecision(3);
}
