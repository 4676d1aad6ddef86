// The encrypted station with real TLS clients (node's tls/https and the `ws` package), the
// certificate made by `krhr tls-selfsigned` and trusted as the only CA:
//   node tests/tls/tls_test.mjs --krhr PATH
// HTTPS and WSS on one port, plain HTTP redirected, the token in the WebSocket subprotocol,
// wrong tokens recorded as events with the peer address, and after the run the token nowhere
// in the station's output or its database files. Prints the TLS handshake time and the
// telemetry rate over WSS (figures, not asserted). Exit 0 passed, 1 failed, 77 skipped (`ws`
// missing outside CI).
import { spawn, spawnSync } from 'node:child_process';
import { randomBytes, X509Certificate } from 'node:crypto';
import { mkdtempSync, readdirSync, readFileSync, rmSync, statSync } from 'node:fs';
import http from 'node:http';
import https from 'node:https';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import tls from 'node:tls';

const argv = process.argv.slice(2);
const krhr = argv[argv.indexOf('--krhr') + 1];
if (!krhr || argv.indexOf('--krhr') < 0) {
  console.error('usage: node tls_test.mjs --krhr PATH');
  process.exit(2);
}
let WebSocket;
try {
  ({ WebSocket } = await import('ws'));
} catch {
  if (process.env.CI) {
    console.error('tls test: the ws package is missing (npm ci at the repository root)');
    process.exit(1);
  }
  console.log('SKIPPED tls test: the ws package is missing (run .ci/setup)');
  process.exit(77);
}

let failures = 0;
function check(ok, what, detail = '') {
  console.log(`${ok ? 'ok  ' : 'FAIL'} ${what}${!ok && detail ? `: ${detail}` : ''}`);
  if (!ok) failures += 1;
}
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
async function eventually(pred, timeoutMs = 60000) {
  const deadline = Date.now() + timeoutMs;
  while (Date.now() < deadline) {
    if (await pred()) return true;
    await sleep(100);
  }
  return pred();
}

const dir = mkdtempSync(join(tmpdir(), 'krhr-tls-'));
const certDir = join(dir, 'tls');
const token = randomBytes(16).toString('hex');
let child = null;
let output = '';

