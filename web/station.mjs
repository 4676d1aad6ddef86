// Minimal operator page: live state, mode commands and the stop button over the /ws protocol.
const params = new URLSearchParams(location.search);
const token = params.get('token') ?? sessionStorage.getItem('krhr-token');
if (params.has('token')) {
  sessionStorage.setItem('krhr-token', token);
  history.replaceState(null, '', location.pathname);
}
const $ = (id) => document.getElementById(id);
let ws = null;
let nextId = 1;
let latest = null;
let role = 'viewer';

function send(name, args = {}) {
  if (ws?.readyState === WebSocket.OPEN) {
    ws.send(JSON.stringify({ type: 'command', id: nextId++, name, args }));
  }
}

function connect() {
  const url = `${location.protocol === 'https:' ? 'wss' : 'ws'}://${location.host}/ws` +
              (token ? `?token=${encodeURIComponent(token)}` : '');
  ws = new WebSocket(url);
  ws.onopen = () => { $('connection').textContent = 'connected'; $('connection').className = 'badge ok'; };
  ws.onclose = () => {
    $('connection').textContent = 'disconnected: reconnecting…';
    $('connection').className = 'badge bad';
    setTimeout(connect, 1000);
  };
  ws.onmessage = (e) => {
    const m = JSON.parse(e.data);
    if (m.type === 'hello') setRole(m.role);
    else if (m.type === 'state') latest = m;
    else if (m.type === 'error') $('message').textContent = `refused: ${m.message}`;
    else if (m.type === 'ack') $('message').textContent = '';
    else if (m.type === 'event' && m.kind === 'lease') setRole(m.role ?? role);
  };
}

function setRole(r) {
  role = r;
  $('role').textContent = r;
  const operator = r === 'operator';
  document.querySelectorAll('.operator').forEach((b) => { b.disabled = !operator; });
  $('take-control').hidden = operator || !token;
  $('viewer-hint').hidden = operator || !!token;
}

const deg = (r) => (r * 180 / Math.PI).toFixed(1);
function rpy([w, x, y, z]) {
  const roll = Math.atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y));
  const pitch = Math.asin(Math.max(-1, Math.min(1, 2 * (w * y - z * x))));
  const yaw = Math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z));
  return [roll, pitch, yaw].map(deg).join(', ');
}

function gauge(label, value, warn, stop) {
  const cls = value <= stop ? 'stop' : value <= warn ? 'warn' : 'good';
  return `<div class="gauge"><span>${label}</span><div class="bar"><div class="${cls}" ` +
         `style="width:${Math.min(100, value * 100).toFixed(0)}%"></div></div>` +
         `<span>${value.toFixed(3)}</span></div>`;
}

function render() {
  requestAnimationFrame(render);
  const s = latest;
  if (!s) return;
  latest = null;
  $('mode').textContent = s.mode;
  $('fault').hidden = !s.fault;
  if (s.fault) $('fault').textContent = `fault ${s.fault.code}: ${s.fault.text}`;
  $('position').textContent = s.pose.p.map((v) => (v * 1000).toFixed(1)).join(', ');
  $('rpy').textContent = rpy(s.pose.quat_wxyz);
  $('gripper').textContent = (s.gripper.opening * 1000).toFixed(1);
  $('beta').textContent = s.beta.map(deg).join(', ');
  const m = s.margins;
  $('margins').innerHTML = gauge('platform', m.platform.inv_cond, m.warn, m.stop) +
    m.legs.map((l, i) => gauge(`leg ${i + 1}`, Math.min(l.I1, l.I2, l.I3, l.II), m.warn, m.stop)).join('');
  $('rate').textContent = `${s.timing.rate_hz} Hz`;
  $('latency').textContent = `${s.timing.latency_us.p99.toFixed(0)} / ${s.timing.latency_us.max.toFixed(0)} µs`;
  $('overruns').textContent = s.timing.overruns;
  $('drives').textContent = s.drives.map((d) => (d.fault ? '✗' : d.state === 'operation enabled' ? '●' : '○')).join(' ');
}

document.querySelectorAll('[data-mode]').forEach((b) => b.addEventListener('click', () => send('set_mode', { mode: b.dataset.mode })));
$('reset').addEventListener('click', () => send('reset_fault'));
$('estop').addEventListener('click', () => send('estop'));
$('take-control').addEventListener('click', () => send('take_control'));
setRole('viewer');
connect();
requestAnimationFrame(render);
