// Operate: the live 3D robot, pose and gripper readouts, margin gauges, modes, gripper, jog.
import { mount, setHidden, setText } from '../dom.mjs';
import { deg, mm } from '../format.mjs';
import { onFrame } from '../frame_loop.mjs';
import { RobotView } from '../robot_view.mjs';
import { attachSimHand } from '../sim_hand.mjs';
import { reportRefusal, toast } from '../toast.mjs';
import { JogPad } from '../widgets/jog_pad.mjs';
import { MarginGauges } from '../widgets/margin_gauges.mjs';
import { ModeButtons } from '../widgets/mode_buttons.mjs';
import { PoseReadout } from '../widgets/pose_readout.mjs';

export class OperatePage {
  constructor(root, { connection, model }) {
    this.connection = connection;
    this.model = model;
    this.refs = mount(root, `
      <div class="layout operate">
        <div class="card flush viewport" data-ref="viewport">
          <div class="overlay tl"><div class="glass legend-axes">
            <b class="x">x</b><b class="y">y</b><b class="z">z</b><span class="muted">base and platform frames</span>
            <div class="muted num" data-ref="rate">– states/s</div></div></div>
          <div class="overlay tr"><button type="button" class="small" data-ref="resetCamera" title="reset the camera">Reset view</button></div>
          <div class="overlay bl" data-ref="simHint" hidden><div class="glass">
            <b>Simulation:</b> drag the platform to push it with a virtual hand (at most
            <span class="num" data-ref="handMax">30</span> N, the arrow shows the force).
            In <b>Guide</b> it follows the hand. In <b>Hold</b> the weak direct drives
            (<span class="num" data-ref="torqueLimit">1.0</span> N m per motor) resist a light push (about 5 N)
            and it springs back; a firm push (10 N and more) overpowers them and can drive the platform
            into a singularity margin, which stops it with a fault (the banner names the margin).</div></div>
          <div class="stale-note" data-ref="stale" hidden>no connection — last known state</div>
        </div>
        <div class="stack controls">
          <div class="card"><div class="card-head"><h2>Mode</h2></div>
            <fieldset class="needs-operator" data-ref="modes"></fieldset></div>
          <div class="card pose-card"><div class="card-head"><h2>Platform pose</h2>
            <span class="right muted num" data-ref="beta"></span></div>
            <div data-ref="pose"></div></div>
          <div class="card jog-card"><div class="card-head"><h2>Jog</h2><span class="right muted">hold to move</span></div>
            <fieldset class="needs-operator" data-ref="jog"></fieldset></div>
          <div class="card"><div class="card-head"><h2>Singularity margins</h2></div>
            <div data-ref="margins"></div></div>
          <div class="card"><div class="card-head"><h2>Gripper</h2>
            <span class="right"><b class="num" data-ref="opening">–</b><span class="unit">mm</span>
            <span class="muted num" data-ref="offset" title="jaw centre offset"></span></span></div>
            <fieldset class="needs-operator">
              <div class="row">
                <input type="range" data-ref="gripSlider" style="flex:1" title="opening to command (applied on release)">
                <span class="num" data-ref="gripTarget" style="width:64px;text-align:right">–</span>
              </div>
              <div class="row" style="margin-top:8px">
                <button type="button" data-ref="gripOpen">Open</button>
                <button type="button" data-ref="gripClose">Close</button>
              </div>
            </fieldset></div>
        </div>
      </div>`);
    const r = this.refs;
    this.view = null;
    this.modes = new ModeButtons(r.modes, connection);
    this.pose = new PoseReadout(r.pose);
    this.margins = new MarginGauges(r.margins);
    this.jog = new JogPad(r.jog, connection, {
      getSpeeds: () => ({
        linear: model.paramValue('jog_speed_linear', 0.03),
        angular: model.paramValue('jog_speed_angular', 0.3),
        gripper: model.paramValue('gripper_speed', 0.02),
      }),
      onRefused: (e) => reportRefusal('Jog', e),
    });
    this.#setupGripper();
    model.addEventListener('hello', (e) => this.#onHello(e.detail));
    model.addEventListener('params', () => setText(this.refs.torqueLimit, model.paramValue('torque_limit', 1).toFixed(2)));
    connection.addEventListener('status', ({ detail }) => {
      const stale = detail.status !== 'open';
      setHidden(this.refs.stale, !stale);
      if (stale) this.margins.reset();
      this.pendingShow = true;
    });
    r.resetCamera.addEventListener('click', () => this.#resetCamera());
    onFrame((s) => this.#frame(s));
  }

  show() {
    this.pendingShow = true; // draw the newest state at once, not only at the next one
  }

  #onHello(hello) {
    const robot = hello.robot ?? {};
    if (!this.view) {
      this.view = new RobotView(this.refs.viewport, robot);
      attachSimHand(this.view, this.connection, this.model);
    }
    const s = this.refs.gripSlider;
    s.min = robot.grip_min ?? 0;
    s.max = robot.grip_max ?? 0.08;
    s.step = 0.0005;
    setHidden(this.refs.simHint, !hello.simulated);
    if (Number.isFinite(hello.sim?.hand_max_force_N)) setText(this.refs.handMax, hello.sim.hand_max_force_N.toFixed(0));
  }

  #setupGripper() {
    const r = this.refs;
    this.gripDragging = false;
    r.gripSlider.addEventListener('input', () => {
      this.gripDragging = true;
      setText(r.gripTarget, `${mm(Number(r.gripSlider.value))} mm`);
    });
    r.gripSlider.addEventListener('change', () => {
      this.gripDragging = false;
      const opening = Number(r.gripSlider.value);
      this.connection.send('gripper', { opening })
        .then(() => toast(`Gripper to ${mm(opening)} mm`, 'ok'))
        .catch((e) => reportRefusal('Gripper', e));
    });
    const action = (name) => () => this.connection.send('gripper', { action: name })
      .catch((e) => reportRefusal(`Gripper ${name}`, e));
    r.gripOpen.addEventListener('click', action('open'));
    r.gripClose.addEventListener('click', action('close'));
  }

  #resetCamera() {
    if (!this.view) return;
    this.view.camera.position.set(0.74, -0.66, 0.52);
    this.view.controls.target.set(0, 0, 0.15);
    this.view.controls.update();
  }

  #frame(s) {
    if (!this.view) return;
    if (s) this.latest = s;
    if (!this.view.onScreen) return; // another page is shown: nothing to draw
    s ??= this.pendingShow ? this.latest : null;
    this.pendingShow = false;
    if (s) {
      const r = this.refs;
      this.view.update(s);
      this.view.setForce(s.pose.p, s.sim_hand?.active ? s.sim_hand.force : null);
      this.modes.update(s);
      this.pose.update(s.pose);
      this.margins.update(s.margins, s.t);
      setText(r.opening, mm(s.gripper.opening));
      setText(r.offset, ` offset ${mm(s.gripper.offset)}`);
      setText(r.beta, `β ${s.beta.map((b) => deg(b, 0)).join(' / ')} °`);
      if (!this.gripDragging) {
        r.gripSlider.value = s.gripper.opening;
        setText(r.gripTarget, `${mm(s.gripper.opening)} mm`);
      }
      setText(r.rate, `${this.connection.stateRate.toFixed(0)} states/s · t ${s.t.toFixed(1)} s`);
    }
    this.view.frame();
  }
}
