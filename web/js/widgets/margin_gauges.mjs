// Singularity margin gauges: the platform and each leg (the smallest of its I1, I2, I3, II
// margins, named), coloured against the warn and stop levels that the state carries, with a
// latched minimum: a mark at the lowest value of the last LATCH_S seconds, so that a dip that
// came and went is still seen. Rows turn yellow below the warn level (the virtual wall pushes)
// and red near the stop level (within a fifth of the band above it) and below it.
import { esc, setText } from '../dom.mjs';

export const LATCH_S = 5;
const NEAR_STOP = 0.2; // share of the warn..stop band above the stop level that is "near stop"

// The named minimum of a leg's margins.
function legMin(l) {
  let name = 'I1';
  for (const m of ['I2', 'I3', 'II']) if (l[m] < l[name]) name = m;
  return { value: l[name], which: name };
}

export class MarginGauges {
  constructor(root) {
    const rows = ['platform', 'leg 1', 'leg 2', 'leg 3'];
    root.innerHTML = rows.map((label) => `
      <div class="gauge"><span class="label">${esc(label)}<i class="which"></i></span>
        <div class="track"><div class="fill"></div><div class="mark warn"></div><div class="mark stop"></div>
          <div class="mark low" title="lowest in the last ${LATCH_S} s"></div></div>
        <span class="value">–</span></div>`).join('') +
      `<div class="gauge-note muted" data-ref="note">–</div>
       <div class="gauge-legend">0 = singular · yellow mark: warn (virtual wall) · red mark: stop (fault) · black tick: lowest in the last ${LATCH_S} s</div>`;
    this.rows = [...root.querySelectorAll('.gauge')].map((g) => ({
      fill: g.querySelector('.fill'), warn: g.querySelector('.mark.warn'), stop: g.querySelector('.mark.stop'),
      low: g.querySelector('.mark.low'), which: g.querySelector('.which'), value: g.querySelector('.value'), node: g,
      history: [], // [{t, v, name}], the last LATCH_S seconds
    }));
    this.note = root.querySelector('[data-ref="note"]');
  }

  // Forgets the latched minima (after a reconnect: the history has a gap).
  reset() {
    for (const r of this.rows) r.history = [];
  }

  // margins: state.margins ({platform:{inv_cond}, legs:[{I1,I2,I3,II}], warn, stop}); t: state time, s.
  update(margins, t) {
    const { warn, stop } = margins;
    const values = [{ value: margins.platform.inv_cond, which: '' }, ...margins.legs.map(legMin)];
    const titles = [
      `platform inverse condition number ${margins.platform.inv_cond.toFixed(3)}, sigma_min ${margins.platform.sigma_min?.toFixed(4) ?? '–'}`,
      ...margins.legs.map((l) => `I1 ${l.I1.toFixed(3)} · I2 ${l.I2.toFixed(3)} · I3 ${l.I3.toFixed(3)} · II ${l.II.toFixed(3)}`),
    ];
    let lowest = null;
    values.forEach(({ value: v, which }, i) => {
      const r = this.rows[i];
      const name = i === 0 ? 'platform' : `leg ${i} ${which}`;
      r.history.push({ t, v, name });
      while (r.history.length && (r.history[0].t < t - LATCH_S || r.history[0].t > t)) r.history.shift();
      const low = r.history.reduce((a, h) => (h.v < a.v ? h : a), r.history[r.history.length - 1]);
      if (!lowest || low.v < lowest.v) lowest = low;
      const state = stateOf(v, warn, stop);
      const lowState = stateOf(low.v, warn, stop);
      const cls = `fill ${state}`;
      if (r.fill.className !== cls) r.fill.className = cls;
      r.node.dataset.state = state === 'ok' && lowState !== 'ok' ? `was-${lowState}` : state;
      r.fill.style.width = `${clamp01(v) * 100}%`;
      r.warn.style.left = `${clamp01(warn) * 100}%`;
      r.stop.style.left = `${clamp01(stop) * 100}%`;
      r.low.style.left = `${clamp01(low.v) * 100}%`;
      setText(r.which, which ? ` ${which}` : '');
      setText(r.value, v.toFixed(3));
      r.node.title = `${titles[i]} · lowest in the last ${LATCH_S} s: ${low.v.toFixed(3)}`;
    });
    const state = lowest ? stateOf(lowest.v, warn, stop) : 'ok';
    this.note.className = `gauge-note ${state}`;
    setText(this.note, lowest
      ? `lowest in the last ${LATCH_S} s: ${lowest.name} ${lowest.v.toFixed(3)}` +
        (state === 'stop' ? ' — at the stop level' : state === 'near' ? ' — near the stop level' : state === 'warn' ? ' — the wall pushes back' : '')
      : '–');
  }
}

function stateOf(v, warn, stop) {
  if (v <= stop) return 'stop';
  if (v <= stop + NEAR_STOP * (warn - stop)) return 'near';
  if (v <= warn) return 'warn';
  return 'ok';
}

const clamp01 = (x) => Math.max(0, Math.min(1, x));
