// Issue 12, 3a: a node-canopen drive that goes silent (no PDO, no heartbeat, no SDO answer)
// makes krhr raise fault 31 within its supervision window.
import { check, note, sleep } from '../../browser/lib/check.mjs';
import { holdingEpos4 } from '../lib/network.mjs';
import { SUPERVISION_S } from '../lib/test_config.mjs';

export async function run({ krhr, repoRoot, dir, defer }) {
  const { net, station } = await holdingEpos4(krhr, { repoRoot, dir, defer }, 'silent');
  await sleep(1000);

  const silentAt = Date.now();
  net.devices[8].silence(); // node 3 on can2
  const { status, events } = await station.fault();
  note(`fault ${status.fault.code} ${((Date.now() - silentAt) / 1000).toFixed(2)} s after the drive went silent (window: ${SUPERVISION_S} s)`);
  check(status.fault.code === 31, 'fault 31: a drive stopped answering', JSON.stringify(status.fault));
  const lost = events.filter((x) => x.kind === 'drive' && (x.name === 'feedback_lost' || x.name === 'heartbeat_lost'));
  check(lost.length > 0 && lost.every((x) => x.detail === 3), 'only node 3 (on can2) is reported lost', JSON.stringify(lost.map((x) => [x.name, x.detail])));
  check(await station.stop('SIGTERM') === 0, 'SIGTERM ends krhr with exit code 0');
  check(/shutdown: 8 of 9 drives/.test(station.output()), 'the eight drives that answer are handed back, the silent one is named',
    station.output().split('\n').filter((l) => /shutdown/.test(l)).join(' | '));
}
