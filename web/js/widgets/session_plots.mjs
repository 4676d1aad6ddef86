// Stacked time plots of a recorded session (uPlot): one shared time axis, a shared cursor,
// drag to zoom (all plots), double-click to zoom out, mode bands behind the curves, event
// markers, a pinned instant, and an optional second session overlaid (dashed) on the same axes
// (the time axis stays the main session's). Any logged column can be added to a plot or to a
// new plot of its own (`signals`).
import uPlot from 'uplot';
import { rpyOfQuat } from '../format.mjs';

export const MODE_COLORS = {
  disabled: '#6b7482', hold: '#0b72b9', guide: '#1f9d55', jog: '#c77d0a', playback: '#7a4fc2', fault: '#d23a30',
};
const EVENT_COLORS = { fault: '#d23a30', mode_change: '#0b72b9', param_change: '#7a4fc2', fault_reset: '#1f9d55' };
const XYZ = ['#d23a30', '#1f9d55', '#1d6fd6'];
const LEGS = ['#0b72b9', '#5fa8dc', '#a9d0ee', '#d97a0b', '#f0a84c', '#f7cf97', '#1f9d55', '#62c08a', '#a7dfbe'];

const PICKED = ['#e8590c', '#0ca678', '#ae3ec9', '#1c7ed6', '#f59f00', '#495057', '#d6336c', '#2b8a3e'];

// Each plot: key (in links), title, unit, and how to derive its curves from the sample columns
// (by name). Picked signals are added to a plot as they are logged (SI units).
export const PLOTS = [
  { key: 'position', title: 'Position (z on the right axis)', unit: 'mm', right: 'z mm',
    curves: (c) => ['x', 'y', 'z'].map((a, i) => ({ label: a, color: XYZ[i], values: scale(c[`p_${a}`], 1000), right: a === 'z' })) },
  { key: 'orientation', title: 'Orientation (roll, pitch, yaw)', unit: '°', curves: orientation },
  { key: 'gripper', title: 'Gripper', unit: 'mm', curves: (c) => [
      { label: 'opening', color: '#d9a400', values: scale(c.gripper_opening, 1000) },
      { label: 'offset', color: '#6b7482', values: scale(c.gripper_offset, 1000) }] },
  { key: 'margins', title: 'Singularity margins (0 = singular; dashed: warn and stop levels)', unit: '', levels: true, fromZero: true, curves: margins },
  { key: 'torques', title: 'Motor torques', unit: 'N m', curves: torques },
];

function scale(values, k) {
  return values ? values.map((v) => (v == null ? null : v * k)) : null;
}

function orientation(c) {
  if (!c.q_w) return [];
  const out = [[], [], []];
  for (let i = 0; i < c.q_w.length; i++) {
    const q = [c.q_w[i], c.q_x[i], c.q_y[i], c.q_z[i]];
    if (q.some((v) => v == null)) { out.forEach((o) => o.push(null)); continue; }
    const n = Math.hypot(...q) || 1;
    rpyOfQuat(q.map((v) => v / n)).forEach((a, k) => out[k].push((a * 180) / Math.PI));
  }
  return ['roll', 'pitch', 'yaw'].map((label, k) => ({ label, color: XYZ[k], values: out[k] }));
}

function margins(c) {
  const curves = [{ label: 'platform', color: '#1b2129', values: c.platform_inv_cond }];
  for (let leg = 1; leg <= 3; leg++) {
    const cols = ['I1', 'I2', 'I3', 'II'].map((m) => c[`leg${leg}_${m}`]).filter(Boolean);
    if (!cols.length) continue;
    const values = cols[0].map((_, i) => Math.min(...cols.map((col) => col[i] ?? Infinity)));
    curves.push({ label: `leg ${leg}`, color: LEGS[(leg - 1) * 3], values: values.map((v) => (v === Infinity ? null : v)) });
  }
  return curves;
}

