// Issue 12, 3b: a node-canopen master (one Device per bus) against `krhr sim-drives`: NMT reset
// with boot-ups, SDO upload and download (expedited and segmented), an abort for an absent
// object, PDO mapping by SDO, NMT start, SYNC (node-canopen's own producer) answered by TPDOs,
// heartbeats. Everything the master does goes through node-canopen's API.
import { createRequire } from 'node:module';
import { check, note, sleep, waitFor } from '../../browser/lib/check.mjs';
import { openTunnels, PLAN, startOnTunnels } from '../lib/network.mjs';
import { writeConfig } from '../lib/test_config.mjs';

const require = createRequire(import.meta.url);
const { Device, DataType, ObjectType, AccessType } = require('canopen');

const MASTER_ID = 0x70;
const SYNC_PERIOD_US = 10000;
const SDO = { timeout: 2000 };

function master(bus, nodes) {
  const device = new Device({ id: MASTER_ID });
  const eds = device.eds;
  for (const n of nodes) {
    eds.addSdoClientParameter(n, 0x600 + n, 0x580 + n);
    eds.addHeartbeatConsumer(n, 5000);
    // Where the TPDO1 of node n lands in the master: statusword and position actual.
    const status = eds.addEntry(0x2100 + n, { parameterName: `statusword ${n}`, objectType: ObjectType.VAR, dataType: DataType.UNSIGNED16, accessType: AccessType.READ_WRITE });
    const position = eds.addEntry(0x2200 + n, { parameterName: `position ${n}`, objectType: ObjectType.VAR, dataType: DataType.INTEGER32, accessType: AccessType.READ_WRITE });
    eds.addReceivePdo({ cobId: 0x180 + n, transmissionType: 1, dataObjects: [status, position] });
  }
  eds.setSyncCobId(0x80);
  eds.setSyncCyclePeriod(SYNC_PERIOD_US);
  device.addListener('message', (m) => bus.send({ id: m.id, data: Buffer.from(m.data), rtr: false }));
  bus.on('frame', (f) => device.receive({ id: f.id, data: f.data, len: f.data.length }));
  device.start();
  return device;
}

