// Tune: every live parameter from hello with its unit, range and description. A change is sent
// on release (slider) or Enter (field), shown as applied only when the server acknowledges it;
// a refusal shows the server's reason and the field returns to the value in force.
// Safety-relevant parameters ask for confirmation first.
import { confirmDialog } from '../confirm_dialog.mjs';
import { $$, esc, mount, setText } from '../dom.mjs';
import { paramText } from '../format.mjs';

// Display groups by name prefix; anything else lands in "Other".
const GROUPS = [
  ['Hand-guiding', /^guide_/], ['Hold', /^hold_/], ['Reference update', /^(velocity|position)_threshold$/],
  ['Redundancy', /^(redundancy_|beta3_)/], ['Jog', /^jog_/], ['Playback', /^playback_/],
  ['Gripper', /^gripper_/], ['Safety limits', /^(margin_|torque_|contact_|collision_|tracking_)/],
];

const isAngle = (unit) => /^rad(\/s)?$/.test(unit);
const stepOf = (p) => (p.max - p.min === 1 && /_mode$/.test(p.name) ? 1 : 'any');

export class TunePage {
  constructor(root, { connection, model }) {
    this.connection = connection;
    this.model = model;
    this.rows = new Map();
    this.refs = mount(root, `
      <div class="layout">
        <div class="card"><div class="card-head"><h2>Live parameters</h2>
          <span class="right muted">applied on release or Enter · <span class="badge">safety</span> asks to confirm</span></div>
          <fieldset class="needs-operator"><table class="param-table">
            <thead><tr><th>parameter</th><th>value</th><th>unit</th><th>range</th><th>status</th></tr></thead>
            <tbody data-ref="body"><tr><td colspan="5" class="muted">waiting for the station…</td></tr></tbody>
          </table></fieldset></div>
        <div class="stack">
          <div class="card"><div class="card-head"><h2>Changes this session</h2></div>
            <table><tbody data-ref="log"><tr><td class="muted">none yet</td></tr></tbody></table></div>
        </div>
      </div>`);
    model.addEventListener('hello', () => this.#build());
    model.addEventListener('params', (e) => this.#refresh(e.detail));
    model.addEventListener('event', (e) => { if (e.detail.kind === 'param_change') this.#log(); });
  }

  #build() {
    const params = [...this.model.params.values()];
    const grouped = new Map();
    for (const p of params) {
      const group = GROUPS.find(([, re]) => re.test(p.name))?.[0] ?? 'Other';
      if (!grouped.has(group)) grouped.set(group, []);
      grouped.get(group).push(p);
    }
    const order = [...GROUPS.map(([g]) => g), 'Other'].filter((g) => grouped.has(g));
    this.refs.body.innerHTML = order.map((g) => `
      <tr><th colspan="5" style="padding-top:14px">${esc(g)}</th></tr>
      ${grouped.get(g).map((p) => `
        <tr data-param="${esc(p.name)}">
          <td><div class="name">${esc(p.name)}${p.safety ? '<span class="badge" title="safety-relevant: asks for confirmation">safety</span>' : ''}</div>
              <div class="desc">${esc(p.description)}</div></td>
          <td><div class="row" style="flex-wrap:nowrap">
              <input type="range" min="${p.min}" max="${p.max}" step="${stepOf(p) === 1 ? 1 : (p.max - p.min) / 1000}" aria-label="${esc(p.name)}">
              <input type="number" min="${p.min}" max="${p.max}" step="${stepOf(p)}" aria-label="${esc(p.name)} value"></div></td>
          <td class="muted">${esc(p.unit)}<div class="muted num" data-deg></div></td>
          <td class="range">${paramText(p.min, p.min, p.max)} … ${paramText(p.max, p.min, p.max)}</td>
          <td class="outcome"></td>
        </tr>`).join('')}`).join('');
    this.rows.clear();
    for (const tr of $$('tr[data-param]', this.refs.body)) {
      const p = this.model.param(tr.dataset.param);
      const row = {
        tr, p,
        slider: tr.querySelector('input[type="range"]'),
        field: tr.querySelector('input[type="number"]'),
        deg: tr.querySelector('[data-deg]'),
        outcome: tr.querySelector('.outcome'),
        busy: false,
      };
      this.rows.set(p.name, row);
      row.slider.addEventListener('input', () => { row.field.value = paramText(Number(row.slider.value), p.min, p.max); this.#showDeg(row, Number(row.slider.value)); });
      row.slider.addEventListener('change', () => this.#apply(row, Number(row.slider.value)));
      row.field.addEventListener('keydown', (e) => { if (e.key === 'Enter') { e.preventDefault(); this.#apply(row, row.field.valueAsNumber); } });
      row.field.addEventListener('change', () => this.#apply(row, row.field.valueAsNumber));
      this.#show(row);
    }
    this.#log();
  }

  #showDeg(row, value) {
    setText(row.deg, isAngle(row.p.unit) && Number.isFinite(value) ? `${((value * 180) / Math.PI).toFixed(1)}°${row.p.unit === 'rad/s' ? '/s' : ''}` : '');
  }

  #show(row, force = false) {
    const { p } = row;
    row.slider.value = p.value;
    if (force || document.activeElement !== row.field) row.field.value = paramText(p.value, p.min, p.max);
    this.#showDeg(row, p.value);
  }

  #refresh(name) {
    if (name === null) return;
    const row = this.rows.get(name);
    if (row && !row.busy) this.#show(row);
  }

  #outcome(row, cls, text, title = '') {
    row.outcome.className = `outcome ${cls}`;
    row.outcome.textContent = text;
    row.outcome.title = title || text;
  }

  async #apply(row, value) {
    const { p } = row;
    if (row.busy || value === p.value) return;
    if (!Number.isFinite(value)) {
      this.#outcome(row, 'bad', 'enter a number');
      this.#show(row, true);
      return;
    }
    row.busy = true;
    try {
      if (p.safety) {
        const ok = await confirmDialog({
          title: `Change ${p.name}?`,
          html: `<p><b>${esc(p.name)}</b> is safety-relevant: ${esc(p.description.replace(/\.$/, ''))}.</p>
                 <p class="num">${esc(paramText(p.value, p.min, p.max))} → <b>${esc(paramText(value, p.min, p.max))}</b> ${esc(p.unit)}</p>`,
          ok: 'Apply',
        });
        if (!ok) {
          this.#outcome(row, 'wait', 'not changed');
          return;
        }
      }
      this.#outcome(row, 'wait', 'applying…');
      const ack = await this.connection.send('set_param', { name: p.name, value });
      const applied = Number.isFinite(ack.value) ? ack.value : value;
      p.value = applied;
      this.#outcome(row, 'ok', `✓ applied ${new Date().toLocaleTimeString()}`);
    } catch (e) {
      this.#outcome(row, 'bad', `✗ refused: ${e.message}`);
    } finally {
      row.busy = false;
      this.#show(row, true);
    }
  }

  #log() {
    const changes = this.model.events.filter((e) => e.kind === 'param_change').slice(-40).reverse();
    if (!changes.length) return;
    this.refs.log.innerHTML = changes.map((e) => {
      const p = this.model.param(e.name);
      const fmt = (v) => (p ? paramText(v, p.min, p.max) : String(v));
      return `<tr><td class="num muted">${e.t.toFixed(1)} s</td><td class="mono">${esc(e.name)}</td>
        <td class="num r">${esc(fmt(e.old))} → <b>${esc(fmt(e.new))}</b> ${esc(p?.unit ?? '')}</td></tr>`;
    }).join('');
  }
}
