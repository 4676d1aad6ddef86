// Review: the recorded sessions, a session's stacked plots with a shared cursor and zoom, mode
// bands and event markers, the 3D robot at the cursor's instant, the events, notes, CSV export
// (range, columns, progress), MCAP export of the visible range and a second session overlaid (aligned at the starts, on the main
// session's time axis). A signal picker adds any logged column to a plot or to a new one.
// A review link (#review?session=3&t=12.5&from=10&to=20&sig=torques.theta_dot_4) opens the
// same view: the same zoom, the same signals, and the instant t exactly (its own sample is
// fetched and shown, not the nearest plotted point).
import { confirmDialog } from '../confirm_dialog.mjs';
import { esc, mount, setHidden, setText } from '../dom.mjs';
import { dateTime, deg, duration, mm, rpyOfQuat } from '../format.mjs';
import { onFrame } from '../frame_loop.mjs';
import { api, get, RestError } from '../rest.mjs';
import { RobotView } from '../robot_view.mjs';
import { replaceRouteParams } from '../router.mjs';
import { reportRefusal, toast } from '../toast.mjs';
import { MODE_COLORS, PLOTS, SessionPlots, columnsByName } from '../widgets/session_plots.mjs';

const FIELDS = 'p,q,gripper,margins,torque,mode,theta';
const MAX_POINTS = 2000;
// The field groups of the session log (GET .../samples), for the export's column choice.
const GROUPS = [
  ['p', 'position'], ['q', 'orientation'], ['theta', 'joint angles'], ['theta_dot', 'joint velocities'],
  ['torque', 'torques'], ['gripper', 'gripper'], ['beta', 'redundant angles'], ['margins', 'margins'],
  ['timing', 'loop timing'], ['mode', 'mode'],
];

const fix3 = (t) => Number(t).toFixed(3);

