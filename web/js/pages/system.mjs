// System: drives and their CiA 402 states, bus load per bus, loop timing, telemetry of this
// client, connected clients and the software version (GET /api/status).
import uPlot from 'uplot';
import { esc, mount, setText } from '../dom.mjs';
import { fixed, pct } from '../format.mjs';
import { onFrame } from '../frame_loop.mjs';
import { get } from '../rest.mjs';

const HISTORY_S = 120;
const SAMPLE_MS = 250;
const BUS_LIMIT = 0.9; // the station refuses a drive plan above 90 %

const driveClass = (d) => (d.fault ? 'bad' : !d.fresh ? 'warn' : d.state === 'operation enabled' ? 'ok' : '');

export class SystemPage {
  constructor(root, { connection, model }) {
    this.connection = connection;
    this.model = model;
    this.visible = false;
    this.refs = mount(root, `
      <div class="cards">
        <div class="card"><div class="card-head"><h2>Drives</h2><span class="right muted">CiA 402, cyclic synchronous torque</span></div>
          <table><thead><tr><th>drive</th><th>state</th><th>feedback</th><th>fault</th></tr></thead>
          <tbody data-ref="drives"></tbody></table></div>
        <div class="stack">
          <div class="card"><div class="card-head"><h2>CAN bus load</h2><span class="right muted">limit 90 %</span></div>
            <div data-ref="buses"><span class="muted">–</span></div></div>
          <div class="card"><div class="card-head"><h2>Control loop</h2></div>
            <dl class="kv">
              <dt>rate</dt><dd data-ref="rate">–</dd>
              <dt>wake-up latency p99 / max</dt><dd data-ref="latency">–</dd>
              <dt>compute mean / max</dt><dd data-ref="compute">–</dd>
              <dt>overruns</dt><dd data-ref="overruns">–</dd>
            </dl>
            <div data-ref="plot" style="margin-top:10px"></div>
            <div class="mode-key"><span><i style="background:#d89614"></i>latency p99</span><span><i style="background:#0b72b9"></i>compute mean</span>
              <span class="muted">last ${HISTORY_S} s</span></div></div>
        </div>
        <div class="stack">
          <div class="card"><div class="card-head"><h2>This client</h2></div>
            <dl class="kv">
              <dt>states received</dt><dd data-ref="stateRate">–</dd>
              <dt>dropped (slow client)</dt><dd data-ref="dropped">–</dd>
              <dt>role</dt><dd data-ref="role">–</dd>
            </dl></div>
          <div class="card"><div class="card-head"><h2>Connected clients</h2><span class="right muted" data-ref="clientCount"></span></div>
            <table><thead><tr><th>id</th><th>role</th><th>address</th><th class="r">dropped</th></tr></thead>
            <tbody data-ref="clients"><tr><td colspan="4" class="muted">–</td></tr></tbody></table></div>
          <div class="card"><div class="card-head"><h2>Station</h2></div>
            <dl class="kv">
              <dt>software version</dt><dd data-ref="version">–</dd>
              <dt>robot</dt><dd data-ref="simulated">–</dd>
              <dt>protocol</dt><dd data-ref="protocol">–</dd>
            </dl></div>
        </div>
      </div>`);
    this.history = [[], [], []];
    this.plot = null;
    setInterval(() => this.#sample(), SAMPLE_MS);
    setInterval(() => { if (this.visible) this.#poll(); }, 2000);
    model.addEventListener('hello', (e) => {
      setText(this.refs.version, e.detail.version);
      setText(this.refs.simulated, e.detail.simulated ? 'simulated' : 'real drives');
      setText(this.refs.protocol, String(e.detail.protocol));
    });
    // Tables and text at most 10 times a second: enough to read, cheap to draw.
    let last = 0;
    onFrame((s, now) => {
      if (!s || !this.visible || now - last < 100) return;
      last = now;
      this.#render(s);
    });
  }

  show() {
    this.visible = true;
    this.#poll();
    if (!this.plot) this.#makePlot();
  }

  hide() {
    this.visible = false;
  }

  #makePlot() {
    const width = Math.max(260, this.refs.plot.clientWidth || 320);
    this.plot = new uPlot({
      width, height: 150,
      scales: { x: { time: false } },
      axes: [{ label: 's ago', size: 30 }, { label: 'µs', size: 46 }],
      series: [{ label: 't' },
        { label: 'latency p99', stroke: '#d89614', width: 1.5 },
        { label: 'compute mean', stroke: '#0b72b9', width: 1.5 }],
      legend: { show: false },
      cursor: { show: false, drag: { x: false, y: false } },
    }, this.#plotData(), this.refs.plot);
  }

  #plotData() {
    const now = performance.now() / 1000;
    return [this.history[0].map((t) => t - now), this.history[1], this.history[2]];
  }

  #sample() {
    const s = this.connection.latestState;
    if (!s) return;
    const t = performance.now() / 1000;
    this.history[0].push(t);
    this.history[1].push(s.timing.latency_us.p99);
    this.history[2].push(s.timing.compute_us.mean);
    while (this.history[0].length && this.history[0][0] < t - HISTORY_S) this.history.forEach((h) => h.shift());
    if (this.plot && this.visible) this.plot.setData(this.#plotData());
  }

  async #poll() {
    try {
      const st = await get('/api/status');
      setText(this.refs.version, st.version ?? '–');
      const c = st.clients ?? { list: [] };
      setText(this.refs.clientCount, `${c.count ?? c.list.length}`);
      this.refs.clients.innerHTML = c.list.length ? c.list.map((x) => `<tr><td class="num">${esc(x.id)}</td>
        <td>${x.role === 'operator' ? '<span class="badge run">operator</span>' : 'viewer'}</td>
        <td class="mono">${esc(x.remote)}</td><td class="num r">${esc(x.dropped)}</td></tr>`).join('')
        : '<tr><td colspan="4" class="muted">none</td></tr>';
    } catch {
      // offline: the banner says so
    }
  }

  #render(s) {
    const r = this.refs;
    r.drives.innerHTML = s.drives.map((d, i) => `<tr><td class="nowrap">leg ${Math.floor(i / 3) + 1} · joint ${(i % 3) + 1}</td>
      <td class="nowrap"><i class="state-dot ${driveClass(d)}"></i>${esc(d.state)}</td>
      <td>${d.fresh ? 'fresh' : '<b style="color:var(--warn)">stale</b>'}</td>
      <td>${d.fault ? '<span class="badge fault">fault</span>' : '–'}</td></tr>`).join('');
    r.buses.innerHTML = s.bus_load.length ? s.bus_load.map((load, i) => `
      <div class="gauge"><span class="label">bus ${i + 1}</span>
        <div class="track"><div class="fill ${load > BUS_LIMIT ? 'stop' : load > 0.85 ? 'warn' : ''}" style="width:${Math.min(100, load * 100)}%"></div>
        <div class="mark stop" style="left:${BUS_LIMIT * 100}%"></div></div>
        <span class="value">${pct(load)}</span></div>`).join('') : '<span class="muted">no buses</span>';
    const t = s.timing;
    setText(r.rate, `${fixed(t.rate_hz, 1)} Hz`);
    setText(r.latency, `${fixed(t.latency_us.p99, 0)} / ${fixed(t.latency_us.max, 0)} µs`);
    setText(r.compute, `${fixed(t.compute_us.mean, 1)} / ${fixed(t.compute_us.max, 1)} µs`);
    setText(r.overruns, String(t.overruns));
    setText(r.stateRate, `${this.connection.stateRate.toFixed(1)} per second`);
    setText(r.dropped, String(s.dropped));
    setText(r.role, this.model.role);
  }
}
