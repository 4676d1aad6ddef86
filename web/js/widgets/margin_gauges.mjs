// Singularity margin gauges: the platform and each leg (the smallest of its I1, I2, I3, II
// margins), coloured against the warn and stop levels that the state carries.
import { esc, setText } from '../dom.mjs';

const SCALE = 1; // margins are dimensionless, 0 = singular, 1 = best

export class MarginGauges {
  constructor(root) {
    const rows = ['platform', 'leg 1', 'leg 2', 'leg 3'];
    root.innerHTML = rows.map((label) => `
      <div class="gauge"><span class="label">${esc(label)}</span>
        <div class="track"><div class="fill"></div><div class="mark warn"></div><div class="mark stop"></div></div>
        <span class="value">–</span></div>`).join('') +
      '<div class="gauge-legend">0 = singular · yellow mark: warn (virtual wall) · red mark: stop (fault)</div>';
    this.rows = [...root.querySelectorAll('.gauge')].map((g) => ({
      fill: g.querySelector('.fill'), warn: g.querySelector('.mark.warn'), stop: g.querySelector('.mark.stop'),
      value: g.querySelector('.value'), node: g,
    }));
  }

  // margins: state.margins, or {platform:{inv_cond}, legs:[{I1,I2,I3,II}], warn, stop}.
  update(margins) {
    const legMin = (l) => Math.min(l.I1, l.I2, l.I3, l.II);
    const values = [margins.platform.inv_cond, ...margins.legs.map(legMin)];
    const titles = [
      `platform inverse condition number ${margins.platform.inv_cond.toFixed(3)}, sigma_min ${margins.platform.sigma_min?.toFixed(4) ?? '–'}`,
      ...margins.legs.map((l) => `I1 ${l.I1.toFixed(3)} · I2 ${l.I2.toFixed(3)} · I3 ${l.I3.toFixed(3)} · II ${l.II.toFixed(3)}`),
    ];
    values.forEach((v, i) => {
      const r = this.rows[i];
      const cls = v <= margins.stop ? 'fill stop' : v <= margins.warn ? 'fill warn' : 'fill';
      if (r.fill.className !== cls) r.fill.className = cls;
      r.fill.style.width = `${Math.max(0, Math.min(1, v / SCALE)) * 100}%`;
      r.warn.style.left = `${(margins.warn / SCALE) * 100}%`;
      r.stop.style.left = `${(margins.stop / SCALE) * 100}%`;
      setText(r.value, v.toFixed(3));
      r.node.title = titles[i];
    });
  }
}
