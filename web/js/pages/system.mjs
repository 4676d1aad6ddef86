// System: drives and their CiA 402 states, bus load per bus, loop timing, telemetry of this
// client, connected clients and the software version (GET /api/status); in simulation, faults
// to rehearse (sim_fault).
import uPlot from 'uplot';
import { esc, mount, setHidden, setText } from '../dom.mjs';
import { fixed, pct } from '../format.mjs';
import { onFrame } from '../frame_loop.mjs';
import { get } from '../rest.mjs';
import { reportRefusal, toast } from '../toast.mjs';

const HISTORY_S = 120;
const SAMPLE_MS = 250;
const BUS_LIMIT = 0.9; // the station refuses a drive plan above 90 %

// The faults a rehearsal offers (sim_fault specs: kind, whether it names a drive or a bus).
const FAULT_KINDS = [
  { kind: 'drive', label: 'drive fault, EMCY 0x2310 (30)', target: 'drive', suffix: ':emcy' },
  { kind: 'silent', label: 'silent drive, 1 s (31)', target: 'drive', suffix: '' },
  { kind: 'busoff', label: 'bus-off, 1 s (32)', target: 'bus', suffix: '' },
  { kind: 'encoder_noise', label: 'encoder noise, 1 s (14)', target: 'drive', suffix: '' },
  { kind: 'torque_saturation', label: 'torque saturation, 2 s (20)', target: 'drive', suffix: '' },
];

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
          <div class="card" data-ref="rehearsal"><div class="card-head"><h2>Rehearse a fault</h2><span class="badge">simulation</span></div>
            <p class="muted" data-ref="rehearsalNote">Injects a fault into the simulated drives or buses; the station reacts as to the real one: fault code and text, damped stop, a black box in the session. Then reset the fault on Operate.</p>
            <div data-ref="rehearsalForm">
              <dl class="kv">
                <dt><label for="sim-fault-kind">fault</label></dt><dd><select id="sim-fault-kind" data-ref="faultKind" style="max-width:100%">${FAULT_KINDS.map((k) => `<option value="${k.kind}">${esc(k.label)}</option>`).join('')}</select></dd>
                <dt><label for="sim-fault-target">where</label></dt><dd><select id="sim-fault-target" data-ref="faultTarget" style="max-width:100%"></select></dd>
                <dt><label for="sim-fault-at">at session time (s)</label></dt><dd><input id="sim-fault-at" type="number" min="0" step="0.5" data-ref="faultAt" placeholder="now"></dd>
              </dl>
              <div class="row" style="margin-top:8px"><button type="button" data-ref="faultInject">Inject (simulation)</button>
                <span class="mono muted" data-ref="faultSpec"></span></div>
            </div></div>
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
    this.faultBuses = [];
    this.refs.faultKind.addEventListener('change', () => this.#fillTargets());
    this.refs.faultTarget.addEventListener('change', () => this.#showSpec());
    this.refs.faultAt.addEventListener('input', () => this.#showSpec());
    this.refs.faultInject.addEventListener('click', () => this.#inject());
    model.addEventListener('role', () => this.#rehearsalState());
    model.addEventListener('hello', (e) => {
      this.faultBuses = e.detail.sim?.fault_buses ?? [];
      this.#fillTargets();
      this.#rehearsalState();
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

  // Offered only in simulation; with real drives the card says why it is not there.
  #rehearsalState() {
    const simulated = this.model.simulated;
    setHidden(this.refs.rehearsalForm, !simulated);
    setText(this.refs.rehearsalNote, simulated
      ? 'Injects a fault into the simulated drives or buses; the station reacts as to the real one: fault code and text, damped stop, a black box in the session. Then reset the fault on Operate.'
      : 'Only in simulation: this station runs real drives, into which no fault is injected.');
    this.refs.faultInject.disabled = !simulated || !this.model.isOperator;
    this.refs.faultInject.title = this.model.isOperator ? '' : 'needs the operator lease';
  }

  #fillTargets() {
    const kind = FAULT_KINDS.find((k) => k.kind === this.refs.faultKind.value) ?? FAULT_KINDS[0];
    const options = [];
    let joint = 0;
    for (const bus of this.faultBuses) {
      if (kind.target === 'bus') options.push(`<option value="${esc(bus.name)}">${esc(bus.name)}</option>`);
      for (const node of bus.nodes) {
        const name = `th_${Math.floor(joint / 3) + 1}${(joint % 3) + 1}`;
        if (kind.target === 'drive') options.push(`<option value="${esc(`${bus.name}:${node}`)}">${esc(`${bus.name} node ${node} (${name})`)}</option>`);
        joint += 1;
      }
    }
    this.refs.faultTarget.innerHTML = options.join('');
    this.#showSpec();
  }

  #spec() {
    const kind = FAULT_KINDS.find((k) => k.kind === this.refs.faultKind.value) ?? FAULT_KINDS[0];
    const at = this.refs.faultAt.value.trim();
    return `${kind.kind}:${this.refs.faultTarget.value}${kind.suffix}${at === '' ? '' : `@${at}`}`;
  }

  #showSpec() {
    setText(this.refs.faultSpec, this.#spec());
  }

  async #inject() {
    const spec = this.#spec();
    try {
      const ack = await this.connection.send('sim_fault', { spec });
      toast(`Simulation: ${ack.fault ?? spec}`, 'info');
    } catch (e) {
      reportRefusal('Rehearse a fault', e);
    }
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
