// MCAP export of a recorded session: GET /api/sessions/{id}/export.mcap while the station runs
// and `krhr sessions export ID --mcap FILE` after it stopped; each file read by @mcap/core's
// indexed and stream readers (every CRC, the summary, the chunk and message indexes), its
// messages equal to the session's rows (the CSV export of the same range, value for value),
// events and parameter changes (REST), the session clock, metadata; a range and fields subset;
// errors. Prints bytes per sample against the CSV and the SQLite store, and the export rates.
import { execFile } from 'node:child_process';
import { mkdtempSync, readFileSync, rmSync, statSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { promisify } from 'node:util';
import { check, note, sleep, waitFor } from '../../browser/lib/check.mjs';
import { startStation } from '../../browser/lib/station.mjs';
import { parseSessionCsv } from '../lib/csv.mjs';
import { readMcap } from '../lib/mcap_check.mjs';
import { connectOperator, makeActivity } from '../lib/operator.mjs';

const exec = promisify(execFile);
const SAMPLE_TOPICS = ['/krhr/joints', '/krhr/pose', '/krhr/gripper', '/krhr/beta', '/krhr/margins', '/krhr/timing', '/krhr/mode', '/krhr/tf'];

const same = (a, b) => (a === null && b === null) || Object.is(a, b);

// Every value of every sample message against the CSV row of the same sample.
function compareSamples(file, rows, startNs, label) {
  for (const topic of SAMPLE_TOPICS) {
    const n = file.byTopic.get(topic)?.length;
    if (n !== rows.length) throw new Error(`${label}: ${topic} has ${n} messages for ${rows.length} rows`);
  }
  check(true, `${label}: every sample channel has one message per row`, `${rows.length} rows`);
  const m = (topic, k) => file.byTopic.get(topic)[k];
  const expect = (got, want, what, k) => {
    if (!same(got, want)) throw new Error(`${label}: row ${k}: ${what} ${got} != ${want}`);
  };
  for (let k = 0; k < rows.length; k += 1) {
    const row = rows[k];
    const j = m('/krhr/joints', k).json;
    expect(j.t, row.t, 't', k);
    for (let i = 0; i < 9; i += 1) {
      expect(j.theta[i], row[`theta_${i + 1}`], `theta[${i}]`, k);
      expect(j.theta_dot[i], row[`theta_dot_${i + 1}`], `theta_dot[${i}]`, k);
      expect(j.torque[i], row[`torque_${i + 1}`], `torque[${i}]`, k);
    }
    const p = m('/krhr/pose', k).json;
    ['x', 'y', 'z'].forEach((a, i) => expect(p.p[i], row[`p_${a}`], `p[${i}]`, k));
    ['w', 'x', 'y', 'z'].forEach((a, i) => expect(p.quat_wxyz[i], row[`q_${a}`], `q[${i}]`, k));
    const g = m('/krhr/gripper', k).json;
    expect(g.opening, row.gripper_opening, 'opening', k);
    expect(g.offset, row.gripper_offset, 'offset', k);
    m('/krhr/beta', k).json.beta.forEach((b, i) => expect(b, row[`beta_${i + 1}`], `beta[${i}]`, k));
    const mg = m('/krhr/margins', k).json;
    expect(mg.platform.inv_cond, row.platform_inv_cond, 'inv_cond', k);
    expect(mg.platform.sigma_min, row.platform_sigma_min, 'sigma_min', k);
    mg.legs.forEach((leg, l) => ['I1', 'I2', 'I3', 'II'].forEach((c) => expect(leg[c], row[`leg${l + 1}_${c}`], `leg${l + 1}.${c}`, k)));
    const tm = m('/krhr/timing', k).json;
    expect(tm.latency_us, row.latency_us, 'latency_us', k);
    expect(tm.compute_us, row.compute_us, 'compute_us', k);
    expect(m('/krhr/mode', k).json.mode, row.mode, 'mode', k);
    const tf = m('/krhr/tf', k).json;
    expect(tf.translation.z, row.p_z, 'tf z', k);
    expect(tf.rotation.w, row.q_w, 'tf w', k);
    const time = startNs + BigInt(Math.round(row.t * 1e9));
    if (m('/krhr/joints', k).logTime !== time || m('/krhr/joints', k).publishTime !== time) {
      throw new Error(`${label}: row ${k}: log time ${m('/krhr/joints', k).logTime} != ${time}`);
    }
    if (BigInt(tf.timestamp.sec) * 1000000000n + BigInt(tf.timestamp.nsec) !== time) throw new Error(`${label}: row ${k}: tf timestamp`);
  }
  check(true, `${label}: every value of every sample equals the CSV export's, log and publish times = start + t`);
}

function compareEvents(file, events, label) {
  const got = file.byTopic.get('/krhr/events');
  check(got.length === events.length && events.length > 0, `${label}: /krhr/events holds every event`, `${got.length} events`);
  events.forEach((e, k) => {
    const m = got[k];
    for (const key of ['t', 'kind', 'code', 'detail', 'name', 'text', 'role', 'old_value', 'new_value']) {
      if (!same(m.json[key], e[key])) throw new Error(`${label}: event ${k}: ${key} ${m.json[key]} != ${e[key]}`);
    }
    if (m.sequence !== e.id) throw new Error(`${label}: event ${k}: sequence ${m.sequence} != id ${e.id}`);
  });
  const log = file.byTopic.get('/krhr/log');
  check(log.length === events.length && log.every((l, k) => l.json.name === events[k].kind && l.json.message.length > 0),
    `${label}: /krhr/log (foxglove.Log) has a line per event`);
  const changes = events.filter((e) => e.kind === 'param_change');
  const params = file.byTopic.get('/krhr/params');
  check(params.length === changes.length && changes.length >= 2 && changes.every((c, k) =>
    params[k].json.name === c.name && same(params[k].json.new_value, c.new_value) &&
    same(params[k].json.old_value, c.old_value) && params[k].json.unit === c.text && params[k].json.role === c.role),
  `${label}: /krhr/params holds every parameter change`, changes.map((c) => `${c.name} ${c.old_value}->${c.new_value}`).join(', '));
}

async function fetchBytes(url) {
  const started = performance.now();
  const res = await fetch(url);
  const bytes = new Uint8Array(await res.arrayBuffer());
  return { res, bytes, seconds: (performance.now() - started) / 1000 };
}

export async function run({ krhr, onCleanup }) {
  const dir = mkdtempSync(join(tmpdir(), 'krhr-mcap-'));
  onCleanup(() => rmSync(dir, { recursive: true, force: true }));
  const db = join(dir, 'session.db');
  const station = await startStation(krhr, { duration: 240, db });
  onCleanup(() => station.stop());
  const op = await connectOperator(station);
  onCleanup(() => op.close());
  await makeActivity(op);
  const { id } = (await station.api('GET', '/api/sessions')).json.sessions.find((s) => s.running);
  await station.api('PATCH', `/api/sessions/${id}`, { body: { notes: 'ecosystem test: guide, two parameter changes' }, auth: true });
  await sleep(1000); // the session writer commits about every 100 ms
  const details = (await station.api('GET', `/api/sessions/${id}`)).json;
  const to = details.duration_s;
  const startNs = BigInt(Date.parse(details.started_at)) * 1000000n;
  const events = (await station.api('GET', `/api/sessions/${id}/events`)).json.events.filter((e) => e.t <= to);

  // --- REST, while recording ---
  const live = await fetchBytes(`${station.base}/api/sessions/${id}/export.mcap?to=${to}`);
  check(live.res.status === 200 && live.res.headers.get('content-type') === 'application/octet-stream' &&
    live.res.headers.get('content-disposition') === `attachment; filename="session-${id}.mcap"`,
  'GET export.mcap answers an MCAP attachment', `${live.bytes.byteLength} bytes in ${live.seconds.toFixed(2)} s`);
  const csvRes = await fetch(`${station.base}/api/sessions/${id}/export.csv?to=${to}`);
  const rows = parseSessionCsv(await csvRes.text());
  const file = await readMcap(live.bytes, 'REST export');
  check(file.header.library === `krhr ${op.hello.version}`, 'the header names the writer', file.header.library);
  check(file.channels.every((c) => c.encoding === 'json' && c.schemaEncoding === 'jsonschema' && JSON.parse(c.schema).type === 'object'),
    'every channel is JSON with a JSON Schema', file.channels.map((c) => `${c.topic}:${c.schemaName}`).join(' '));
  check(file.channels.find((c) => c.topic === '/krhr/tf').schemaName === 'foxglove.FrameTransform' &&
    file.channels.find((c) => c.topic === '/krhr/log').schemaName === 'foxglove.Log', 'the pose and the events also in Foxglove well-known schemas');
  compareSamples(file, rows, startNs, 'REST export');
  compareEvents(file, events, 'REST export');
  const session = file.metadata.get('session');
  check(session.get('id') === String(id) && session.get('software_version') === op.hello.version &&
    session.get('end_reason') === 'running' && session.get('started_at') === details.started_at,
  'metadata `session`: id, software version, start, end reason', [...session.entries()].slice(0, 6).map(([k, v]) => `${k}=${v}`).join(' '));
  check(JSON.stringify(JSON.parse(file.metadata.get('robot_configuration').get('json'))) === JSON.stringify(details.config) &&
    file.metadata.get('notes').get('text') === details.notes, 'metadata: the robot configuration and the notes');

  // A range and a subset of fields, as for the CSV export.
  const part = await fetchBytes(`${station.base}/api/sessions/${id}/export.mcap?from=1&to=2.5&fields=torque,mode`);
  const partFile = await readMcap(part.bytes, 'range export');
  const partRows = parseSessionCsv(await (await fetch(`${station.base}/api/sessions/${id}/export.csv?from=1&to=2.5&fields=torque,mode`)).text());
  check(partFile.channels.map((c) => c.topic).join(' ') === '/krhr/joints /krhr/mode /krhr/events /krhr/log /krhr/params',
    'fields=torque,mode: the joints (torque only) and mode channels, and the events');
  const joints = partFile.byTopic.get('/krhr/joints');
  check(joints.length === partRows.length && partRows.length > 100 &&
    joints.every((m, k) => Object.keys(m.json).join() === 't,torque' && m.json.t === partRows[k].t && m.json.t >= 1 && m.json.t <= 2.5),
  'from=1&to=2.5: the same rows as the CSV of that range', `${joints.length} rows`);

  for (const [query, status, field] of [['fields=speed', 400, 'fields'], ['from=3&to=1', 400, 'from'], ['to=abc', 400, 'to']]) {
    const r = await station.api('GET', `/api/sessions/${id}/export.mcap?${query}`);
    check(r.status === status && r.json?.field === field, `export.mcap?${query} is refused (${status}, ${field})`, r.json?.message);
  }
  const missing = await station.api('GET', `/api/sessions/${id + 100}/export.mcap`);
  check(missing.status === 404 && missing.json?.error === 'not_found', 'an unknown session is 404');

  // --- the command line, after the station stopped ---
  op.close();
  await station.stop(); // SIGTERM: the session ends `stopped`; the store is outside its folder
  await waitFor(() => station.child.exitCode !== null, 'the station to exit', { timeoutMs: 30000 });
  const out = join(dir, 'session.mcap');
  const csvOut = join(dir, 'session.csv');
  const cliStarted = performance.now();
  await exec(krhr, ['sessions', 'export', String(id), '--mcap', out, '--db', db]);
  const cliSeconds = (performance.now() - cliStarted) / 1000;
  const csvStarted = performance.now();
  await exec(krhr, ['sessions', 'export', String(id), '--csv', csvOut, '--db', db]);
  const csvSeconds = (performance.now() - csvStarted) / 1000;
  const cliBytes = new Uint8Array(readFileSync(out));
  const cliFile = await readMcap(cliBytes, 'CLI export');
  const allRows = parseSessionCsv(readFileSync(csvOut, 'utf8'));
  compareSamples(cliFile, allRows, startNs, 'CLI export');
  check(cliFile.byTopic.get('/krhr/events').length >= events.length, 'CLI export: every event, the shutdown ones too',
    `${cliFile.byTopic.get('/krhr/events').length} events`);
  check(cliFile.metadata.get('session').get('end_reason') === 'stopped', 'CLI export: metadata end reason `stopped`');
  const bad = await exec(krhr, ['sessions', 'export', String(id), '--mcap', out, '--csv', csvOut, '--db', db]).catch((e) => e);
  check(bad.code === 2 && /one export at a time/.test(bad.stderr), '--mcap with --csv is a usage error');

  // --- figures ---
  const n = allRows.length;
  const dbBytes = statSync(db).size + (() => { try { return statSync(`${db}-wal`).size; } catch { return 0; } })();
  const csvBytes = statSync(csvOut).size;
  note(`${n} samples (${(n / (allRows[n - 1].t - allRows[0].t)).toFixed(0)} Hz), ${cliFile.byTopic.get('/krhr/events').length} events`);
  note(`bytes per sample: MCAP ${(cliBytes.byteLength / n).toFixed(1)}, CSV ${(csvBytes / n).toFixed(1)}, SQLite file ${(dbBytes / n).toFixed(1)} (whole store file, this session only)`);
  note(`CLI export (process included): MCAP ${(cliBytes.byteLength / 1e6 / cliSeconds).toFixed(2)} MB/s = ${(n / cliSeconds / 1000).toFixed(1)} k samples/s; CSV ${(csvBytes / 1e6 / csvSeconds).toFixed(2)} MB/s = ${(n / csvSeconds / 1000).toFixed(1)} k samples/s`);
  note(`REST export while recording: ${(live.bytes.byteLength / 1e6 / live.seconds).toFixed(2)} MB/s = ${(rows.length / live.seconds / 1000).toFixed(1)} k samples/s`);
}
