// The page over HTTPS and WSS (a station started with `krhr tls-selfsigned` files; the browser
// context accepts the self-signed certificate, as an operator does after comparing the
// fingerprint): operator, states flowing, and the token in no URL but the first one.
import { spawnSync } from 'node:child_process';
import { mkdtempSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { check, sleep, waitFor } from '../lib/check.mjs';
import { openStation } from '../lib/ui.mjs';

export async function run({ station, browser, krhr, restartStation, shot }) {
  const tlsDir = mkdtempSync(join(tmpdir(), 'krhr-browser-tls-'));
  const made = spawnSync(krhr, ['tls-selfsigned', tlsDir, '--name', 'localhost', '--ip', '127.0.0.1'], { encoding: 'utf8' });
  check(made.status === 0, 'krhr tls-selfsigned made the certificate', made.stderr);
  await station.stop();
  const secure = await restartStation({ extraArgs: ['--tls-cert', join(tlsDir, 'krhr.crt'), '--tls-key', join(tlsDir, 'krhr.key')] });
  check(secure.url.startsWith('https://127.0.0.1:'), 'the station prints an https URL', secure.url);

  const context = await browser.newContext({ ignoreHTTPSErrors: true, viewport: { width: 1440, height: 900 } });
  const page = await context.newPage();
  const problems = [];
  page.on('console', (m) => { if (m.type() === 'error') problems.push(m.text()); });
  page.on('pageerror', (e) => problems.push(e.message));
  const urls = [];
  page.on('request', (r) => urls.push(r.url()));
  const sockets = [];
  page.on('websocket', (ws) => sockets.push(ws.url()));

  await openStation(page, secure.url, { role: 'operator' });
  check(page.url().startsWith('https://') && !page.url().includes('token='), 'the page is on https and the token left the address bar', page.url());
  check(sockets.length >= 1 && sockets.every((u) => u === `wss://127.0.0.1:${secure.port}/ws`), 'the WebSocket is wss://…/ws, without the token', sockets.join(' '));
  const n0 = await page.evaluate(() => window.krhr.connection.stateCount);
  const t0 = Date.now();
  await sleep(5000);
  const rate = ((await page.evaluate(() => window.krhr.connection.stateCount)) - n0) / ((Date.now() - t0) / 1000);
  console.log(`  --  telemetry in Chromium over WSS: ${rate.toFixed(1)} states/s`);
  check(rate > 0, 'states arrive over WSS', `${rate.toFixed(1)} /s`);
  const ack = await page.evaluate(() => window.krhr.connection.send('gripper', { action: 'open' }).then(() => 'ack', (e) => e.code));
  check(ack === 'ack', 'a command over WSS is acknowledged', ack);
  await waitFor(() => urls.length > 3, 'the page\'s requests');
  const withToken = urls.filter((u) => u.includes(secure.token));
  check(withToken.length === 1 && withToken[0] === secure.url, 'only the first URL carries the token', withToken.join(' '));
  await shot(page, 'operate-https');
  check(problems.length === 0, 'no console errors', problems.join(' | '));
  await context.close();
  rmSync(tlsDir, { recursive: true, force: true });
}
