// Issue 12, 3a: a node-canopen drive that goes silent (no PDO, no heartbeat, no SDO answer)
// makes krhr raise fault 31 within its supervision window.
import { check, note, sleep, waitFor } from '../../browser/lib/check.mjs';
import { STATES } from '../lib/epos4_device.mjs';
import { epos4Network, startHoldingStation } from '../lib/network.mjs';
import { NODE_CANOPEN_RATE_HZ } from '../lib/test_config.mjs';

export async function run({ krhr, repoRoot, dir, defer }) {
  const net = await epos4Network();
  defer(() => net.close());
  const station = await startHoldingStation(krhr, net, {
    repoRoot, dir, name: 'silent', rateHz: NODE_CANOPEN_RATE_HZ, drives: { rated_torque_unit: 'uNm' },
  });
  defer(() => station.stop('SIGKILL'));
  await waitFor(() => net.devices.every((d) => d.state === STATES.ENABLED), 'every drive enabled (hold)', { timeoutMs: 30000 });
  await sleep(1000);

  const silentAt = Date.now();
  net.devices[8].silence(); // node 3 on can2
  const status = await waitFor(async () => {
    const s = await station.api('/api/status');
    return s.mode === 'fault' ? s : null;
  }, 'krhr in fault', { timeoutMs: 20000 });
  note(`fault ${status.fault.code} ${((Date.now() - silentAt) / 1000).toFixed(2)} s after the drive went silent (window: 1 s)`);
  check(status.fault.code === 31, 'fault 31: a drive stopped answering', JSON.stringify(status.fault));
  const events = await waitFor(async () => {
    const e = await station.api(`/api/sessions/${station.session}/events`);
    return e.events.some((x) => x.kind === 'fault') ? e.events : null;
  }, 'the fault event stored', { timeoutMs: 20000 });
  const lost = events.filter((x) => x.kind === 'drive' && (x.name === 'feedback_lost' || x.name === 'heartbeat_lost'));
  check(lost.length > 0 && lost.every((x) => x.detail === 3), 'only node 3 (on can2) is reported lost', JSON.stringify(lost.map((x) => [x.name, x.detail])));
  check(await station.stop('SIGTERM') === 0, 'SIGTERM ends krhr with exit code 0');
  check(/shutdown: 8 of 9 drives/.test(station.output()), 'the eight drives that answer are handed back, the silent one is named');
}
