// Issue 12, 3c: `krhr --can udp://...` (the real-drive path) against `krhr sim-drives` (the
// simulated robot with physics) in two processes, 1 kHz (250 Hz for a sanitizer build), from
// bring-up through more than 10 s of holding the robot to SIGTERM, on this shared 2-core machine.
//
// Robust to the machine's stalls by design, not by luck: the supervision windows are seconds
// (test_config.mjs: heartbeats 50 ms x 60, 1000 missed cycles, a missed-period budget of 1000
// per second), the feedback wait is 0.8 of the period, UDP receive
// queues are deep (4 MiB asked for), sim-drives pauses its world during its own stalls instead
// of replaying them, and both processes serve from SCHED_FIFO threads where allowed (the
// station's control thread at 80, sim-drives at 70): with ordinary scheduling, under a load of
// 20 on this machine's 2 cores, sim-drives went unscheduled for up to 3.6 s and its heartbeats
// stopped. The test asserts behaviour (bring-up, holding without a fault,
// the drives handed back) and prints the timing figures.
import { check, note, sleep, waitFor } from '../../browser/lib/check.mjs';
import { canList, KrhrProcess, lostItsPort, sanitizerBuild } from '../lib/krhr.mjs';
import { stallTolerant, SUPERVISION_S, writeConfig } from '../lib/test_config.mjs';
import { freeUdpPorts } from '../lib/udp_bus.mjs';

const EXCHANGE_S = 11;

async function startPair(krhr, simConfig, stationConfig, db) {
  for (let attempt = 0; ; ++attempt) {
    const ports = await freeUdpPorts(6);
    const simPorts = ports.slice(0, 3);
    const stationPorts = ports.slice(3);
    const sim = new KrhrProcess(krhr, ['sim-drives', '--can', canList(stationPorts, simPorts), '--config', simConfig], { label: 'krhr sim-drives' });
    try {
      await sim.waitFor(/krhr sim-drives: serving/, 60000);
    } catch (e) {
      if (attempt < 2 && lostItsPort(sim.output())) continue;
      throw e;
    }
    const station = new KrhrProcess(krhr, ['--can', canList(simPorts, stationPorts), '--config', stationConfig,
      '--allow-non-rt', '--port', '0', '--db', db, '--start-mode', 'hold', '--print-hz', '1'], { label: 'krhr station' });
    try {
      await station.station(90000);
      return { sim, station };
    } catch (e) {
      await sim.stop('SIGKILL');
      if (attempt < 2 && lostItsPort(station.output())) continue;
      throw e;
    }
  }
}

export async function run({ krhr, repoRoot, dir, defer }) {
  // 1 kHz, the robot's rate; a sanitizer build (CI's) cannot keep it over UDP on 2 cores
  // (1 kHz: 8176 overruns in 11539 cycles, 86 % of the feedback late or missing), so it runs at
  // 250 Hz, which node-canopen's tests use too.
  const rateHz = sanitizerBuild(krhr) ? 250 : 1000;
  note(`${rateHz} Hz${rateHz < 1000 ? ': a sanitizer build of krhr' : ''}`);
  const tolerant = stallTolerant(rateHz);
  // Softer hold gains than the robot's (60 N m/rad, 0.25 N m s/rad): over UDP on a loaded machine
  // a TPDO or RPDO often misses its period, and the hold loop must stay stable with two or three
  // periods of delay, not one. With a rotor of 3e-4 kg m^2 the damping gain bounds it
  // (D T / J must stay well below 1 for a delay of d periods ~ 1/(2d+1)), the stiffness a little.
  const controller = { ...tolerant.controller, params: { hold_stiffness: 5, hold_damping: 0.05 } };
  const config = writeConfig(repoRoot, dir, 'robot.json', { drives: tolerant.drives, controller });
  const { sim, station } = await startPair(krhr, config, config, `${dir}/station.db`);
  defer(() => sim.stop('SIGKILL'));
  defer(() => station.stop('SIGKILL'));
  check(/every node operational/.test(station.output()), 'bring-up of the nine simulated drives over UDP succeeded');

  await waitFor(async () => {
    const s = await station.api('/api/status');
    return s.mode === "hold" && s.drives.every((d) => d.state === "operation enabled");
  }, 'every drive enabled, the robot held', { timeoutMs: 30000 });
  const first = await station.api('/api/status');
  const t0 = Date.now();
  while (Date.now() - t0 < EXCHANGE_S * 1000) {
    await sleep(1000);
    const s = await station.api('/api/status');
    check(s.mode === 'hold', `holding the robot at ${((Date.now() - t0) / 1000).toFixed(0)} s`, s.fault ? JSON.stringify(s.fault) : `z = ${s.pose.p[2].toFixed(4)} m`);
  }
  const last = await station.api('/api/status');
  const drift = Math.hypot(...last.pose.p.map((v, i) => v - first.pose.p[i]));
  note(`platform moved ${(drift * 1000).toFixed(2)} mm while held for ${EXCHANGE_S} s`);
  check(drift < 0.01, 'the simulated robot stayed where it was held (within 10 mm)', `${(drift * 1000).toFixed(2)} mm`);

  check(await station.stop('SIGTERM') === 0, 'SIGTERM ends the station with exit code 0');
  const out = station.output();
  check(/shutdown: 9 of 9 drives pre-operational with the host heartbeat watch cleared/.test(out), 'the station handed every drive back');
  const stopped = /krhr: stopped after (\d+) cycles, (\d+) overruns, wake-up latency p99 ([\d.]+) us, max ([\d.]+) us/.exec(out);
  const feedback = /feedback PDOs of 9 drives: (\d+) in time, (\d+) missing at the deadline, (\d+) arrived late/.exec(out);
  check(stopped && Number(stopped[1]) > 5 * rateHz, `more than ${5 * rateHz} cycles at ${rateHz} Hz`, stopped?.[0]);
  note(`station: ${stopped[0]}; ${feedback?.[0]}`);
  await sleep(SUPERVISION_S * 1000 + 500); // past the drives' watch of the host: none may fault now
  check(await sim.stop('SIGTERM') === 0, 'SIGTERM ends sim-drives with exit code 0');
  const states = sim.output().split('\n').filter((l) => / drives: /.test(l));
  note(states.join(' | ').replace(/\s+/g, ' '));
  check(states.length === 3 && states.every((l) => (l.match(/pre-operational, ready to switch on;/g) ?? []).length === 3),
    'every simulated drive ended pre-operational, disabled (ready to switch on), not in fault, not watching the host');
  note(sim.output().split('\n').find((l) => /served/.test(l))?.trim() ?? '');
}
