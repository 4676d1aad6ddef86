// Tune: every live parameter from hello with its unit, range, default and description. A change
// is sent on release (slider) or Enter (field), shown as applied only when the server
// acknowledges it; a refusal shows the server's reason and the field returns to the value in
// force. Safety-relevant parameters ask for confirmation first. A reset per parameter and for
// all returns to the configured defaults. Named parameter sets (REST /api/param-sets) are saved
// from the live values, compared with them and with each other, and loaded: the changes they
// make are listed and confirmed first, and the station applies all of them or none.
// Live values survive a restart of the station (its database keeps them).
import { confirmDialog } from '../confirm_dialog.mjs';
import { $$, esc, mount, setText } from '../dom.mjs';
import { paramText } from '../format.mjs';
import { api, get } from '../rest.mjs';
import { reportRefusal, refusalText, toast } from '../toast.mjs';

// Display groups by name prefix; anything else lands in "Other".
const GROUPS = [
  ['Hand-guiding', /^guide_/], ['Hold', /^hold_/], ['Reference update', /^(velocity|position)_threshold$/],
  ['Redundancy', /^(redundancy_|beta3_)/], ['Jog', /^jog_/], ['Playback', /^(playback_|move_to_start)/],
  ['Gripper', /^gripper_/], ['Safety limits', /^(margin_|torque_|contact_|collision_|tracking_)/],
];

const isAngle = (unit) => /^rad(\/s)?$/.test(unit);
const stepOf = (p) => (p.max - p.min === 1 && /_mode$/.test(p.name) ? 1 : 'any');
const same = (a, b) => Math.abs(a - b) <= 1e-12 * Math.max(1, Math.abs(a), Math.abs(b));

