// Issue 12, 3a: a node-canopen drive that aborts an SDO transfer during bring-up: krhr refuses
// to start, naming the node, the object and the abort text, and exits 1.
import { check } from '../../browser/lib/check.mjs';
import { epos4Network, startOnTunnels } from '../lib/network.mjs';
import { NODE_CANOPEN_RATE_HZ, stallTolerant, writeConfig } from '../lib/test_config.mjs';

export async function run({ krhr, repoRoot, dir, defer }) {
  const net = await epos4Network();
  defer(() => net.close());
  // node 1 on can1 refuses the TPDO1 mapping entry (as a drive that cannot map it would).
  net.devices[3].abortSdo(0x1a00, 1, 0x06040041);
  const tolerant = stallTolerant(NODE_CANOPEN_RATE_HZ);
  const config = writeConfig(repoRoot, dir, 'abort.json', { drives: { ...tolerant.drives, rated_torque_unit: 'uNm' } });
  const p = await startOnTunnels(krhr, net, (can) => ['--can', can, '--config', config, '--allow-non-rt', '--port', '0',
    '--db', `${dir}/abort.db`]);
  defer(() => p.stop('SIGKILL'));
  const code = await p.exited;
  const out = p.output();
  check(code === 1, 'krhr refuses to start (exit 1)', `exit ${code}`);
  check(/node 1 on can1, object 0x1A00:01/.test(out), 'the message names the node, the bus and the object', out.trim().split('\n').pop());
  check(/0x06040041/.test(out) && /cannot be mapped/i.test(out), 'and the abort code with its CiA 301 text');
  check(!/operator station at/.test(out), 'the station never started');
}