export class ReviewPage {
  constructor(root, { connection, model }) {
    this.connection = connection;
    this.model = model;
    this.visible = false;
    this.sessions = [];
    this.sessionId = null;
    this.detail = null;
    this.main = null; // {t (relative), tAbs, cols, mode, t0, duration}
    this.compare = null;
    this.events = [];
    this.cursorT = null;
    this.pinnedT = null;
    this.pinnedRow = null; // the sample at the pinned instant (exact)
    this.pending = null; // {t, range, signals} of a link still to apply
    this.zoom = null;
    this.signals = [];
    this.units = {};
    this.columnList = null; // [{name, unit}] of every logged column
    this.openToken = 0;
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
            <div class="card-head wrap"><h2 data-ref="title">Session</h2>
              <span class="right review-actions">
                <label class="inline">compare with <select data-ref="compare"><option value="">–</option></select></label>
                <span class="export-actions" data-ref="exportActions">
                  <details class="popover" data-ref="columnsBox"><summary class="small-button" title="columns of the CSV">Columns</summary>
                    <div class="popover-body" data-ref="columns">${GROUPS.map(([g, label]) =>
                      `<label class="check"><input type="checkbox" data-group="${g}" checked> ${esc(label)} <span class="muted mono">${g}</span></label>`).join('')}
                      <label class="check"><input type="checkbox" data-ref="exportPicked" checked> picked signals</label>
                      <p class="muted">Rows: the visible time range, every stored sample.</p></div></details>
                  <button type="button" class="small" data-ref="export" title="CSV of the visible time range">Export CSV</button>
                  <button type="button" class="small" data-ref="exportMcap" title="MCAP of the visible time range (samples, events, parameter changes): opens in Foxglove and PlotJuggler">Export MCAP</button>
                </span>
                <button type="button" class="small" data-ref="zoomOut" title="show the whole session (or double-click a plot)">Whole session</button>
              </span></div>
            <div class="export-progress" data-ref="exportBox" hidden><div class="progress"><div data-ref="exportBar"></div></div>
              <span class="num" data-ref="exportText"></span><button type="button" class="small" data-ref="exportCancel">Cancel</button></div>
            <div class="row muted facts" data-ref="facts"></div>
            <div class="mode-key" style="margin-top:6px">${Object.entries(MODE_COLORS).map(([m, c]) =>
              `<span><i style="background:${c};opacity:.45"></i>${m}</span>`).join('')}
              <span class="muted">· drag to zoom · click to pin an instant · double-click: whole session</span></div>
          </div>
          <div class="layout review-body" data-ref="body" hidden>
            <div class="card plots-card">
              <div class="signal-picker" data-ref="picker">
                <label class="inline">signal <select data-ref="signal" aria-label="signal to plot"><option value="">loading…</option></select></label>
                <label class="inline">to <select data-ref="signalPlot" aria-label="plot to add it to"></select></label>
                <button type="button" class="small" data-ref="addSignal">Add</button>
                <span class="chips" data-ref="chips"></span>
              </div>
              <div class="loading-note" data-ref="loading" hidden>loading…</div>
              <div class="plots" data-ref="plots"></div></div>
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
    r.export.addEventListener('click', () => this.#export());
    r.exportMcap.addEventListener('click', () => this.#exportMcap());
    r.exportCancel.addEventListener('click', () => this.exportRun?.cancel());
    r.zoomOut.addEventListener('click', () => this.#zoomTo(null, null));
    r.saveNotes.addEventListener('click', () => this.#saveNotes());
    r.delete.addEventListener('click', () => this.#delete());
    r.addSignal.addEventListener('click', () => this.#addSignal());
    r.chips.addEventListener('click', (e) => {
      const b = e.target.closest('button[data-remove]');
      if (b) this.#removeSignal(Number(b.dataset.remove));
    });
    model.addEventListener('hello', (e) => { this.robot = e.detail.robot ?? {}; });
    onFrame(() => this.replay?.frame());
  }

  show(params) {
    this.visible = true;
    const id = params.get('session');
    const link = {
      t: params.get('t') !== null && Number.isFinite(Number(params.get('t'))) ? Number(params.get('t')) : null,
      range: Number.isFinite(Number(params.get('from'))) && Number.isFinite(Number(params.get('to'))) && params.get('from') !== null
        ? { min: Number(params.get('from')), max: Number(params.get('to')) } : null,
      signals: parseSignals(params.get('sig')),
    };
    const fromLink = params.has('t') || params.has('from') || params.has('sig');
    this.#loadList().then(() => {
      if (id && (Number(id) !== this.sessionId || fromLink)) {
        this.pending = link;
        this.#open(Number(id));
      } else if (!this.sessionId && this.sessions.length) {
        this.#open(this.sessions[0].id);
      }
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

  // The fields to fetch: the plotted groups and the picked columns (the server drops repeats).
  #fields() {
    return [FIELDS, ...new Set(this.signals.map((s) => s.column))].join(',');
  }

  async #fetchSamples(id, t0, range, maxPoints = MAX_POINTS) {
    const q = new URLSearchParams({ fields: this.#fields(), max_points: String(maxPoints) });
    if (range) {
      q.set('from', String(t0 + range.min));
      q.set('to', String(t0 + range.max));
    }
    const s = await get(`/api/sessions/${id}/samples?${q}`);
    for (const c of s.columns ?? []) this.units[c.name] = c.unit;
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

  #loading(on, text = '') {
    this.refs.body.classList.toggle('loading', on);
    setHidden(this.refs.loading, !on);
    setText(this.refs.loading, text);
  }

  async #open(id) {
    const r = this.refs;
    const token = ++this.openToken;
    const started = performance.now();
    this.lastOpenAt = started; // the benchmark splits the time from the click at these
    const link = this.pending;
    this.pending = null;
    this.sessionId = id;
    this.zoom = link?.range ?? null;
    this.signals = link?.signals ?? (this.signals.length ? this.signals : []);
    this.compare = null;
    this.main = null;
    this.pinnedT = null;
    this.pinnedRow = null;
    r.compare.value = '';
    this.#renderList();
    this.#renderCompareOptions();
    setHidden(r.empty, true);
    setHidden(r.head, false);
    setHidden(r.body, false);
    setText(r.title, `Session ${id}`);
    // The previous session's plots go at once: a loading state, not stale curves.
    this.plots.clear();
    r.facts.innerHTML = '<span>loading…</span>';
    r.events.innerHTML = '';
    r.readout.innerHTML = '';
    setText(r.instant, '–');
    this.#loading(true, `loading session ${id}…`);
    try {
      const [detail, events, whole] = await Promise.all([
        get(`/api/sessions/${id}`), get(`/api/sessions/${id}/events`), this.#fetchSamples(id, null, null)]);
      if (token !== this.openToken) return;
      this.detail = detail;
      whole.duration = Math.max(whole.t[whole.t.length - 1] ?? 0, 0);
      this.wholeDuration = whole.duration;
      let main = whole;
      if (this.zoom) {
        main = await this.#fetchSamples(id, whole.t0, this.zoom);
        if (token !== this.openToken) return;
        main.duration = whole.duration;
      }
      this.main = main;
      this.events = (events.events ?? []).map((e) => ({ ...e, tRel: e.t - main.t0 }));
      this.#renderHead();
      this.#renderEvents();
      r.notes.value = detail.notes ?? '';
      r.delete.disabled = Boolean(detail.running);
      if (!this.replay) this.replay = new RobotView(r.replay, this.robot ?? {});
      const t = link?.t ?? (main.t.length ? main.t[main.t.length - 1] : 0);
      await this.#pinExact(t, false);
      if (token !== this.openToken) return;
      this.#draw();
      this.#showPinned();
      this.#loading(false);
      this.#updateLink();
      this.#loadColumns(id);
      this.lastOpenMs = performance.now() - started;
    } catch (e) {
      if (token !== this.openToken) return;
      this.#loading(false);
      r.facts.innerHTML = `<span>session ${esc(id)}: ${esc(e.message)}</span>`;
      toast(`Session ${id}: ${e.message}`, 'error');
    }
  }

  #renderHead() {
    const d = this.detail;
    const m = this.main;
    const parts = [
      `started ${dateTime(d.started_at)}`, d.running ? 'running' : `ended ${dateTime(d.ended_at)} (${d.end_reason ?? '–'})`,
      `length ${duration(d.duration_s)}`, `${d.sample_count ?? m.sourceRows ?? '–'} samples at ${d.log_hz || d.sample_rate_hz || '–'} Hz`,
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
      <tr class="selectable ${e.kind === 'fault' ? 'fault-row' : ''}" data-t="${e.tRel}" title="${esc(e.text)}">
        <td class="num muted">${e.tRel.toFixed(2)}</td><td><span class="kind ${esc(e.kind)}">${esc(e.kind.replace('_', ' '))}</span></td>
        <td>${esc(e.name)}${eventValues(e)}
          <div class="muted">${esc(e.text)}${e.role ? ` · ${esc(e.role)}` : ''}</div></td></tr>`).join('')
      : '<tr><td class="muted">no events</td></tr>';
  }

  // The time axis: the zoom, else the main session whole (an overlaid session never stretches it).
  #range() {
    return this.zoom ?? { min: 0, max: Math.max(this.wholeDuration ?? 0, 1e-3) };
  }

  #draw() {
    const levels = { warn: this.model.paramValue('margin_warn', NaN), stop: this.model.paramValue('margin_stop', NaN) };
    this.plots.setData({
      main: this.#withPinnedRow(this.main), compare: this.compare,
      events: this.events.map((e) => ({ t: e.tRel, kind: e.kind, name: e.name })),
      levels, range: this.#range(), signals: this.signals, units: this.units,
    });
    if (this.pinnedT !== null) this.plots.pin(this.pinnedT);
    this.#renderPicker();
  }

  // Cursor, legends, readout and 3D at the pinned instant's own sample.
  #showPinned() {
    if (this.pinnedT === null) return;
    this.plots.moveCursor(this.pinnedT);
    this.cursorT = null;
    if (this.pinnedRow) {
      this.plots.legendAt(this.pinnedRow.t - this.main.t0);
      this.#showRow(this.pinnedRow);
    }
  }

  // The plotted data with the pinned instant's own sample in it, so that the legend at the
  // pinned instant shows the recorded values there, not those of a neighbouring point.
  #withPinnedRow(main) {
    const row = this.pinnedRow;
    if (!row || !main?.t.length) return main;
    const t = row.t - main.t0;
    if (t < main.t[0] || t > main.t[main.t.length - 1]) return main;
    let i = main.t.findIndex((v) => v >= t);
    if (i < 0) i = main.t.length;
    if (main.t[i] === t) return main;
    const cols = {};
    for (const [name, values] of Object.entries(main.cols)) {
      cols[name] = [...values.slice(0, i), row.cols[name] ?? null, ...values.slice(i)];
    }
    return {
      ...main, cols,
      t: [...main.t.slice(0, i), t, ...main.t.slice(i)],
      mode: main.mode.length ? [...main.mode.slice(0, i), row.mode ?? main.mode[Math.max(0, i - 1)], ...main.mode.slice(i)] : main.mode,
    };
  }

  #updateLink() {
    if (this.sessionId === null) return;
    const params = { session: this.sessionId };
    if (this.pinnedT !== null) params.t = fix3(this.pinnedT);
    if (this.zoom) { params.from = fix3(this.zoom.min); params.to = fix3(this.zoom.max); }
    if (this.signals.length) params.sig = this.signals.map((s) => `${s.plot}.${s.column}`).join(',');
    replaceRouteParams('review', params);
  }

  async #zoomTo(min, max) {
    if (!this.main) return;
    this.zoom = min === null ? null : { min, max };
    this.#loading(true, 'loading…');
    try {
      const id = this.sessionId;
      const [main, compare] = await Promise.all([
        this.#fetchSamples(id, this.main.t0, this.#range()),
        this.compare ? this.#fetchSamples(this.compare.id, this.compare.t0, this.#range()) : null]);
      if (id !== this.sessionId) return;
      main.duration = this.wholeDuration;
      this.main = main;
      if (compare) this.compare = { ...compare, id: this.compare.id };
      this.#draw();
      this.#updateLink();
    } catch (e) {
      toast(`Zoom: ${e.message}`, 'error');
    } finally {
      this.#loading(false);
    }
  }

  async #loadCompare(id) {
    if (id === null) {
      this.compare = null;
      this.#draw();
      return;
    }
    this.#loading(true, `loading session ${id} to compare…`);
    try {
      // Aligned at the starts, over the main session's time range only.
      const first = await get(`/api/sessions/${id}/samples?fields=p&max_points=2&to=1e300`);
      const t0 = first.t.length ? first.t[0] : 0;
      const data = await this.#fetchSamples(id, t0, this.#range());
      this.compare = { ...data, id };
      this.#draw();
    } catch (e) {
      toast(`Session ${id}: ${e.message}`, 'error');
    } finally {
      this.#loading(false);
    }
  }

  // Index of the sample at or just before t (relative) in the plotted data.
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
    // At the pinned instant (within a pixel) its own sample, not a neighbouring plotted point.
    const u = this.plots.plots[0];
    const pixel = u ? (u.scales.x.max - u.scales.x.min) / Math.max(1, u.over.clientWidth) : 0;
    if (t === null || (this.pinnedRow && Math.abs(t - this.pinnedT) <= pixel)) {
      if (this.pinnedRow) this.#showRow(this.pinnedRow);
      return;
    }
    const i = this.#indexAt(t);
    if (i < 0) return;
    const c = this.main.cols;
    this.#showRow({ t: this.main.t0 + this.main.t[i], mode: this.main.mode[i], cols: Object.fromEntries(Object.entries(c).map(([k, v]) => [k, v[i]])) });
  }

  // Pins an instant: its exact sample is fetched and shown (readout, 3D, legend).
  async #pin(t, fromUser = true) {
    await this.#pinExact(t, fromUser);
    if (fromUser) {
      this.#draw();
      this.#showPinned();
    }
  }

  async #pinExact(t, fromUser) {
    this.pinnedT = t;
    this.plots.pin(t);
    if (!this.main) return;
    const id = this.sessionId;
    const abs = this.main.t0 + t;
    try {
      const q = new URLSearchParams({ fields: this.#fields(), max_points: '100000', from: String(abs - 0.05), to: String(abs + 0.05) });
      const s = await get(`/api/sessions/${id}/samples?${q}`);
      if (id !== this.sessionId) return;
      let best = -1;
      s.t.forEach((v, k) => { if (best < 0 || Math.abs(v - abs) < Math.abs(s.t[best] - abs)) best = k; });
      if (best >= 0) {
        const cols = columnsByName(s);
        this.pinnedRow = { t: s.t[best], mode: s.mode?.[best], cols: Object.fromEntries(Object.entries(cols).map(([k, v]) => [k, v[best]])) };
        if (this.cursorT === null) this.#showRow(this.pinnedRow);
      }
    } catch {
      this.pinnedRow = null;
    }
    if (fromUser) this.#updateLink();
  }

  #jumpTo(t) {
    const range = this.#range();
    if (t < range.min || t > range.max) {
      const half = Math.max(1, (range.max - range.min) / 2);
      this.#zoomTo(Math.max(0, t - half), t + half).then(() => this.#pin(t)).then(() => this.#showPinned());
    } else {
      this.#pin(t).then(() => this.#showPinned());
    }
  }

  // Links are not recorded, only the joints: the station computes the bodies of the recorded
  // instant with the session's own geometry, seeded with the recorded pose
  // (GET /api/sessions/{id}/bodies?t=). One request at a time; the latest cursor position
  // wins. The same instant again (the open shows the pinned row twice) asks for nothing. When
  // the links cannot be computed (a session stored without its geometry) the recorded pose is
  // drawn alone.
  #replayLinks(t, fallback) {
    const key = `${this.sessionId}@${t}`;
    if (key === (this.pendingLinks?.key ?? this.linksKey)) return;
    this.pendingLinks = { key, url: `/api/sessions/${this.sessionId}/bodies?t=${t}`, fallback };
    if (this.linksBusy) return;
    this.linksBusy = true;
    const next = () => {
      const ask = this.pendingLinks;
      this.pendingLinks = null;
      this.linksKey = ask.key;
      get(ask.url)
        .then((r) => this.replay?.update(r))
        .catch(() => { this.linksKey = null; this.replay?.update(ask.fallback); })
        .finally(() => {
          if (this.pendingLinks) next();
          else this.linksBusy = false;
        });
    };
    next();
  }

  // row: {t (absolute), mode, cols: {name: value}}
  #showRow(row) {
    if (!row || !this.replay || !this.main) return;
    const at = (name) => row.cols[name];
    const p = [at('p_x'), at('p_y'), at('p_z')];
    const q = [at('q_w'), at('q_x'), at('q_y'), at('q_z')];
    if (p.some((v) => v == null) || q.some((v) => v == null)) return;
    const gripper = { opening: at('gripper_opening') ?? 0.04, offset: at('gripper_offset') ?? 0 };
    this.#replayLinks(row.t, { pose: { p, quat_wxyz: q }, gripper });
    const mode = row.mode ?? '–';
    setText(this.refs.instant, `t ${fix3(row.t - this.main.t0)} s · ${mode}`);
    const [roll, pitch, yaw] = rpyOfQuat(q);
    const cell = (label, value, unit) => `<div class="cell"><span>${label}</span><b>${value}</b><i class="unit">${unit}</i></div>`;
    const picked = this.signals.filter((s) => !['p_x', 'p_y', 'p_z', 'gripper_opening', 'platform_inv_cond'].includes(s.column))
      .map((s) => cell(esc(s.column), fmtNum(at(s.column)), esc(this.units[s.column] ?? ''))).join('');
    this.refs.readout.innerHTML = cell('x', mm(p[0]), 'mm') + cell('y', mm(p[1]), 'mm') + cell('z', mm(p[2]), 'mm') +
      cell('roll', deg(roll), '°') + cell('pitch', deg(pitch), '°') + cell('yaw', deg(yaw), '°') +
      cell('gripper', mm(gripper.opening), 'mm') + cell('platform', fmtNum(at('platform_inv_cond')), '') + cell('mode', esc(mode), '') + picked;
  }

  // --- signal picker ---

  async #loadColumns(id) {
    if (this.columnList) { this.#renderPicker(); return; }
    try {
      const s = await get(`/api/sessions/${id}/samples?max_points=2&from=0&to=0`);
      this.columnList = (s.columns ?? []).map((c) => ({ name: c.name, unit: c.unit }));
      for (const c of this.columnList) this.units[c.name] = c.unit;
    } catch {
      this.columnList = [];
    }
    this.#renderPicker();
  }

  #renderPicker() {
    const r = this.refs;
    if (this.columnList) {
      const keep = r.signal.value;
      r.signal.innerHTML = '<option value="">choose a column…</option>' + this.columnList.map((c) =>
        `<option value="${esc(c.name)}">${esc(c.name)}${c.unit && c.unit !== '1' ? ` [${esc(c.unit)}]` : ''}</option>`).join('');
      if ([...r.signal.options].some((o) => o.value === keep)) r.signal.value = keep;
    }
    const keepPlot = r.signalPlot.value;
    const drawn = this.plots.drawn;
    const plots = [...PLOTS.map((p) => ({ key: p.key, title: p.title })), ...drawn.filter((d) => !PLOTS.some((p) => p.key === d.key))];
    r.signalPlot.innerHTML = '<option value="@new">a new plot</option>' + plots.map((p) =>
      `<option value="${esc(p.key)}">${esc(p.title.replace(/ \(.*$/, ''))}</option>`).join('');
    if ([...r.signalPlot.options].some((o) => o.value === keepPlot)) r.signalPlot.value = keepPlot;
    r.chips.innerHTML = this.signals.map((s, i) =>
      `<span class="chip" data-signal="${esc(s.plot)}.${esc(s.column)}">${esc(s.column)} <span class="muted">→ ${esc(plotTitle(s.plot, this.signals))}</span>
        <button type="button" class="icon small" data-remove="${i}" title="remove ${esc(s.column)}" aria-label="remove ${esc(s.column)}">✕</button></span>`).join('');
  }

  async #addSignal() {
    const column = this.refs.signal.value;
    if (!column) { toast('Choose a column first', 'error'); return; }
    let plot = this.refs.signalPlot.value;
    if (plot === '@new') {
      let n = 1;
      while (this.signals.some((s) => s.plot === `new${n}`)) n += 1;
      plot = `new${n}`;
    }
    if (this.signals.some((s) => s.plot === plot && s.column === column)) return;
    this.signals.push({ plot, column });
    await this.#refetch();
  }

  async #removeSignal(i) {
    this.signals.splice(i, 1);
    await this.#refetch();
  }

  // Fetches the plotted range again (with the picked columns) and redraws.
  async #refetch() {
    if (!this.main) return;
    this.#loading(true, 'loading…');
    try {
      const main = await this.#fetchSamples(this.sessionId, this.main.t0, this.zoom);
      main.duration = this.wholeDuration;
      this.main = main;
      if (this.pinnedT !== null) await this.#pinExact(this.pinnedT, false);
      this.#draw();
      this.#showPinned();
      this.#updateLink();
    } catch (e) {
      toast(`Signals: ${e.message}`, 'error');
    } finally {
      this.#loading(false);
    }
  }

  // --- export ---

  #exportFields() {
    const groups = [...this.refs.columns.querySelectorAll('input[data-group]')].filter((b) => b.checked).map((b) => b.dataset.group);
    const picked = this.refs.exportPicked.checked ? this.signals.map((s) => s.column) : [];
    return [...new Set([...groups, ...picked])];
  }

  // The MCAP of the visible range, every channel (they are picked in the viewer), downloaded by
  // the browser under the server's name (session-3.mcap).
  #exportMcap() {
    if (!this.main) return;
    const q = new URLSearchParams();
    if (this.zoom) {
      q.set('from', (this.main.t0 + Math.max(0, this.zoom.min)).toFixed(3));
      q.set('to', (this.main.t0 + this.zoom.max).toFixed(3));
    }
    const a = document.createElement('a');
    a.href = `/api/sessions/${this.sessionId}/export.mcap?${q}`;
    a.download = '';
    document.body.append(a);
    a.click();
    a.remove();
  }

  // Streams the CSV of the visible range with a progress bar (rows received of the rows the
  // server announced), then saves it under the server's name (session-3_12.0-63.5s.csv).
  async #export() {
    if (!this.main || this.exportRun) return;
    const r = this.refs;
    const fields = this.#exportFields();
    if (!fields.length) { toast('Choose at least one group of columns', 'error'); return; }
    const q = new URLSearchParams({ fields: fields.join(',') });
    const range = this.zoom;
    if (range) {
      q.set('from', (this.main.t0 + Math.max(0, range.min)).toFixed(3));
      q.set('to', (this.main.t0 + range.max).toFixed(3));
    }
    const controller = new AbortController();
    this.exportRun = { cancel: () => controller.abort() };
    setHidden(r.exportBox, false);
    r.export.disabled = true;
    const started = performance.now();
    try {
      const res = await fetch(`/api/sessions/${this.sessionId}/export.csv?${q}`, { signal: controller.signal });
      if (!res.ok) {
        let body = null;
        try { body = await res.json(); } catch { /* not JSON */ }
        throw new RestError(res.status, body);
      }
      const total = Number(res.headers.get('X-Row-Count'));
      const name = /filename="([^"]+)"/.exec(res.headers.get('Content-Disposition') ?? '')?.[1] ?? `session-${this.sessionId}.csv`;
      const reader = res.body.getReader();
      const chunks = [];
      let bytes = 0, lines = 0, shown = 0;
      for (;;) {
        const { done, value } = await reader.read();
        if (done) break;
        chunks.push(value);
        bytes += value.length;
        for (let k = 0; k < value.length; k++) if (value[k] === 10) lines += 1;
        const now = performance.now();
        if (now - shown > 100) {
          shown = now;
          const f = Number.isFinite(total) && total > 0 ? Math.min(1, (lines - 1) / total) : 0;
          r.exportBar.style.width = `${(f * 100).toFixed(1)}%`;
          setText(r.exportText, `${name}: ${(f * 100).toFixed(0)} % · ${(bytes / 1e6).toFixed(1)} MB · ${((bytes / 1e6) / ((now - started) / 1000)).toFixed(1)} MB/s`);
        }
      }
      r.exportBar.style.width = '100%';
      setText(r.exportText, `${name}: ${(bytes / 1e6).toFixed(1)} MB, ${Math.max(0, lines - 1)} rows`);
      const url = URL.createObjectURL(new Blob(chunks, { type: 'text/csv' }));
      const a = document.createElement('a');
      a.href = url;
      a.download = name;
      document.body.append(a);
      a.click();
      a.remove();
      setTimeout(() => URL.revokeObjectURL(url), 60000);
      toast(`Exported ${name} (${(bytes / 1e6).toFixed(1)} MB)`, 'ok');
    } catch (e) {
      if (e.name === 'AbortError') toast('Export cancelled', 'info');
      else reportRefusal('CSV export', e);
    } finally {
      this.exportRun = null;
      r.export.disabled = false;
      setTimeout(() => setHidden(r.exportBox, true), 4000);
    }
  }

  async #saveNotes() {
    try {
      await api('PATCH', `/api/sessions/${this.sessionId}`, { notes: this.refs.notes.value });
      toast('Notes saved', 'ok');
    } catch (e) {
      reportRefusal('Saving the notes', e);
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
      reportRefusal('Deleting the session', e);
    }
  }
}

// sig=position.theta_4,new1.beta_3 -> [{plot, column}]
function parseSignals(text) {
  if (!text) return null;
  const out = [];
  for (const item of text.split(',')) {
    const dot = item.indexOf('.');
    if (dot <= 0) continue;
    const plot = item.slice(0, dot), column = item.slice(dot + 1);
    if (/^[a-z0-9_]+$/i.test(plot) && /^[a-z0-9_]+$/i.test(column)) out.push({ plot, column });
  }
  return out;
}

function plotTitle(key, signals) {
  const builtin = PLOTS.find((p) => p.key === key);
  if (builtin) return builtin.title.replace(/ \(.*$/, '');
  const keys = [...new Set(signals.map((s) => s.plot).filter((k) => !PLOTS.some((p) => p.key === k)))];
  return `plot ${keys.indexOf(key) + 1}`;
}

// A fault's value and limit, a parameter change's old and new value.
function eventValues(e) {
  if (e.kind === 'param_change' && e.new_value != null) {
    return ` <span class="num muted">${esc(fmtNum(e.old_value))} → ${esc(fmtNum(e.new_value))}</span>`;
  }
  if (e.kind === 'fault' && e.new_value != null) {
    return ` <span class="num">${esc(fmtNum(e.new_value))}${e.old_value != null ? ` <span class="muted">(limit ${esc(fmtNum(e.old_value))})</span>` : ''}</span>`;
  }
  return '';
}

function fmtNum(v) {
  if (v == null || !Number.isFinite(Number(v))) return '–';
  const x = Number(v);
  return Math.abs(x) >= 100 ? x.toFixed(1) : Math.abs(x) >= 1 ? x.toFixed(3) : x.toPrecision(3);
}