export class TunePage {
  constructor(root, { connection, model }) {
    this.connection = connection;
    this.model = model;
    this.rows = new Map();
    this.sets = [];
    this.refs = mount(root, `
      <div class="layout tune">
        <div class="card param-card"><div class="card-head sticky-head"><h2>Live parameters</h2>
          <span class="right tune-status" data-ref="status" aria-live="polite">applied on release or Enter · <span class="badge">safety</span> asks to confirm</span>
          <fieldset class="needs-operator inline"><button type="button" class="small" data-ref="resetAll" title="every parameter back to its default (asks first)">Reset all</button></fieldset></div>
          <fieldset class="needs-operator"><table class="param-table">
            <thead><tr><th>parameter</th><th>value</th><th>unit</th><th>range</th><th class="r">default</th><th>status</th><th></th></tr></thead>
            <tbody data-ref="body"><tr><td colspan="7" class="muted">waiting for the station…</td></tr></tbody>
          </table></fieldset></div>
        <div class="stack">
          <div class="card"><div class="card-head"><h2>Parameter sets</h2>
            <span class="right"><button type="button" class="small" data-ref="refreshSets">Refresh</button></span></div>
            <fieldset class="needs-operator">
              <div class="row"><input type="text" data-ref="setName" placeholder="name of a new set" maxlength="64" style="flex:1">
                <button type="button" data-ref="saveSet" title="save the live values under this name">Save live values</button></div>
            </fieldset>
            <div class="row" style="margin-top:8px"><select data-ref="setList" style="flex:1" aria-label="parameter set"><option value="">saved sets…</option></select>
              <fieldset class="needs-operator inline"><button type="button" class="primary" data-ref="loadSet" title="apply the set (lists the changes first)">Load</button>
              <button type="button" class="danger" data-ref="deleteSet">Delete</button></fieldset></div>
            <div class="row" style="margin-top:8px"><label class="inline">compare with <select data-ref="compareWith" aria-label="compare with">
              <option value="">live values</option><option value="@defaults">defaults</option></select></label></div>
            <div class="set-compare" data-ref="compare"><p class="muted">Choose a set to compare it with the live values.</p></div></div>
          <div class="card"><div class="card-head"><h2>Changes this session</h2></div>
            <table><tbody data-ref="log"><tr><td class="muted">none yet</td></tr></tbody></table></div>
        </div>
      </div>`);
    const r = this.refs;
    model.addEventListener('hello', () => { this.#build(); this.#loadSets(); });
    model.addEventListener('params', (e) => { this.#refresh(e.detail); this.#renderCompare(); });
    model.addEventListener('event', (e) => { if (e.detail.kind === 'param_change') this.#log(); });
    r.resetAll.addEventListener('click', () => this.#resetAll());
    r.saveSet.addEventListener('click', () => this.#saveSet());
    r.loadSet.addEventListener('click', () => this.#loadSet());
    r.deleteSet.addEventListener('click', () => this.#deleteSet());
    r.refreshSets.addEventListener('click', () => this.#loadSets());
    r.setList.addEventListener('change', () => this.#renderCompare());
    r.compareWith.addEventListener('change', () => this.#renderCompare());
    r.body.addEventListener('click', (e) => {
      const b = e.target.closest('button[data-reset]');
      if (b) this.#resetOne(this.rows.get(b.dataset.reset));
    });
  }

  show() {
    this.#loadSets();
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
      <tr class="group"><th colspan="7">${esc(g)}</th></tr>
      ${grouped.get(g).map((p) => `
        <tr data-param="${esc(p.name)}">
          <td class="c-name"><div class="name">${esc(p.name)}${p.safety ? '<span class="badge" title="safety-relevant: asks for confirmation">safety</span>' : ''}</div>
              <div class="desc">${esc(p.description)}</div></td>
          <td class="c-value"><div class="row" style="flex-wrap:nowrap">
              <input type="range" min="${p.min}" max="${p.max}" step="${stepOf(p) === 1 ? 1 : (p.max - p.min) / 1000}" aria-label="${esc(p.name)}">
              <input type="number" min="${p.min}" max="${p.max}" step="${stepOf(p)}" aria-label="${esc(p.name)} value"></div></td>
          <td class="c-unit muted">${esc(p.unit)}<div class="muted num" data-deg></div></td>
          <td class="c-range range">${paramText(p.min, p.min, p.max)} … ${paramText(p.max, p.min, p.max)}</td>
          <td class="c-default num r" title="the configured value">${paramText(p.default ?? NaN, p.min, p.max)}</td>
          <td class="c-status outcome"></td>
          <td class="c-reset"><button type="button" class="icon small" data-reset="${esc(p.name)}" title="back to the default">↺</button></td>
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
        reset: tr.querySelector('[data-reset]'),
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
    const atDefault = !Number.isFinite(p.default) || same(p.value, p.default);
    row.tr.classList.toggle('changed', !atDefault);
    row.reset.disabled = atDefault;
  }

  #refresh(name) {
    if (name === null) {
      for (const row of this.rows.values()) if (!row.busy) this.#show(row);
      return;
    }
    const row = this.rows.get(name);
    if (row && !row.busy) this.#show(row);
  }

  #outcome(row, cls, text, title = '') {
    row.outcome.className = `c-status outcome ${cls}`;
    row.outcome.textContent = text;
    row.outcome.title = title || text;
    this.#status(cls, `${row.p.name}: ${text}`);
  }

  // The newest outcome, in the card's header (always visible).
  #status(cls, text) {
    const s = this.refs.status;
    s.className = `right tune-status ${cls}`;
    s.textContent = text;
    s.title = text;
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
      this.#outcome(row, 'bad', `✗ refused: ${refusalText(e)}`);
    } finally {
      row.busy = false;
      this.#show(row, true);
    }
  }

  // The changes `values` ({name: value}) would make to the live values: [{p, from, to}].
  #diff(values) {
    const out = [];
    for (const [name, to] of Object.entries(values)) {
      const p = this.model.param(name);
      if (p && !same(p.value, to)) out.push({ p, from: p.value, to });
    }
    return out;
  }

  // Confirms a list of changes (safety ones marked) and applies them through `send`, which
  // resolves with the server's answer ({changed: [...]}) or rejects with its refusal.
  async #applyMany(title, changes, send, okText) {
    if (!changes.length) {
      toast(`${title}: nothing would change`, 'info');
      return;
    }
    const safety = changes.filter((c) => c.p.safety).length;
    const ok = await confirmDialog({
      title, ok: okText,
      html: `<p>${changes.length} parameter${changes.length === 1 ? '' : 's'} change${changes.length === 1 ? 's' : ''}` +
        `${safety ? `, <b>${safety} of them safety-relevant</b>` : ''}. The station checks them together and applies all or none.</p>
        <table class="diff-table"><tbody>${changes.map((c) => `<tr><td class="mono">${esc(c.p.name)}${c.p.safety ? '<span class="badge">safety</span>' : ''}</td>
          <td class="num r">${esc(paramText(c.from, c.p.min, c.p.max))}</td><td>→</td><td class="num"><b>${esc(paramText(c.to, c.p.min, c.p.max))}</b> ${esc(c.p.unit)}</td></tr>`).join('')}</tbody></table>`,
    });
    if (!ok) {
      this.#status('wait', `${title}: not applied`);
      return;
    }
    this.#status('wait', `${title}: applying…`);
    try {
      const res = await send();
      const n = res?.changed?.length ?? changes.length;
      this.#status('ok', `✓ ${title}: ${n} value${n === 1 ? '' : 's'} applied ${new Date().toLocaleTimeString()}`);
      toast(`${title}: ${n} value${n === 1 ? '' : 's'} applied`, 'ok');
    } catch (e) {
      this.#status('bad', `✗ ${title} refused: ${refusalText(e)}`);
      reportRefusal(title, e);
    }
  }

  #resetOne(row) {
    if (!row || !Number.isFinite(row.p.default)) return;
    this.#apply(row, row.p.default);
  }

  #resetAll() {
    const defaults = Object.fromEntries([...this.model.params.values()].map((p) => [p.name, p.default]));
    this.#applyMany('Reset all to the defaults', this.#diff(defaults), () => api('POST', '/api/params/reset', {}), 'Reset');
  }

  async #loadSets() {
    try {
      const data = await get('/api/param-sets');
      this.sets = data.sets ?? [];
      this.defaults = data.defaults ?? {};
    } catch {
      this.sets = [];
    }
    const fill = (sel, head) => {
      const keep = sel.value;
      sel.innerHTML = head + this.sets.map((s) =>
        `<option value="${esc(s.name)}">${esc(s.name)} (${Object.keys(s.values).length})</option>`).join('');
      if ([...sel.options].some((o) => o.value === keep)) sel.value = keep;
    };
    fill(this.refs.setList, '<option value="">saved sets…</option>');
    fill(this.refs.compareWith, '<option value="">live values</option><option value="@defaults">defaults</option>');
    this.#renderCompare();
  }

  #setNamed(name) {
    return this.sets.find((s) => s.name === name) ?? null;
  }

  async #saveSet() {
    const name = this.refs.setName.value.trim() || this.refs.setList.value;
    if (!name) {
      toast('Give the parameter set a name first', 'error');
      this.refs.setName.focus();
      return;
    }
    if (this.#setNamed(name) && !(await confirmDialog({
      title: `Replace the set “${name}”?`, ok: 'Replace',
      html: '<p>The set is overwritten with the live values of every parameter.</p>',
    }))) return;
    try {
      await api('PUT', `/api/param-sets/${encodeURIComponent(name)}`, {});
      toast(`Parameter set “${name}” saved`, 'ok');
      this.refs.setName.value = '';
      await this.#loadSets();
      this.refs.setList.value = name;
      this.#renderCompare();
    } catch (e) {
      reportRefusal('Saving the parameter set', e);
    }
  }

  async #loadSet() {
    const set = this.#setNamed(this.refs.setList.value);
    if (!set) {
      toast('Choose a parameter set first', 'error');
      return;
    }
    await this.#applyMany(`Load “${set.name}”`, this.#diff(set.values),
      () => api('POST', `/api/param-sets/${encodeURIComponent(set.name)}/load`), 'Load');
  }

  async #deleteSet() {
    const name = this.refs.setList.value;
    if (!name) return;
    if (!(await confirmDialog({ title: `Delete the set “${name}”?`, ok: 'Delete', danger: true,
      html: '<p>The live values do not change.</p>' }))) return;
    try {
      await api('DELETE', `/api/param-sets/${encodeURIComponent(name)}`);
      toast(`Parameter set “${name}” deleted`, 'ok');
      this.#loadSets();
    } catch (e) {
      reportRefusal('Deleting the parameter set', e);
    }
  }

  // The chosen set beside the live values (or the defaults, or another set): only the
  // parameters where they differ.
  #renderCompare() {
    const box = this.refs.compare;
    const set = this.#setNamed(this.refs.setList.value);
    if (!set) {
      box.innerHTML = '<p class="muted">Choose a set to compare it with the live values.</p>';
      return;
    }
    const other = this.refs.compareWith.value;
    const otherSet = other && other !== '@defaults' ? this.#setNamed(other) : null;
    const otherName = other === '@defaults' ? 'default' : otherSet ? otherSet.name : 'live';
    const valueOf = (name) => (other === '@defaults' ? this.model.param(name)?.default
      : otherSet ? otherSet.values[name] : this.model.param(name)?.value);
    const rows = [];
    for (const p of this.model.params.values()) {
      const a = set.values[p.name];
      const b = valueOf(p.name);
      if (a === undefined && b === undefined) continue;
      if (a !== undefined && b !== undefined && same(a, b)) continue;
      const fmt = (v) => (v === undefined ? '–' : paramText(v, p.min, p.max));
      rows.push(`<tr data-compare="${esc(p.name)}"><td class="mono">${esc(p.name)}</td><td class="num r">${esc(fmt(b))}</td><td class="num r"><b>${esc(fmt(a))}</b></td><td class="muted">${esc(p.unit)}</td></tr>`);
    }
    box.innerHTML = rows.length
      ? `<table class="diff-table"><thead><tr><th>parameter</th><th class="r">${esc(otherName)}</th><th class="r">${esc(set.name)}</th><th></th></tr></thead><tbody>${rows.join('')}</tbody></table>
         <p class="muted">${rows.length} of ${this.model.params.size} differ · saved ${esc(set.updated_at)}</p>`
      : `<p class="muted">“${esc(set.name)}” equals the ${esc(otherName)} values.</p>`;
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
