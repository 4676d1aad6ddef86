// The live Foxglove WebSocket stream (/foxglove, foxglove.websocket.v1) of a running station,
// read with @foxglove/ws-protocol's FoxgloveClient: the advertisement equals the MCAP export's
// channels (topics, schema names, schemas); subscribed, every channel flows at the telemetry
// rate for 5 s (a low floor asserted, the rate printed); events and parameter changes arrive;
// unsubscribed, nothing more arrives; Host and Origin checks as for /ws; a subscriber that stops
// reading gets at most the flow-control window of stale ticks, then the current one, while
// another is served in full; five subscribers: rate and server CPU printed.
import { check, note, sleep, waitFor } from '../../browser/lib/check.mjs';
import { startStation } from '../../browser/lib/station.mjs';
import { connectFoxglove, foxgloveUrl, upgradeStatus } from '../lib/foxglove.mjs';
import { readMcap } from '../lib/mcap_check.mjs';
import { connectOperator } from '../lib/operator.mjs';

const WINDOW = 16; // PongFlowControl::kWindow

async function metric(station, name) {
  const text = await (await fetch(`${station.base}/metrics`)).text();
  const line = text.split('\n').find((l) => l.startsWith(`${name} `));
  return Number(line.split(' ')[1]);
}

export async function run({ krhr, onCleanup }) {
  const station = await startStation(krhr, { duration: 240 });
  onCleanup(() => station.stop());
  const op = await connectOperator(station);
  onCleanup(() => op.close());
  const hz = 100; // the station's default --telemetry-hz

  // --- the advertisement is the MCAP export's channel list ---
  const fox = await connectFoxglove(station);
  onCleanup(() => fox.close());
  check(fox.serverInfo.name.startsWith('krhr') && fox.serverInfo.capabilities.length === 0,
    'Server Info: krhr, no capabilities (it only streams)', JSON.stringify(fox.serverInfo.metadata));
  const { id } = (await station.api('GET', '/api/sessions')).json.sessions.find((s) => s.running);
  const exported = await readMcap(new Uint8Array(await (await fetch(`${station.base}/api/sessions/${id}/export.mcap`)).arrayBuffer()), 'MCAP export');
  const describe = (c) => `${c.topic}|${c.encoding}|${c.schemaName}|${c.schemaEncoding}|${c.schema}`;
  check(fox.channels.map(describe).join('\n') === exported.channels.map(describe).join('\n'),
    'the advertised channels are the MCAP export\'s: topics, encodings, schema names and schemas',
    fox.channels.map((c) => c.topic).join(' '));

  // --- subscribe to everything, 5 s ---
  fox.subscribeAll();
  await waitFor(() => fox.count('/krhr/joints') > 0, 'the first joints message', { timeoutMs: 30000 });
  const c0 = fox.count('/krhr/joints');
  const t0 = performance.now();
  await sleep(2000);
  await op.command('set_param', { name: 'guide_damping_linear', value: 9 });
  await op.command('set_mode', { mode: 'guide' });
  await sleep(3000);
  const seconds = (performance.now() - t0) / 1000;
  const rate = (fox.count('/krhr/joints') - c0) / seconds;
  note(`/krhr/joints at ${rate.toFixed(1)} Hz over ${seconds.toFixed(1)} s (telemetry ${hz} Hz)`);
  check(rate > hz / 10, 'subscribed, the telemetry flows (floor: a tenth of the telemetry rate)', `${rate.toFixed(1)} Hz`);
  for (const topic of ['/krhr/pose', '/krhr/gripper', '/krhr/beta', '/krhr/margins', '/krhr/timing', '/krhr/mode', '/krhr/tf']) {
    check(fox.count(topic) > rate * seconds * 0.5, `${topic} flows with the joints`, `${fox.count(topic)} messages`);
  }
  const joints = fox.latest('/krhr/joints');
  check(joints.json.theta.length === 9 && joints.json.torque.length === 9 && typeof joints.json.t === 'number',
    'a joints message carries theta, theta_dot, torque of the nine motors');
  const tf = fox.latest('/krhr/tf');
  const tfNs = BigInt(tf.json.timestamp.sec) * 1000000000n + BigInt(tf.json.timestamp.nsec);
  check(tf.json.parent_frame_id === 'base' && tf.json.child_frame_id === 'platform' &&
    tfNs === BigInt(tf.timestamp), 'foxglove.FrameTransform base -> platform, stamped with the message time');
  const skewS = Number(BigInt(joints.timestamp) - BigInt(Date.now()) * 1000000n) / 1e9;
  check(Math.abs(skewS) < 60, 'timestamps are the session clock (Unix time)', `${skewS.toFixed(3)} s from this clock`);
  const last = fox.byChannel.get(fox.channel('/krhr/joints').id).last;
  check(last.every((m, k) => k === 0 || BigInt(m.timestamp) > BigInt(last[k - 1].timestamp)), 'timestamps increase');
  await waitFor(() => fox.count('/krhr/params') >= 1 && fox.count('/krhr/events') >= 2 && fox.count('/krhr/log') >= 2,
    'the parameter change and the mode change', { timeoutMs: 30000 });
  check(fox.latest('/krhr/params').json.name === 'guide_damping_linear' && fox.latest('/krhr/params').json.new_value === 9,
    'the parameter change arrives on /krhr/params', JSON.stringify(fox.latest('/krhr/params').json));
  check(fox.byChannel.get(fox.channel('/krhr/events').id).last.some((m) => m.json.kind === 'mode_change' && m.json.name === 'guide'),
    'the mode change arrives on /krhr/events');

  // --- unsubscribe: the stream stops ---
  fox.unsubscribeAll();
  let quiet = fox.total;
  await waitFor(async () => {
    const before = fox.total;
    await sleep(500);
    quiet = fox.total;
    return quiet === before;
  }, 'the stream to stop after unsubscribing', { timeoutMs: 30000 });
  await sleep(1000);
  check(fox.total === quiet, 'unsubscribed, no message arrives', `${fox.total} in all`);
  await op.command('set_mode', { mode: 'hold' });

  // --- the same Host and Origin checks as /ws; the subprotocol is required ---
  const url = foxgloveUrl(station);
  check(await upgradeStatus(url, { headers: { Origin: 'http://evil.example' } }) === 403, 'a foreign Origin is refused (403)');
  check(await upgradeStatus(url, { headers: { Host: 'evil.example' } }) === 421, 'a foreign Host is refused (421)');
  check(await upgradeStatus(url, { protocols: [] }) === 400, 'without the foxglove.websocket.v1 subprotocol: 400');
  check(await upgradeStatus(`${url}?token=wrong`) === 101, 'any token or none: a viewer stream');

  // --- a subscriber that stops reading: latest-only, the others unaffected ---
  const slow = await connectFoxglove(station, { keep: 500 });
  const healthy = await connectFoxglove(station);
  onCleanup(() => slow.close());
  onCleanup(() => healthy.close());
  slow.subscribeAll();
  healthy.subscribeAll();
  await waitFor(() => slow.count('/krhr/joints') > 20 && healthy.count('/krhr/joints') > 20, 'both streaming', { timeoutMs: 30000 });
  slow.ws._socket.pause(); // stops reading: no more data, no more pongs
  const healthyBefore = healthy.count('/krhr/joints');
  await sleep(4000);
  const healthyRate = (healthy.count('/krhr/joints') - healthyBefore) / 4;
  const tNow = healthy.latest('/krhr/joints').json.t;
  const seenBefore = slow.count('/krhr/joints');
  slow.ws._socket.resume();
  await waitFor(() => slow.latest('/krhr/joints').json.t >= tNow, 'the slow subscriber to get the current state', { timeoutMs: 30000 });
  const stale = slow.byChannel.get(slow.channel('/krhr/joints').id).last.slice(-(slow.count('/krhr/joints') - seenBefore))
    .filter((m) => m.json.t < tNow).length;
  note(`while one subscriber read nothing for 4 s the other got ${healthyRate.toFixed(1)} Hz; on resuming: ${stale} stale ticks, then current`);
  check(stale <= WINDOW + 1, 'a subscriber that stopped reading gets at most the flow-control window of stale ticks, never a backlog', `${stale} <= ${WINDOW + 1}`);
  check(healthyRate > hz / 10, 'the other subscriber is served meanwhile', `${healthyRate.toFixed(1)} Hz`);
  check(await metric(station, 'krhr_foxglove_dropped_total') > 0, 'the ticks the slow subscriber missed are counted as dropped');
  slow.close();
  healthy.close();
  fox.close();

  // --- five subscribers: rate and server CPU (beside the same station without them) ---
  const idleCpu0 = await metric(station, 'krhr_server_cpu_seconds_total');
  const idle0 = performance.now();
  await sleep(3000);
  const idleCpu = (await metric(station, 'krhr_server_cpu_seconds_total') - idleCpu0) / ((performance.now() - idle0) / 1000);
  const five = [];
  for (let i = 0; i < 5; i += 1) {
    const f = await connectFoxglove(station);
    onCleanup(() => f.close());
    f.subscribeAll();
    five.push(f);
  }
  await waitFor(() => five.every((f) => f.count('/krhr/joints') > 10), 'five subscribers streaming', { timeoutMs: 30000 });
  const counts0 = five.map((f) => f.count('/krhr/joints'));
  const totals0 = five.map((f) => f.total);
  const cpu0 = await metric(station, 'krhr_server_cpu_seconds_total');
  const w0 = performance.now();
  await sleep(5000);
  const cpu1 = await metric(station, 'krhr_server_cpu_seconds_total');
  const wall = (performance.now() - w0) / 1000;
  const rates = five.map((f, i) => (f.count('/krhr/joints') - counts0[i]) / wall);
  const msgs = five.map((f, i) => (f.total - totals0[i]) / wall);
  note(`5 subscribers (all 11 channels): ${rates.map((r) => r.toFixed(1)).join(', ')} ticks/s, ${msgs.map((r) => r.toFixed(0)).join(', ')} messages/s each; server io threads ${(100 * (cpu1 - cpu0) / wall).toFixed(1)} % of one core, ${(100 * idleCpu).toFixed(1)} % without them (one /ws client either way)`);
  check(rates.every((r) => r > hz / 10), 'five subscribers all get the stream');
}