function torques(c) {
  const names = Object.keys(c).filter((n) => /^torque/.test(n)).sort((a, b) => a.localeCompare(b, undefined, { numeric: true }));
  return names.map((n, i) => ({ label: n.replace(/^torque_?/, 'τ'), color: LEGS[i % LEGS.length], values: c[n] }));
}

// Columns of a samples response by name.
export function columnsByName(samples) {
  return Object.fromEntries((samples.columns ?? []).map((col) => [col.name, col.values]));
}

// The plots to draw: the built-in ones with the signals picked for them, then a plot for each
// new plot key ('new1', ...) holding its signals. signals: [{plot, column}]; units: {column: unit}.
function plotsWith(signals, units) {
  const picked = (key) => signals.filter((s) => s.plot === key);
  const pickedCurves = (key, offset = 0) => (c) => picked(key).map((s, i) => ({
    label: s.column, color: PICKED[(i + offset) % PICKED.length], values: c[s.column] ?? null, picked: true }));
  const defs = PLOTS.map((d) => {
    if (!picked(d.key).length) return d;
    const extra = pickedCurves(d.key);
    return { ...d, curves: (c) => [...d.curves(c), ...extra(c)] };
  });
  const extraKeys = [...new Set(signals.map((s) => s.plot).filter((k) => !PLOTS.some((d) => d.key === k)))];
  extraKeys.forEach((key, n) => {
    const cols = picked(key).map((s) => s.column);
    const unitsHere = [...new Set(cols.map((c) => units[c] ?? ''))];
    defs.push({ key, title: `Plot ${n + 1}: ${cols.join(', ')}`, unit: unitsHere.length === 1 ? unitsHere[0] : unitsHere.join(', '),
      curves: pickedCurves(key, n) });
  });
  return defs;
}

