// Platform pose (mm, roll-pitch-yaw in degrees) and gripper readout.
import { setText } from '../dom.mjs';
import { deg, mm, rpyOfQuat } from '../format.mjs';

export class PoseReadout {
  constructor(root) {
    const cell = (ref, label, unit) =>
      `<div class="cell"><span>${label}</span><b data-ref="${ref}">–</b><i class="unit">${unit}</i></div>`;
    root.innerHTML = `<div class="readout">
        ${cell('x', 'x', 'mm')}${cell('y', 'y', 'mm')}${cell('z', 'z', 'mm')}
        ${cell('roll', 'roll', '°')}${cell('pitch', 'pitch', '°')}${cell('yaw', 'yaw', '°')}
      </div>`;
    this.refs = Object.fromEntries([...root.querySelectorAll('[data-ref]')].map((n) => [n.dataset.ref, n]));
  }

  // pose: {p:[3] m, quat_wxyz:[4]}
  update(pose) {
    const [x, y, z] = pose.p;
    const [roll, pitch, yaw] = rpyOfQuat(pose.quat_wxyz);
    setText(this.refs.x, mm(x));
    setText(this.refs.y, mm(y));
    setText(this.refs.z, mm(z));
    setText(this.refs.roll, deg(roll));
    setText(this.refs.pitch, deg(pitch));
    setText(this.refs.yaw, deg(yaw));
  }
}
