// Issue 12, 3a: `krhr --can udp://...` (the real-drive path: wall clock, deadlines, missed
// periods) against nine EPOS4-like node-canopen devices. Bring-up succeeds (EPOS4 defaults: 4+4
// PDOs valid, a fixed 0x60C2 index, 0x6076 in uN m, a lagging 0x6061), the cyclic exchange runs
// for more than 10 s holding the robot, SIGTERM ends with every drive disabled, pre-operational,
// no longer watching the host and not in fault, and a second start needs no power cycle.
import { check, note, sleep, waitFor } from '../../browser/lib/check.mjs';
import { STATES } from '../lib/epos4_device.mjs';
import { epos4Network, startHoldingStation } from '../lib/network.mjs';
import { NODE_CANOPEN_RATE_HZ, SUPERVISION_S } from '../lib/test_config.mjs';

const EXCHANGE_S = 11;

function figures(output) {
  const stopped = /krhr: stopped after (\d+) cycles, (\d+) overruns/.exec(output);
  const feedback = /feedback PDOs of \d+ drives: (\d+) in time, (\d+) missing at the deadline, (\d+) arrived late/.exec(output);
  return {
    cycles: stopped ? Number(stopped[1]) : 0,
    overruns: stopped ? Number(stopped[2]) : 0,
    fresh: feedback ? Number(feedback[1]) : 0,
    missing: feedback ? Number(feedback[2]) : 0,
    late: feedback ? Number(feedback[3]) : 0,
  };
}

export async function run({ krhr, repoRoot, dir, defer }) {
  const net = await epos4Network();
  defer(() => net.close());
  const epos4 = { repoRoot, dir, rateHz: NODE_CANOPEN_RATE_HZ, drives: { rated_torque_unit: 'uNm' } };
  const station = await startHoldingStation(krhr, net, { ...epos4, name: 'first' });
  defer(() => station.stop('SIGKILL'));
  const out = station.output();
  check(/every node operational/.test(out), 'bring-up of the nine node-canopen drives succeeded');
  check((out.match(/0x6076 = 513000 uNm, mode 10 confirmed by 0x6061/g) ?? []).length === 9,
    '0x6076 read in uN m and the mode confirmed by polling 0x6061 on every drive');
  check(net.devices.every((d) => (d.value(0x1402, 1) & 0x80000000) !== 0 && (d.value(0x1803, 1) & 0x80000000) !== 0),
    'the PDOs an EPOS4 enables at power-up and krhr does not use were disabled');
  check(net.devices.every((d) => d.value(0x60c2, 1) === 1000 / NODE_CANOPEN_RATE_HZ && d.value(0x60c2, 2) === -3),
    `0x60C2 = ${1000 / NODE_CANOPEN_RATE_HZ} x 10^-3 s with the read-only index left alone`);

  await waitFor(() => net.devices.every((d) => d.state === STATES.ENABLED), 'every drive enabled (hold)', { timeoutMs: 30000 });
  const start = net.devices.map((d) => ({ ...d.counters }));
  const busStart = net.buses.map((b) => ({ ...b.counters }));
  const t0 = Date.now();
  while (Date.now() - t0 < EXCHANGE_S * 1000) {
    await sleep(1000);
    const status = await station.api('/api/status');
    check(status.mode === 'hold', `holding the robot at ${((Date.now() - t0) / 1000).toFixed(0)} s`, status.fault ? JSON.stringify(status.fault) : '');
  }
  const seconds = (Date.now() - t0) / 1000;
  const syncs = net.devices.map((d, i) => d.counters.syncs - start[i].syncs);
  const rpdos = net.devices.map((d, i) => d.counters.rpdos - start[i].rpdos);
  check(Math.min(...syncs) > 500, 'every drive saw more than 500 SYNCs during the exchange', `min ${Math.min(...syncs)}`);
  check(Math.min(...rpdos) > 500, 'every drive got more than 500 RPDOs', `min ${Math.min(...rpdos)}`);
  const moved = net.buses.reduce((n, b, i) => n + b.counters.sent - busStart[i].sent + b.counters.received - busStart[i].received, 0);
  note(`node-canopen side: ${moved} frames in ${seconds.toFixed(1)} s = ${(moved / seconds).toFixed(0)} frames/s over 3 tunnels (SYNC ${(syncs[0] / seconds).toFixed(0)}/s per drive)`);

  const exit = await station.stop('SIGTERM');
  check(exit === 0, 'SIGTERM ends krhr with exit code 0', `exit ${exit}`);
  check(/shutdown: 9 of 9 drives pre-operational with the host heartbeat watch cleared/.test(station.output()),
    'shutdown handed every drive back');
  const f = figures(station.output());
  note(`krhr at ${NODE_CANOPEN_RATE_HZ} Hz: ${f.cycles} cycles, ${f.overruns} overruns, feedback PDOs ${f.fresh} in time / ${f.missing} missing / ${f.late} late, no fault`);
  check(f.cycles > 1000, 'krhr ran more than 1000 cycles', `${f.cycles}`);
  const disabled = (d) => d.state === STATES.READY || d.state === STATES.DISABLED;
  check(net.devices.every(disabled), 'every drive is disabled after SIGTERM', net.devices.map((d) => d.state).join(', '));
  check(net.devices.every((d) => d.nmtState === 127), 'every drive is pre-operational');
  check(net.devices.every((d) => d.value(0x1016, 1) === 0), 'no drive watches the host heartbeat any more');
  await sleep(SUPERVISION_S * 1000 + 1000); // past the consumer time: a drive still watching would react now
  check(net.devices.every((d) => disabled(d) && d.counters.heartbeatLosses === 0),
    'two seconds later: no drive in fault, no heartbeat loss');

  // The next start needs no power cycle.
  const again = await startHoldingStation(krhr, net, { ...epos4, name: 'second', extraArgs: ['--duration', '4'] });
  defer(() => again.stop('SIGKILL'));
  await waitFor(() => net.devices.every((d) => d.state === STATES.ENABLED), 'every drive enabled again', { timeoutMs: 30000 });
  const code = await again.exited;
  check(code === 0, 'the second run came up, held and ended by itself', `exit ${code}`);
  check(net.devices.every(disabled), 'and left every drive disabled again');
}
