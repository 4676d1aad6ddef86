// The 3D robot: every link drawn from the points the server computes (state.bodies), the
// platform and its jaws from the measured pose and gripper state. Z up, orbit camera. Nothing
// kinematic is computed here: positions come from the server, this only places drawing
// primitives between them.
//
// Also draws a taught path (a tube through the waypoints, numbered from 1, the start green, the
// waypoint being approached red; a thin line shows it through the robot), a spring target and
// the force of the simulated hand (an arrow at the platform with its value in newtons) while it
// drags the platform, and renders only when something changed and the view is on screen.
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';

THREE.Object3D.DEFAULT_UP.set(0, 0, 1);

const UNIT_CYLINDER = new THREE.CylinderGeometry(1, 1, 1, 18); // radius 1, height 1 along +Y
const UNIT_SPHERE = new THREE.SphereGeometry(1, 20, 14);
const Y_AXIS = new THREE.Vector3(0, 1, 0);

const material = (color, extra = {}) =>
  new THREE.MeshStandardMaterial({ color, roughness: 0.55, metalness: 0.15, ...extra });

const MATERIALS = {
  base: material(0x3a4350, { roughness: 0.8 }),
  shaft: material(0x59636f),
  motor: material(0x2b3139, { roughness: 0.4, metalness: 0.5 }),
  proximal: material(0x9aa7b5, { metalness: 0.45 }),
  crank: material(0x7f8c9b, { metalness: 0.45 }),
  coupler: material(0xb3bdc8, { metalness: 0.45 }),
  link3: material(0x0b72b9),
  redundant: material(0xe08a1e),
  joint: material(0x20262e),
  spherical: material(0xf2f4f7, { metalness: 0.6, roughness: 0.3 }),
  plate: material(0x27303a, { side: THREE.DoubleSide, roughness: 0.6 }),
  jaw: material(0xffc21a, { roughness: 0.45 }),
  carriage: material(0x4a5563),
  ghost: material(0x7a4fc2, { transparent: true, opacity: 0.35, depthWrite: false }),
  path: material(0x7a4fc2, { roughness: 0.4 }),
  pathXray: new THREE.LineBasicMaterial({ color: 0x7a4fc2, transparent: true, opacity: 0.5, depthTest: false }),
  waypoint: material(0x7a4fc2),
  start: material(0x1f9d55),
  force: new THREE.MeshBasicMaterial({ color: 0xe8590c }),
  target: material(0xff5a4e, { transparent: true, opacity: 0.55, depthWrite: false }),
};

// A cylinder between two points.
class Link {
  constructor(parent, radius, mat) {
    this.radius = radius;
    this.mesh = new THREE.Mesh(UNIT_CYLINDER, mat);
    parent.add(this.mesh);
    this.dir = new THREE.Vector3();
  }

  set(a, b) {
    this.dir.subVectors(b, a);
    const length = this.dir.length();
    this.mesh.visible = length > 1e-6;
    if (!this.mesh.visible) return;
    this.mesh.position.addVectors(a, b).multiplyScalar(0.5);
    this.mesh.quaternion.setFromUnitVectors(Y_AXIS, this.dir.divideScalar(length));
    this.mesh.scale.set(this.radius, length, this.radius);
  }
}

function ball(parent, radius, mat) {
  const mesh = new THREE.Mesh(UNIT_SPHERE, mat);
  mesh.scale.setScalar(radius);
  parent.add(mesh);
  return mesh;
}

function axisArrow(parent, dir, color, length) {
  const mat = new THREE.MeshBasicMaterial({ color });
  const shaft = new THREE.Mesh(UNIT_CYLINDER, mat);
  shaft.scale.set(0.0022, length, 0.0022);
  shaft.position.copy(dir).multiplyScalar(length / 2);
  shaft.quaternion.setFromUnitVectors(Y_AXIS, dir);
  const tip = new THREE.Mesh(new THREE.ConeGeometry(0.006, 0.016, 14), mat);
  tip.position.copy(dir).multiplyScalar(length + 0.006);
  tip.quaternion.setFromUnitVectors(Y_AXIS, dir);
  parent.add(shaft, tip);
}