try {
  // --- the certificate ---
  const made = spawnSync(krhr, ['tls-selfsigned', certDir, '--name', 'localhost', '--ip', '127.0.0.1'], { encoding: 'utf8' });
  check(made.status === 0, 'krhr tls-selfsigned writes a key and a certificate', made.stderr);
  const certPath = join(certDir, 'krhr.crt');
  const keyPath = join(certDir, 'krhr.key');
  const ca = readFileSync(certPath);
  const x509 = new X509Certificate(ca);
  const printed = /SHA-256 fingerprint: ([0-9A-F:]+)/.exec(made.stdout)?.[1];
  check(printed === x509.fingerprint256, 'the printed fingerprint is the certificate\'s SHA-256', `${printed} vs ${x509.fingerprint256}`);
  check(x509.subjectAltName.includes('DNS:localhost') && x509.subjectAltName.includes('IP Address:127.0.0.1'),
    'the certificate names the given host and address', x509.subjectAltName);
  check(!x509.ca && x509.issuer === x509.subject && x509.verify(x509.publicKey), 'a self-signed server certificate (not a CA)');
  check((statSync(keyPath).mode & 0o777) === 0o600, 'the private key is readable by its owner only');
  const again = spawnSync(krhr, ['tls-selfsigned', certDir], { encoding: 'utf8' });
  check(again.status !== 0 && again.stderr.includes('--force'), 'existing files are not replaced without --force', again.stderr);

  // --- the station over TLS, the token from the environment ---
  child = spawn(krhr, ['--sim', '--port', '0', '--db', join(dir, 'session.db'), '--duration', '180', '--print-hz', '0',
    '--tls-cert', certPath, '--tls-key', keyPath], { env: { ...process.env, KRHR_TOKEN: token }, stdio: ['ignore', 'pipe', 'pipe'] });
  child.stdout.setEncoding('utf8').on('data', (d) => { output += d; });
  child.stderr.setEncoding('utf8').on('data', (d) => { output += d; });
  const exited = new Promise((resolve) => child.on('exit', (code) => resolve(code)));
  check(await eventually(() => /operator station at https:\/\/127\.0\.0\.1:\d+\//.test(output), 30000), 'the station prints its https URL', output);
  const port = Number(/operator station at https:\/\/127\.0\.0\.1:(\d+)\//.exec(output)[1]);
  check(output.includes(`SHA-256 fingerprint ${x509.fingerprint256}`), 'the station prints the fingerprint of its certificate');
  const base = `https://127.0.0.1:${port}`;

  const request = (url, { method = 'GET', headers = {}, body, trust = true, lib = https } = {}) => new Promise((resolve, reject) => {
    const req = lib.request(url, { method, headers, ...(lib === https ? { ca: trust ? ca : undefined } : {}) }, (res) => {
      let text = '';
      res.setEncoding('utf8').on('data', (d) => { text += d; }).on('end', () => resolve({ status: res.statusCode, headers: res.headers, text }));
    });
    req.on('error', reject);
    if (body !== undefined) req.end(body); else req.end();
  });

  // --- HTTPS ---
  const status = await request(`${base}/api/status`);
  check(status.status === 200 && JSON.parse(status.text).simulated === true, 'HTTPS GET /api/status with the certificate as CA', status.text);
  const untrusted = await request(`${base}/api/status`, { trust: false }).then(() => 'accepted', (e) => e.code);
  check(untrusted === 'DEPTH_ZERO_SELF_SIGNED_CERT', 'a client that does not trust the certificate refuses it', untrusted);
  const page = await request(`${base}/?token=${token}`);
  check(page.status === 200 && page.headers['referrer-policy'] === 'no-referrer', 'the page over HTTPS, no Referer with its token', JSON.stringify(page.headers));

  // --- plain HTTP on the same port: only a redirect ---
  const plain = await request(`http://127.0.0.1:${port}/api/status?x=1`, { lib: http });
  check(plain.status === 308 && plain.headers.location === `https://127.0.0.1:${port}/api/status?x=1`, 'plain HTTP is redirected to https', `${plain.status} ${plain.headers.location}`);
  const plainWs = await new Promise((resolve) => {
    const ws = new WebSocket(`ws://127.0.0.1:${port}/ws`);
    ws.on('unexpected-response', (_req, res) => resolve(res.statusCode));
    ws.on('open', () => { ws.close(); resolve(101); });
    ws.on('error', () => resolve('error'));
  });
  check(plainWs === 426, 'a plain WebSocket upgrade is refused (426: use wss)', String(plainWs));

  // --- TLS handshake time ---
  const handshakes = [];
  let version = '';
  let cipher = '';
  for (let i = 0; i < 30; i += 1) {
    const t0 = performance.now();
    await new Promise((resolve, reject) => {
      const s = tls.connect({ host: '127.0.0.1', port, ca, servername: 'localhost' }, () => {
        handshakes.push(performance.now() - t0);
        version = s.getProtocol();
        cipher = s.getCipher().name;
        s.end();
        resolve();
      });
      s.on('error', reject);
    });
  }
  handshakes.sort((a, b) => a - b);
  const median = handshakes[Math.floor(handshakes.length / 2)];
  const p90 = handshakes[Math.floor(handshakes.length * 0.9)];
  console.log(`[ figures ] TLS handshake (connect to secure, loopback, ${version} ${cipher}, P-256): median ${median.toFixed(2)} ms, p90 ${p90.toFixed(2)} ms, max ${handshakes.at(-1).toFixed(2)} ms over ${handshakes.length}`);

  // --- WSS with the token in the subprotocol ---
  const openWs = (protocols) => new Promise((resolve, reject) => {
    const ws = new WebSocket(`wss://127.0.0.1:${port}/ws`, protocols, { ca });
    const messages = [];
    ws.on('message', (data) => messages.push(JSON.parse(String(data))));
    ws.on('open', () => resolve({ ws, messages }));
    ws.on('error', reject);
  });
  const hello = async (c) => {
    await eventually(() => c.messages.some((m) => m.type === 'hello'), 30000);
    return c.messages.find((m) => m.type === 'hello');
  };
  const op = await openWs(['krhr', `krhr.token.${token}`]);
  check(op.ws.protocol === 'krhr', 'the server answers the krhr subprotocol', op.ws.protocol);
  check((await hello(op))?.role === 'operator', 'WSS with the token in the subprotocol: operator');
  op.ws.send(JSON.stringify({ type: 'command', id: 1, name: 'gripper', args: { action: 'open' } }));
  check(await eventually(() => op.messages.some((m) => m.type === 'ack' && m.id === 1), 30000), 'a command over WSS is acknowledged');
  // A REST write that changes the robot presents the token and the operator lease's key (from
  // the hello of the client that holds it).
  const lease = (await hello(op)).lease;
  const put = await request(`${base}/api/params/hold_damping`, { method: 'PUT', headers: { Authorization: `Bearer ${token}`, 'X-Krhr-Lease': lease, 'Content-Type': 'application/json' }, body: '{"value": 0.3}' });
  check(put.status === 200, 'HTTPS PUT with the bearer token and the lease', put.text);

  // --- telemetry over WSS ---
  const countStates = () => op.messages.filter((m) => m.type === 'state').length;
  const n0 = countStates();
  const t0 = performance.now();
  await sleep(5000);
  const rate = (countStates() - n0) / ((performance.now() - t0) / 1000);
  console.log(`[ figures ] telemetry over WSS: ${rate.toFixed(1)} states/s (--telemetry-hz 100) over 5 s`);
  check(countStates() > n0, 'states arrive over WSS');

  // --- wrong tokens: viewers, recorded with the address ---
  for (let i = 0; i < 3; i += 1) {
    const wrong = await openWs(['krhr', `krhr.token.${randomBytes(16).toString('hex')}`]);
    check((await hello(wrong))?.role === 'viewer', `a wrong token is a viewer (${i + 1})`);
    wrong.ws.close();
  }
  const sessions = JSON.parse((await request(`${base}/api/sessions`)).text).sessions;
  const running = sessions.find((s) => s.running);
  let failed = [];
  await eventually(async () => {
    const events = JSON.parse((await request(`${base}/api/sessions/${running.id}/events`)).text).events;
    failed = events.filter((e) => e.kind === 'operator_action' && e.name === 'auth_failed');
    return failed.length >= 3;
  });
  check(failed.length === 3 && failed.every((e) => e.text.includes('from 127.0.0.1 (WebSocket /ws)') && e.role === 'viewer'),
    'each wrong token is an operator_action event auth_failed naming the address', JSON.stringify(failed));
  op.ws.close();

  // --- the token nowhere after the run ---
  child.kill('SIGTERM');
  const code = await exited;
  child = null;
  check(code === 0, 'SIGTERM stops the station with exit code 0', String(code));
  check(!output.includes(token), 'the token is not in the station\'s output');
  for (const name of readdirSync(dir).filter((n) => n.startsWith('session.db'))) {
    const bytes = readFileSync(join(dir, name));
    check(!bytes.includes(token), `the token is not in ${name} (${bytes.length} bytes)`);
  }
  console.log(failures === 0 ? 'tls test passed' : `tls test: ${failures} checks failed`);
} catch (e) {
  console.error(e);
  console.error(output);
  failures += 1;
} finally {
  if (child) child.kill('SIGKILL');
  rmSync(dir, { recursive: true, force: true });
}
process.exit(failures === 0 ? 0 : 1);
