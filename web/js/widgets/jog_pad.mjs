// Jog pad: hold a button to move. While held, a jog command goes out every 50 ms and a heartbeat
// every 100 ms (hold-to-run; a jog counts as one too); on release `stop` ramps the motion to rest
// and returns to hold, and the server's dead-man stops it anyway 300 ms after the last of them.
import { esc } from '../dom.mjs';
import { holdToRun } from './hold_to_run.mjs';

const PERIOD_MS = 50;
const AXES = [
  { key: 'linear', i: 0, label: 'X' }, { key: 'linear', i: 1, label: 'Y' }, { key: 'linear', i: 2, label: 'Z' },
  { key: 'angular', i: 0, label: 'Rx' }, { key: 'angular', i: 1, label: 'Ry' }, { key: 'angular', i: 2, label: 'Rz' },
];

// getSpeeds() -> {linear m/s, angular rad/s, gripper m/s} at 100 %.
export class JogPad {
  constructor(root, connection, { getSpeeds, onRefused }) {
    this.connection = connection;
    this.getSpeeds = getSpeeds;
    this.onRefused = onRefused;
    const button = (axis, sign) =>
      `<button type="button" data-axis="${axis}" data-sign="${sign}" title="hold to jog ${sign > 0 ? '+' : '−'}${esc(axis)}">${sign > 0 ? '+' : '−'}${esc(axis)}</button>`;
    const block = (labels) => labels.map((a) => `${button(a, -1)}<span class="axis">${esc(a)}</span>${button(a, +1)}`).join('');
    root.innerHTML = `
      <div class="row spread" style="margin-bottom:8px">
        <div class="segmented" data-ref="frame">
          <button type="button" data-frame="base" class="on">Base</button>
          <button type="button" data-frame="platform">Platform</button>
        </div>
        <label class="inline">speed <input type="range" min="5" max="100" step="5" value="50" data-ref="scale">
          <span class="num" data-ref="scaleText">50 %</span></label>
      </div>
      <div class="grid2">
        <div class="jog">${block(['X', 'Y', 'Z'])}</div>
        <div class="jog">${block(['Rx', 'Ry', 'Rz'])}</div>
      </div>
      <div class="jog" style="margin-top:6px">${button('jaws', -1)}<span class="axis">jaws</span>${button('jaws', +1)}</div>`;
    this.frame = 'base';
    this.scale = root.querySelector('[data-ref="scale"]');
    const scaleText = root.querySelector('[data-ref="scaleText"]');
    this.scale.addEventListener('input', () => { scaleText.textContent = `${this.scale.value} %`; });
    for (const b of root.querySelectorAll('[data-frame]')) {
      b.addEventListener('click', () => {
        this.frame = b.dataset.frame;
        for (const o of root.querySelectorAll('[data-frame]')) o.classList.toggle('on', o === b);
      });
    }
    for (const b of root.querySelectorAll('[data-axis]')) this.#bind(b);
  }

  #args(axisLabel, sign) {
    const s = this.getSpeeds();
    const k = (Number(this.scale.value) / 100) * sign;
    const args = { linear: [0, 0, 0], angular: [0, 0, 0], frame: this.frame, gripper: 0 };
    if (axisLabel === 'jaws') {
      args.gripper = k * s.gripper;
    } else {
      const axis = AXES.find((a) => a.label === axisLabel);
      args[axis.key][axis.i] = k * (axis.key === 'linear' ? s.linear : s.angular);
    }
    return args;
  }

  #bind(button) {
    let refused = false;
    let ticks = 0;
    const control = holdToRun(button, {
      periodMs: PERIOD_MS,
      start: () => { refused = false; ticks = 0; },
      tick: () => {
        if (ticks++ % 2 === 1) this.connection.post('heartbeat', {});
        const args = this.#args(button.dataset.axis, Number(button.dataset.sign));
        this.connection.send('jog', args).catch((e) => {
          if (refused) return;
          refused = true;
          control.end();
          this.onRefused(e);
        });
      },
      stop: () => {
        if (!refused && this.connection.open) {
          this.connection.post('stop', {});
        }
      },
    });
  }
}