function frameAxes(parent, length) {
  const g = new THREE.Group();
  axisArrow(g, new THREE.Vector3(1, 0, 0), 0xd23a30, length);
  axisArrow(g, new THREE.Vector3(0, 1, 0), 0x1f9d55, length);
  axisArrow(g, new THREE.Vector3(0, 0, 1), 0x1d6fd6, length);
  parent.add(g);
  return g;
}

// Software rasterisers (SwiftShader, llvmpipe: no GPU, e.g. headless browsers and some VMs) get
// no multisampling and at most 30 frames per second, so that drawing never starves the page.
let softwareGl = null;
function isSoftwareGl() {
  if (softwareGl === null) {
    const gl = document.createElement('canvas').getContext('webgl2') ?? document.createElement('canvas').getContext('webgl');
    const info = gl?.getExtension('WEBGL_debug_renderer_info');
    const name = info ? String(gl.getParameter(info.UNMASKED_RENDERER_WEBGL)) : '';
    softwareGl = /swiftshader|llvmpipe|softpipe|software/i.test(name);
    gl?.getExtension('WEBGL_lose_context')?.loseContext();
  }
  return softwareGl;
}

const v3 = (a) => new THREE.Vector3(a[0], a[1], a[2]);

class LegDrawing {
  constructor(parent) {
    this.group = new THREE.Group();
    parent.add(this.group);
    const g = this.group;
    this.shaft = new Link(g, 0.011, MATERIALS.shaft);
    this.motor = new THREE.Mesh(UNIT_CYLINDER, MATERIALS.motor);
    this.motor.scale.set(0.024, 0.05, 0.024);
    g.add(this.motor);
    this.proximal = new Link(g, 0.0075, MATERIALS.proximal);
    this.crank = new Link(g, 0.0065, MATERIALS.crank);
    this.coupler = new Link(g, 0.0055, MATERIALS.coupler);
    this.link3a = new Link(g, 0.0075, MATERIALS.link3);
    this.link3b = new Link(g, 0.0075, MATERIALS.link3);
    this.redundant = new Link(g, 0.0055, MATERIALS.redundant);
    this.jE = ball(g, 0.009, MATERIALS.joint);
    this.jF = ball(g, 0.0075, MATERIALS.joint);
    this.jG = ball(g, 0.0075, MATERIALS.joint);
    this.jr = ball(g, 0.011, MATERIALS.spherical);
    this.jp = new THREE.Mesh(UNIT_CYLINDER, MATERIALS.joint);
    this.jp.scale.set(0.008, 0.014, 0.008);
    g.add(this.jp);
    this.n = new THREE.Vector3();
    this.u = new THREE.Vector3();
  }

  // leg: {O, E, F, G, r} (base frame, m); platformJoint: [3]; normal: platform normal.
  update(leg, platformJoint, normal) {
    const O = v3(leg.O), E = v3(leg.E), F = v3(leg.F), G = v3(leg.G), r = v3(leg.r);
    const P = v3(platformJoint);
    this.shaft.set(O.clone().multiplyScalar(0.25), O);
    // The coaxial five-bar motors sit at O, their axis normal to the five-bar plane.
    this.n.crossVectors(this.u.subVectors(E, O), new THREE.Vector3().subVectors(F, O));
    if (this.n.lengthSq() > 1e-12) {
      this.motor.quaternion.setFromUnitVectors(Y_AXIS, this.n.normalize());
    }
    this.motor.position.copy(O);
    this.proximal.set(O, E);
    this.crank.set(O, F);
    this.coupler.set(F, G);
    this.link3a.set(r, E);
    this.link3b.set(E, G);
    this.redundant.set(r, P);
    this.jE.position.copy(E);
    this.jF.position.copy(F);
    this.jG.position.copy(G);
    this.jr.position.copy(r);
    this.jp.position.copy(P);
    this.jp.quaternion.setFromUnitVectors(Y_AXIS, normal);
  }
}