export async function run({ krhr, repoRoot, dir, defer }) {
  const tunnels = await openTunnels();
  defer(() => tunnels.close());
  const config = writeConfig(repoRoot, dir, 'sim.json', {});
  const sim = await startOnTunnels(krhr, tunnels, (can) => ['sim-drives', '--can', can, '--config', config], {
    label: 'krhr sim-drives', ready: /krhr sim-drives: serving/,
  });
  defer(() => sim.stop('SIGKILL'));

  const masters = tunnels.buses.map((bus, b) => master(bus, PLAN[b].nodes));
  defer(() => masters.forEach((m) => m.stop()));
  const raw = tunnels.buses.map(() => ({ tpdo1: {}, heartbeat: {} }));
  tunnels.buses.forEach((bus, b) => bus.on('frame', (f) => {
    const node = f.id & 0x7f;
    if ((f.id & 0x780) === 0x180) raw[b].tpdo1[node] = (raw[b].tpdo1[node] ?? 0) + 1;
    if ((f.id & 0x780) === 0x700 && f.data[0] !== 0) raw[b].heartbeat[node] = (raw[b].heartbeat[node] ?? 0) + 1;
  }));

  // NMT reset communication: every node answers with its boot-up.
  const bootUps = new Set();
  masters.forEach((m, b) => m.nmt.on('heartbeat', ({ deviceId, state }) => state === 0 && bootUps.add(`${b}:${deviceId}`)));
  masters.forEach((m, b) => PLAN[b].nodes.forEach((n) => m.nmt.resetCommunication(n)));
  await waitFor(() => bootUps.size === 9, 'nine boot-ups after NMT reset communication', { timeoutMs: 20000 });
  check(true, 'NMT reset communication answered by nine boot-ups');

  const m = masters[1];
  const up = (serverId, index, subIndex, dataType) => m.sdo.upload({ ...SDO, serverId, index, subIndex, dataType });
  const down = (serverId, index, subIndex, data, dataType) => m.sdo.download({ ...SDO, serverId, index, subIndex, data, dataType });

  check(await up(2, 0x1008, 0, DataType.VISIBLE_STRING) === 'EPOS4', 'segmented upload of 0x1008: EPOS4');
  check((await up(2, 0x100a, 0, DataType.VISIBLE_STRING)).length > 4, 'segmented upload of 0x100A', await up(2, 0x100a, 0, DataType.VISIBLE_STRING));
  const identity = [];
  for (let s = 1; s <= 4; ++s) identity.push(await up(2, 0x1018, s, DataType.UNSIGNED32));
  check(identity[0] === 0xfb && identity[3] === 5, 'expedited uploads of 0x1018: maxon vendor id, serial 5 (joint th_22)', identity.map((v) => v.toString(16)).join(' '));
  check(await up(2, 0x1000, 0, DataType.UNSIGNED32) === 0x00020192, '0x1000: a CiA 402 servo drive');

  await down(2, 0x1017, 0, 100, DataType.UNSIGNED16);
  check(await up(2, 0x1017, 0, DataType.UNSIGNED16) === 100, 'expedited download 0x1017 = 100 ms, read back');
  const label = 'joint th_22, leg 2';
  await down(2, 0x2f00, 0, label, DataType.VISIBLE_STRING);
  check(await up(2, 0x2f00, 0, DataType.VISIBLE_STRING) === label, 'segmented download of a 18-byte text, read back');

  let abort = null;
  try {
    await up(2, 0x2001, 0, DataType.UNSIGNED32);
  } catch (e) {
    abort = e;
  }
  check(abort && abort.code === 0x06020000, 'an absent object is aborted with 0x06020000', abort ? abort.message : 'no abort');

  // PDO mapping by SDO on every node of every bus: TPDO1 = statusword + position, every SYNC.
  for (const [b, mb] of masters.entries()) {
    for (const n of PLAN[b].nodes) {
      const d = (index, sub, value, type) => mb.sdo.download({ ...SDO, serverId: n, index, subIndex: sub, data: value, dataType: type });
      await d(0x1800, 1, 0x80000180 + n, DataType.UNSIGNED32);
      await d(0x1800, 2, 1, DataType.UNSIGNED8);
      await d(0x1a00, 0, 0, DataType.UNSIGNED8);
      await d(0x1a00, 1, 0x60410010, DataType.UNSIGNED32);
      await d(0x1a00, 2, 0x60640020, DataType.UNSIGNED32);
      await d(0x1a00, 0, 2, DataType.UNSIGNED8);
      await d(0x1800, 1, 0x40000180 + n, DataType.UNSIGNED32);
      for (const pdo of [0x1801, 0x1802, 0x1803]) await d(pdo, 1, 0xc0000180 + (pdo - 0x1800) * 0x100 + n, DataType.UNSIGNED32);
      await d(0x1017, 0, 100, DataType.UNSIGNED16);
    }
  }
  check(await up(3, 0x1a00, 2, DataType.UNSIGNED32) === 0x60640020, 'TPDO1 re-mapped by SDO on all nine nodes');
  let refused = null;
  try {
    await down(3, 0x1a00, 1, 0x60770010, DataType.UNSIGNED32); // while the PDO is valid
  } catch (e) {
    refused = e;
  }
  check(refused !== null, 're-mapping a valid PDO is refused (CiA 301)', refused?.message);

  // NMT start, then node-canopen's SYNC producer.
  const operational = new Set();
  masters.forEach((mb, b) => mb.nmt.on('heartbeat', ({ deviceId, state }) => state === 5 && operational.add(`${b}:${deviceId}`)));
  masters.forEach((mb, b) => PLAN[b].nodes.forEach((n) => mb.nmt.startNode(n)));
  await waitFor(() => operational.size === 9, 'nine operational heartbeats after NMT start', { timeoutMs: 20000 });
  check(true, 'NMT start: every node reports operational in its heartbeat');

  // The masters themselves go operational (node-canopen runs its PDOs only then).
  masters.forEach((mb) => mb.nmt.startNode());
  const values = {};
  m.pdo.on('pdo', (pdo) => { values[pdo.cobId] = pdo.dataObjects.map((o) => o.value); });
  const before = raw.map((r) => ({ ...r.tpdo1 }));
  const heartbeatsBefore = raw.map((r) => ({ ...r.heartbeat }));
  masters.forEach((mb) => mb.eds.setSyncGenerationEnable(true));
  const t0 = Date.now();
  await sleep(2000);
  masters.forEach((mb) => mb.eds.setSyncGenerationEnable(false));
  const seconds = (Date.now() - t0) / 1000;
  const answers = raw.flatMap((r, b) => PLAN[b].nodes.map((n) => (r.tpdo1[n] ?? 0) - (before[b][n] ?? 0)));
  note(`TPDO1 per node in ${seconds.toFixed(1)} s of SYNC every ${SYNC_PERIOD_US / 1000} ms: ${answers.join(' ')}`);
  check(Math.min(...answers) > 20, 'every node answered SYNC with TPDO1', `min ${Math.min(...answers)}`);
  const sw = values[0x182]?.[0];
  check(sw !== undefined && (sw & 0x4f) === 0x40, 'node-canopen decoded the statusword from TPDO1: switch on disabled', sw?.toString(16));
  check(values[0x182]?.[1] === await up(2, 0x6064, 0, DataType.INTEGER32), 'and the position equals 0x6064 read by SDO');
  const beats = raw.flatMap((r, b) => PLAN[b].nodes.map((n) => (r.heartbeat[n] ?? 0) - (heartbeatsBefore[b][n] ?? 0)));
  check(Math.min(...beats) >= 5, 'heartbeats every 100 ms from every node', beats.join(' '));

  check(await sim.stop('SIGTERM') === 0, 'SIGTERM ends sim-drives with exit code 0');
  check(/krhr sim-drives: stopped/.test(sim.output()), 'sim-drives printed its summary', sim.output().split('\n').filter((l) => /served/.test(l)).join(''));
}