export class SessionPlots {
  // handlers: {onCursor(tRel|null), onPin(tRel), onZoom(min|null, max|null)}
  constructor(root, handlers) {
    this.root = root;
    this.handlers = handlers;
    this.plots = [];
    this.bands = [];
    this.events = [];
    this.levels = null;
    this.pinned = null;
    this.syncKey = `review-${Math.random().toString(36).slice(2)}`;
    this.resize = new ResizeObserver(() => this.#fit());
    this.resize.observe(root);
  }

  // main: {t: [rel s], cols, mode: [names]}; compare: same or null; events: [{t (rel), kind, name}];
  // range: {min, max} of the time axis (the main session's); signals: [{plot, column}] picked;
  // units: {column: unit}.
  setData({ main, compare, events, levels, range, signals = [], units = {} }) {
    this.events = events;
    this.levels = levels;
    this.bands = modeBands(main.t, main.mode);
    this.#destroy();
    const width = this.#width();
    const sets = [main, compare].filter(Boolean);
    this.defs = plotsWith(signals, units);
    for (const def of this.defs) {
      const curvesPer = sets.map((s) => def.curves(s.cols).filter((c) => c.values));
      if (!curvesPer[0]?.length) continue;
      const tables = curvesPer.map((curves, k) => [sets[k].t, ...curves.map((c) => c.values)]);
      const data = tables.length > 1 ? uPlot.join(tables) : tables[0];
      const series = [{ label: 't (s)', value: (u, v) => (v == null ? '–' : v.toFixed(3)) }];
      curvesPer.forEach((curves, k) => {
        for (const c of curves) {
          series.push({
            label: k ? `${c.label} (cmp)` : c.label, stroke: c.color, width: k ? 1 : 1.4, scale: c.right ? 'y2' : 'y',
            dash: k ? [5, 4] : undefined, alpha: k ? 0.8 : 1, spanGaps: true,
            value: (u, v) => (v == null ? '–' : Math.abs(v) >= 100 ? v.toFixed(1) : v.toFixed(3)),
          });
        }
      });
      const title = document.createElement('div');
      title.className = 'plot-title';
      title.dataset.plot = def.key;
      title.textContent = def.unit ? `${def.title} [${def.unit}]` : def.title;
      this.root.append(title);
      const holder = document.createElement('div');
      this.root.append(holder);
      const u = new uPlot(this.#options(width, series, def), data, holder);
      u.krhrDef = def;
      this.plots.push(u);
      if (range) u.setScale('x', range);
    }
  }

  // Empties the plots (while another session loads).
  clear() {
    this.#destroy();
  }

  // The plots drawn, for the signal picker: [{key, title}].
  get drawn() {
    return this.plots.map((u) => ({ key: u.krhrDef.key, title: u.krhrDef.title }));
  }

  #options(width, series, def) {
    return {
      width, height: 140,
      series,
      scales: {
        x: { time: false },
        y: def.fromZero ? { range: (u, min, max) => [0, Math.max(1, max)] } : {},
        ...(def.right ? { y2: {} } : {}),
      },
      // Every plot has a right axis of the same width, so that the time axes line up.
      axes: [{ size: 28 }, { size: 52, label: def.unit || ' ', labelSize: 14 },
        def.right ? { scale: 'y2', side: 1, size: 52, label: def.right, labelSize: 14, grid: { show: false } }
          : { scale: 'y', side: 1, size: 52, label: ' ', labelSize: 14, grid: { show: false }, ticks: { show: false },
              values: (u, splits) => splits.map(() => '') }],
      legend: { show: true, live: true },
      cursor: {
        y: false,
        sync: { key: this.syncKey, setSeries: false },
        drag: { x: true, y: false, setScale: false },
      },
      select: { show: true },
      hooks: {
        drawClear: [(u) => this.#drawBands(u)],
        draw: [(u) => this.#drawMarkers(u, def)],
        setSelect: [(u) => this.#onSelect(u)],
        setCursor: [(u) => this.#onCursor(u)],
        ready: [(u) => this.#bindClicks(u)],
      },
    };
  }

  #bindClicks(u) {
    let down = null;
    u.over.addEventListener('mousedown', (e) => { down = e.clientX; });
    u.over.addEventListener('mouseup', (e) => {
      if (down !== null && Math.abs(e.clientX - down) < 3) {
        const t = u.posToVal(u.cursor.left, 'x');
        if (Number.isFinite(t)) this.pin(t, true);
      }
      down = null;
    });
    u.over.addEventListener('dblclick', () => this.handlers.onZoom(null, null));
    u.over.addEventListener('mouseleave', () => this.handlers.onCursor(null));
  }

  #onSelect(u) {
    if (u.select.width < 3) return;
    const min = u.posToVal(u.select.left, 'x');
    const max = u.posToVal(u.select.left + u.select.width, 'x');
    u.setSelect({ left: 0, top: 0, width: 0, height: 0 }, false);
    this.handlers.onZoom(min, max);
  }

  #onCursor(u) {
    if (u !== this.plots[0] || u.cursor.left == null || u.cursor.left < 0) return;
    const t = u.posToVal(u.cursor.left, 'x');
    if (Number.isFinite(t)) this.handlers.onCursor(t);
  }

  pin(t, fromUser = false) {
    this.pinned = t;
    for (const u of this.plots) u.redraw(false, false);
    if (fromUser) this.handlers.onPin(t);
  }

  setRange(min, max) {
    for (const u of this.plots) u.setScale('x', { min, max });
  }

  get range() {
    const x = this.plots[0]?.scales.x;
    return x && Number.isFinite(x.min) ? { min: x.min, max: x.max } : null;
  }

  // Moves the shared cursor to t (s, relative) as if the mouse were there.
  moveCursor(t) {
    const u = this.plots[0];
    if (!u) return;
    const place = () => u.setCursor({ left: u.valToPos(t, 'x'), top: 20 });
    place();
    requestAnimationFrame(place); // again once laid out
  }

  // Every legend shows the values of the point at t (or the nearest one), whatever pixel the
  // cursor rounded to. After the plots have laid themselves out (the next frame).
  legendAt(t) {
    const apply = () => {
      for (const u of this.plots) {
        const ts = u.data[0];
        if (!ts?.length) continue;
        let lo = 0, hi = ts.length - 1;
        while (hi - lo > 1) {
          const mid = (lo + hi) >> 1;
          if (ts[mid] <= t) lo = mid; else hi = mid;
        }
        u.setLegend({ idx: Math.abs(ts[hi] - t) < Math.abs(ts[lo] - t) ? hi : lo }, false);
      }
    };
    apply();
    requestAnimationFrame(() => requestAnimationFrame(apply));
  }

  #drawBands(u) {
    const { ctx, bbox } = u;
    ctx.save();
    ctx.globalAlpha = 0.1;
    for (const b of this.bands) {
      const x0 = u.valToPos(b.t0, 'x', true), x1 = u.valToPos(b.t1, 'x', true);
      const left = Math.max(bbox.left, x0), right = Math.min(bbox.left + bbox.width, x1);
      if (right <= left) continue;
      ctx.fillStyle = MODE_COLORS[b.mode] ?? '#999';
      ctx.fillRect(left, bbox.top, right - left, bbox.height);
    }
    ctx.restore();
  }

  #drawMarkers(u, def) {
    const { ctx, bbox } = u;
    const px = (t) => u.valToPos(t, 'x', true);
    ctx.save();
    if (def.levels && this.levels) {
      for (const [level, color] of [[this.levels.warn, '#d89614'], [this.levels.stop, '#d23a30']]) {
        if (!Number.isFinite(level)) continue;
        const y = u.valToPos(level, 'y', true);
        if (y < bbox.top || y > bbox.top + bbox.height) continue;
        ctx.strokeStyle = color;
        ctx.setLineDash([6, 4]);
        ctx.lineWidth = 1;
        ctx.beginPath(); ctx.moveTo(bbox.left, y); ctx.lineTo(bbox.left + bbox.width, y); ctx.stroke();
      }
      ctx.setLineDash([]);
    }
    for (const e of this.events) {
      const x = px(e.t);
      if (x < bbox.left || x > bbox.left + bbox.width) continue;
      ctx.strokeStyle = EVENT_COLORS[e.kind] ?? '#8893a3';
      ctx.lineWidth = e.kind === 'fault' ? 2 : 1;
      ctx.globalAlpha = e.kind === 'fault' ? 0.9 : 0.55;
      ctx.beginPath(); ctx.moveTo(x, bbox.top); ctx.lineTo(x, bbox.top + bbox.height); ctx.stroke();
    }
    ctx.globalAlpha = 1;
    if (Number.isFinite(this.pinned)) {
      const x = px(this.pinned);
      if (x >= bbox.left && x <= bbox.left + bbox.width) {
        ctx.strokeStyle = '#1b2129';
        ctx.lineWidth = 1.5;
        ctx.beginPath(); ctx.moveTo(x, bbox.top); ctx.lineTo(x, bbox.top + bbox.height); ctx.stroke();
      }
    }
    ctx.restore();
  }

  #width() {
    return Math.max(320, this.root.clientWidth - 4);
  }

  #fit() {
    const width = this.#width();
    for (const u of this.plots) if (Math.abs(u.width - width) > 2) u.setSize({ width, height: 140 });
  }

  #destroy() {
    for (const u of this.plots) u.destroy();
    this.plots = [];
    this.root.innerHTML = '';
  }

  // Total number of plotted points (tests: the plot draws points).
  get pointCount() {
    return this.plots.reduce((n, u) => n + u.data.slice(1).reduce((m, s) => m + s.filter((v) => v != null).length, 0), 0);
  }
}

function modeBands(t, mode) {
  const bands = [];
  if (!t?.length || !mode?.length) return bands;
  let start = 0;
  for (let i = 1; i <= t.length; i++) {
    if (i === t.length || mode[i] !== mode[start]) {
      bands.push({ mode: mode[start], t0: t[start], t1: t[Math.min(i, t.length - 1)] });
      start = i;
    }
  }
  return bands;
}