export class RobotView {
  // robot: hello.robot (geometry constants, for the size of the base and the platform plate).
  constructor(container, robot = {}) {
    this.container = container;
    this.robot = robot;
    this.needsRender = true;
    const software = isSoftwareGl();
    this.minFrameMs = software ? 33 : 14; // at most ~30 or ~70 frames per second
    this.lastRender = -Infinity;
    // preserveDrawingBuffer: the canvas can be read back (screenshots, the browser tests' pixel check).
    this.renderer = new THREE.WebGLRenderer({ antialias: !software, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(Math.min(window.devicePixelRatio || 1, software ? 1 : 2));
    this.renderer.setClearColor(0xdfe5ec, 1);
    this.renderer.outputColorSpace = THREE.SRGBColorSpace;
    container.prepend(this.renderer.domElement);

    this.scene = new THREE.Scene();
    this.camera = new THREE.PerspectiveCamera(36, 1, 0.01, 20);
    this.camera.position.set(0.74, -0.66, 0.52);
    this.controls = new OrbitControls(this.camera, this.renderer.domElement);
    this.controls.target.set(0, 0, 0.15);
    this.controls.enableDamping = false;
    this.controls.minDistance = 0.2;
    this.controls.maxDistance = 4;
    this.controls.update();
    this.controls.addEventListener('change', () => { this.needsRender = true; });

    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x8090a4, 1.6));
    const sun = new THREE.DirectionalLight(0xffffff, 2.2);
    sun.position.set(0.6, -0.5, 1.4);
    this.scene.add(sun);
    const fill = new THREE.DirectionalLight(0xffffff, 0.6);
    fill.position.set(-0.8, 0.7, 0.4);
    this.scene.add(fill);

    this.#buildFloor();
    this.legs = [0, 1, 2].map(() => new LegDrawing(this.scene));
    this.#buildPlatform();
    this.#buildPath();
    this.target = ball(this.scene, 0.012, MATERIALS.target);
    this.target.visible = false;

    this.resizeObserver = new ResizeObserver(() => this.#resize());
    this.resizeObserver.observe(container);
    this.#resize();
    this.#compileMaterials();
  }

  // Compiles the shaders of every material now: a software rasteriser takes up to a second per
  // new shader, which would stall the page (and its hold-to-run heartbeats) the first time a
  // highlighted waypoint or the hand's force appears.
  #compileMaterials() {
    const samples = new THREE.Group();
    for (const m of Object.values(MATERIALS)) {
      samples.add(m.isLineBasicMaterial ? new THREE.Line(new THREE.BufferGeometry(), m) : new THREE.Mesh(UNIT_SPHERE, m));
    }
    this.scene.add(samples);
    try {
      this.renderer.compile(this.scene, this.camera);
    } finally {
      this.scene.remove(samples);
    }
  }

  get canvas() {
    return this.renderer.domElement;
  }

  #buildFloor() {
    const grid = new THREE.GridHelper(1.2, 24, 0x98a3b1, 0xc3cbd5);
    grid.rotation.x = Math.PI / 2;
    grid.position.z = -0.001;
    this.scene.add(grid);
    const l1 = this.robot.l1 ?? 0.2;
    const base = new THREE.Mesh(new THREE.CylinderGeometry(l1 * 0.45, l1 * 0.5, 0.02, 48), MATERIALS.base);
    base.rotation.x = Math.PI / 2;
    base.position.z = -0.011;
    this.scene.add(base);
    frameAxes(this.scene, 0.07);
  }

  #buildPlatform() {
    // Drawn in the platform frame; placed by the measured pose.
    this.platform = new THREE.Group();
    this.scene.add(this.platform);
    const R = this.robot.R_p ?? 0.06;
    const psi = Array.isArray(this.robot.psi) ? this.robot.psi : [-Math.PI / 3, Math.PI / 3, Math.PI];
    const shape = new THREE.Shape();
    psi.forEach((a, i) => {
      const x = 1.18 * R * Math.cos(a), y = 1.18 * R * Math.sin(a);
      if (i === 0) shape.moveTo(x, y);
      else shape.lineTo(x, y);
    });
    shape.closePath();
    const plate = new THREE.Mesh(new THREE.ExtrudeGeometry(shape, { depth: 0.006, bevelEnabled: false }), MATERIALS.plate);
    plate.position.z = -0.003;
    this.platform.add(plate);
    this.axes = frameAxes(this.platform, 0.075);
    // Jaws: a carriage along y' on the gripper side (+x'), two fingers at the measured opening.
    const carriage = new THREE.Mesh(new THREE.BoxGeometry(0.012, 0.11, 0.01), MATERIALS.carriage);
    carriage.position.set(R * 0.62, 0, -0.009);
    this.platform.add(carriage);
    this.jaws = [0, 1].map(() => {
      const jaw = new THREE.Mesh(new THREE.BoxGeometry(0.045, 0.007, 0.022), MATERIALS.jaw);
      jaw.position.set(R * 0.62 + 0.026, 0, -0.012);
      this.platform.add(jaw);
      return jaw;
    });
    this.pickables = [plate, carriage, ...this.jaws];
  }

  #buildPath() {
    this.pathGroup = new THREE.Group();
    this.scene.add(this.pathGroup);
    this.pathLine = new THREE.Line(new THREE.BufferGeometry(), MATERIALS.pathXray);
    this.pathLine.renderOrder = 10; // drawn last, over the robot
    this.pathGroup.add(this.pathLine);
    this.pathTubes = [];
    this.pathMarkers = [];
    this.labels = document.createElement('div');
    this.labels.className = 'view-labels';
    this.container.append(this.labels);
    this.pathLabels = [];
    // The simulated hand's force: an arrow from the platform origin, 4 mm per newton.
    this.force = new THREE.Group();
    this.forceShaft = new THREE.Mesh(UNIT_CYLINDER, MATERIALS.force);
    this.forceTip = new THREE.Mesh(new THREE.ConeGeometry(0.009, 0.022, 16), MATERIALS.force);
    this.force.add(this.forceShaft, this.forceTip);
    this.force.visible = false;
    this.scene.add(this.force);
    this.forceLabel = document.createElement('div');
    this.forceLabel.className = 'view-label force';
    this.forceLabel.hidden = true;
    this.labels.append(this.forceLabel);
    this.forceTipAt = new THREE.Vector3();
  }

  // The force the simulated hand applies at the platform origin (N, base frame), or null.
  setForce(origin, force) {
    const f = force ? new THREE.Vector3(force[0], force[1], force[2]) : null;
    const n = f ? f.length() : 0;
    const visible = Boolean(f) && n > 0.05;
    if (visible) {
      const length = Math.min(0.25, 0.004 * n) + 0.02;
      const dir = f.clone().divideScalar(n);
      const o = new THREE.Vector3(origin[0], origin[1], origin[2]);
      this.forceShaft.scale.set(0.0035, length - 0.022, 0.0035);
      this.forceShaft.position.copy(o).addScaledVector(dir, (length - 0.022) / 2);
      this.forceShaft.quaternion.setFromUnitVectors(Y_AXIS, dir);
      this.forceTip.position.copy(o).addScaledVector(dir, length - 0.011);
      this.forceTip.quaternion.setFromUnitVectors(Y_AXIS, dir);
      this.forceTipAt.copy(o).addScaledVector(dir, length + 0.012);
      this.forceLabel.textContent = `${n.toFixed(1)} N`;
    }
    if (visible !== this.force.visible || visible) this.needsRender = true;
    this.force.visible = visible;
    this.forceLabel.hidden = !visible;
  }

  // state: {pose:{p, quat_wxyz}, gripper:{opening, offset}, bodies?:{legs, platform_joints}}
  update(state) {
    const { p, quat_wxyz: q } = state.pose;
    this.platform.position.set(p[0], p[1], p[2]);
    this.platform.quaternion.set(q[1], q[2], q[3], q[0]);
    const g = state.gripper ?? { opening: 0.04, offset: 0 };
    // Jaw 1 on the -y' side; the offset moves the jaw centre towards jaw 1 (GEOMETRY.md 6.2).
    this.jaws[0].position.y = -g.opening / 2 - g.offset - 0.0035;
    this.jaws[1].position.y = g.opening / 2 - g.offset + 0.0035;
    const bodies = state.bodies;
    const normal = new THREE.Vector3(0, 0, 1).applyQuaternion(this.platform.quaternion);
    for (let i = 0; i < 3; i++) {
      const leg = this.legs[i];
      leg.group.visible = Boolean(bodies);
      if (bodies) leg.update(bodies.legs[i], bodies.platform_joints[i], normal);
    }
    this.needsRender = true;
  }

  // points: [{p:[3]}...]; highlight: index of the waypoint being approached, or -1.
  setPath(points, highlight = -1) {
    const positions = points.flatMap((w) => w.p);
    this.pathLine.geometry.dispose();
    this.pathLine.geometry = new THREE.BufferGeometry();
    this.pathLine.geometry.setAttribute('position', new THREE.Float32BufferAttribute(positions, 3));
    const segments = Math.max(0, points.length - 1);
    while (this.pathTubes.length > segments) this.pathGroup.remove(this.pathTubes.pop().mesh);
    while (this.pathTubes.length < segments) this.pathTubes.push(new Link(this.pathGroup, 0.0028, MATERIALS.path));
    for (let i = 0; i < segments; i++) this.pathTubes[i].set(v3(points[i].p), v3(points[i + 1].p));
    while (this.pathMarkers.length > points.length) this.pathGroup.remove(this.pathMarkers.pop());
    while (this.pathMarkers.length < points.length) {
      this.pathMarkers.push(ball(this.pathGroup, 0.0065, MATERIALS.waypoint));
    }
    while (this.pathLabels.length > points.length) this.pathLabels.pop().remove();
    while (this.pathLabels.length < points.length) {
      const label = document.createElement('div');
      label.className = 'view-label waypoint';
      this.labels.append(label);
      this.pathLabels.push(label);
    }
    points.forEach((w, i) => {
      const m = this.pathMarkers[i];
      m.position.set(w.p[0], w.p[1], w.p[2]);
      m.scale.setScalar(i === highlight ? 0.011 : i === 0 ? 0.0095 : 0.0072);
      m.material = i === highlight ? MATERIALS.target : i === 0 ? MATERIALS.start : MATERIALS.waypoint;
      const label = this.pathLabels[i];
      label.textContent = String(i + 1);
      label.classList.toggle('start', i === 0);
      label.classList.toggle('target', i === highlight);
      label.at = m.position;
    });
    this.needsRender = true;
  }

  // Turns the camera to `points` ([{p:[3]}], e.g. a taught path) and comes close enough to see
  // them all, keeping the direction it looks from.
  frameOn(points) {
    if (!points.length) return;
    const box = new THREE.Box3();
    for (const w of points) box.expandByPoint(v3(w.p));
    const centre = box.getCenter(new THREE.Vector3());
    const radius = Math.max(0.04, box.getSize(new THREE.Vector3()).length() / 2);
    const distance = (1.8 * radius) / Math.tan((this.camera.fov * Math.PI) / 360);
    const dir = new THREE.Vector3().subVectors(this.camera.position, this.controls.target).normalize();
    this.controls.target.copy(centre);
    this.camera.position.copy(centre).addScaledVector(dir, Math.max(distance, this.controls.minDistance));
    this.controls.update();
    this.needsRender = true;
  }

  // Places the HTML labels (waypoint numbers, the force) at their points on screen.
  #placeLabels() {
    const w = this.container.clientWidth, h = this.container.clientHeight;
    const place = (label, at) => {
      const v = at.clone().project(this.camera);
      const behind = v.z > 1;
      label.style.visibility = behind ? 'hidden' : '';
      label.style.transform = `translate(${((v.x + 1) / 2) * w + 8}px, ${((1 - v.y) / 2) * h - 20}px)`;
    };
    for (const label of this.pathLabels) place(label, label.at);
    if (!this.forceLabel.hidden) place(this.forceLabel, this.forceTipAt);
  }

  setTarget(p) {
    this.target.visible = Boolean(p);
    if (p) this.target.position.set(p[0], p[1], p[2]);
    this.needsRender = true;
  }

  // Client coordinates of a base-frame point (tests use it to find the platform).
  screenPointOf(p) {
    const v = new THREE.Vector3(p[0], p[1], p[2]).project(this.camera);
    const rect = this.canvas.getBoundingClientRect();
    return { x: rect.left + ((v.x + 1) / 2) * rect.width, y: rect.top + ((1 - v.y) / 2) * rect.height };
  }

  get onScreen() {
    return this.container.offsetParent !== null && this.container.clientWidth > 0;
  }

  // Called once per animation frame by the page that owns the view.
  frame(now = performance.now()) {
    if (!this.needsRender || now - this.lastRender < this.minFrameMs || !this.onScreen) return;
    this.lastRender = now;
    this.needsRender = false;
    this.renderer.render(this.scene, this.camera);
    this.#placeLabels();
  }

  #resize() {
    const w = this.container.clientWidth, h = this.container.clientHeight;
    if (!w || !h) return;
    this.renderer.setSize(w, h, false);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
    this.needsRender = true;
  }

  // Lets the user grab the platform and drag it in the plane facing the camera.
  // handlers: {canDrag(): bool, onDrag(p, quatWxyz), onRelease()}.
  enablePlatformDrag(handlers) {
    const raycaster = new THREE.Raycaster();
    const pointer = new THREE.Vector2();
    const plane = new THREE.Plane();
    const hit = new THREE.Vector3();
    let drag = null;
    const canvas = this.canvas;
    const rayAt = (e) => {
      const rect = canvas.getBoundingClientRect();
      pointer.set(((e.clientX - rect.left) / rect.width) * 2 - 1, -((e.clientY - rect.top) / rect.height) * 2 + 1);
      raycaster.setFromCamera(pointer, this.camera);
    };
    const overPlatform = (e) => {
      rayAt(e);
      return raycaster.intersectObjects(this.pickables, false)[0] ?? null;
    };
    canvas.addEventListener('pointerdown', (e) => {
      if (e.button !== 0 || !handlers.canDrag()) return;
      const found = overPlatform(e);
      if (!found) return;
      e.preventDefault();
      e.stopImmediatePropagation();
      this.controls.enabled = false;
      canvas.setPointerCapture(e.pointerId);
      const normal = new THREE.Vector3();
      this.camera.getWorldDirection(normal);
      plane.setFromNormalAndCoplanarPoint(normal, found.point);
      const q = this.platform.quaternion;
      drag = {
        id: e.pointerId,
        offset: new THREE.Vector3().subVectors(this.platform.position, found.point),
        quat: [q.w, q.x, q.y, q.z],
      };
      canvas.style.cursor = 'grabbing';
    }, { capture: true });
    canvas.addEventListener('pointermove', (e) => {
      if (!drag) {
        canvas.style.cursor = handlers.canDrag() && overPlatform(e) ? 'grab' : '';
        return;
      }
      if (e.pointerId !== drag.id) return;
      rayAt(e);
      if (!raycaster.ray.intersectPlane(plane, hit)) return;
      const p = hit.add(drag.offset);
      const target = [p.x, p.y, p.z];
      this.setTarget(target);
      handlers.onDrag(target, drag.quat);
    });
    const end = (e) => {
      if (!drag || e.pointerId !== drag.id) return;
      drag = null;
      this.controls.enabled = true;
      canvas.style.cursor = '';
      this.setTarget(null);
      handlers.onRelease();
    };
    canvas.addEventListener('pointerup', end);
    canvas.addEventListener('pointercancel', end);
    canvas.addEventListener('lostpointercapture', end);
  }
}
