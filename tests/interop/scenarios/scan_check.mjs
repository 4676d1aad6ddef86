// Issue 12, 5: `krhr drives scan` and `krhr drives check` over cannelloni UDP, against the
// EPOS4-like node-canopen drives (one of them unplanned, one planned drive missing, one with an
// error history) and against `krhr sim-drives`.
import { check, note } from '../../browser/lib/check.mjs';
import { canList, KrhrProcess } from '../lib/krhr.mjs';
import { epos4Network, startOnTunnels } from '../lib/network.mjs';
import { NODE_CANOPEN_RATE_HZ, stallTolerant, writeConfig } from '../lib/test_config.mjs';
import { freeUdpPorts } from '../lib/udp_bus.mjs';

async function tool(binary, tunnels, args) {
  const p = await startOnTunnels(binary, tunnels, (can) => ['drives', ...args(can)]);
  const code = await p.exited;
  return { code, out: p.output() };
}

async function againstNodeCanopen(krhr, repoRoot, dir, defer) {
  const net = await epos4Network();
  defer(() => net.close());
  const tolerant = stallTolerant(NODE_CANOPEN_RATE_HZ);
  const config = writeConfig(repoRoot, dir, 'scan.json', { drives: { ...tolerant.drives, rated_torque_unit: 'uNm' } });
  net.devices[7].raiseError(0x4210, { register: 0x09, fault: false }); // an old warning: in 0x1003
  net.devices[7].raiseError(0x3220, { register: 0x05, fault: false });

  const scan = await tool(krhr, net, (can) => ['scan', '--can', can, '--config', config]);
  check(scan.code === 0, 'scan: every planned node answered (exit 0)', `exit ${scan.code}`);
  const rows = scan.out.split('\n').filter((l) => /^can\d\s+\d\s+yes\s+0x000000FB/.test(l));
  check(rows.length === 9, 'scan: a row per drive with the maxon vendor id', `${rows.length} rows`);
  check(rows.every((r) => /EPOS4\s+node-canopen 6\.2\.1 E?/.test(r) || /EPOS4/.test(r)) && rows.every((r) => /\syes\s+513000\s/.test(r)),
    'scan: device name, CST supported, 0x6076 = 513000');
  check(/node 2 on can2: error history, newest first: 0x3220 DC link undervoltage; 0x4210 excess temperature of the device/.test(scan.out),
    'scan: the error history 0x1003, newest first, decoded', scan.out.split('\n').find((l) => /error history/.test(l)));
  check(/0x6076 = 513000.*matches/.test(scan.out), 'scan: 0x6076 judged under the configured unit (uNm): matches');

  // A plan that lacks node 3 on can0 and expects a node 4 on can1 that is not there.
  const plan = [{ name: 'can0', nodes: [1, 2] }, { name: 'can1', nodes: [1, 2, 3, 4] }, { name: 'can2', nodes: [1, 2, 3] }];
  const other = writeConfig(repoRoot, dir, 'other.json', {
    drives: { ...tolerant.drives, rated_torque_unit: 'mNm', buses: plan, position_reference: 'homing' },
  });
  const odd = await tool(krhr, net, (can) => ['scan', '--can', can, '--config', other]);
  check(odd.code === 1, 'scan with a plan that expects a missing node: exit 1', `exit ${odd.code}`);
  check(/configured but silent: node 4 on can1/.test(odd.out), 'scan names the planned node that did not answer');
  check(/answered but not configured: node 3 on can0/.test(odd.out), 'scan names the node that answered but is not planned');
  check(/0x6076 = 513000, i\.e\. 513 N m read as mN m \(CiA 402\) or 0\.513 N m read as uN m.*DIFFERS/.test(odd.out),
    'scan names both readings of 0x6076 when the unit does not match');

  const ok = await tool(krhr, net, (can) => ['check', '--can', can, '--config', config, '--cycles', '250']);
  check(ok.code === 0, 'check: every drive ready (exit 0)', ok.out.split('\n').slice(-2).join(' '));
  check((ok.out.match(/: ready \(/g) ?? []).length === 9, 'check: nine drives ready, with the figures of the exchange');
  note(ok.out.split('\n').find((l) => /node 1 on can0: ready/.test(l)));
  check(net.devices.every((d) => d.counters.rpdos === 0 || d.state !== 'operation enabled') && net.devices.every((d) => d.state !== 'operation enabled'),
    'check enabled no power stage');
  check(net.devices.every((d) => d.nmtState === 127 && d.value(0x1016, 1) === 0), 'check handed the drives back (pre-operational, no host watch)');

  net.devices[2].raiseError(0x2310, { register: 0x03, persist: true }); // a fault that stays
  net.devices[6].abortSdo(0x60a9, 0, 0x06090030);
  const bad = await tool(krhr, net, (can) => ['check', '--can', can, '--config', config, '--cycles', '250']);
  check(bad.code === 1, 'check with a faulted drive and one that refuses 0x60A9: exit 1', `exit ${bad.code}`);
  check(/node 3 on can0: NOT READY: in CiA 402 fault \(last error 0x2310 continuous overcurrent/.test(bad.out),
    'check names the drive in fault and its last error (0x603F)', bad.out.split('\n').find((l) => /node 3 on can0: NOT/.test(l)));
  check(/node 1 on can2: NOT READY: .*object 0x60A9:00.*0x06090030/.test(bad.out), 'check names the drive that aborted the SDO, the object and the code');
  check(/7 of 9 drives ready/.test(bad.out), 'check: the seven others ready');
}

async function againstSimDrives(krhr, repoRoot, dir, defer) {
  const config = writeConfig(repoRoot, dir, 'sim.json', {});
  const ports = await freeUdpPorts(6);
  const simPorts = ports.slice(0, 3);
  const toolPorts = ports.slice(3);
  const sim = new KrhrProcess(krhr, ['sim-drives', '--can', canList(toolPorts, simPorts), '--config', config], { label: 'sim-drives' });
  defer(() => sim.stop('SIGKILL'));
  await sim.waitFor(/krhr sim-drives: serving/);
  const run = async (args) => {
    const p = new KrhrProcess(krhr, ['drives', ...args, '--can', canList(simPorts, toolPorts), '--config', config]);
    return { code: await p.exited, out: p.output() };
  };
  const scan = await run(['scan']);
  check(scan.code === 0 && /9 nodes answered, 0 of the plan missing, 0 not in the plan/.test(scan.out), 'scan against sim-drives: nine drives');
  const ok = await run(['check', '--cycles', '500']);
  check(ok.code === 0 && /9 of 9 drives ready/.test(ok.out), 'check against sim-drives: nine drives ready', ok.out.split('\n').slice(-2).join(' '));
  check(await sim.stop('SIGTERM') === 0, 'sim-drives ends cleanly');
  check(/can0 drives: node 1 pre-operational, switch on disabled;/.test(sim.output()), 'the simulated drives were never enabled');
}

export async function run({ krhr, repoRoot, dir, defer }) {
  await againstNodeCanopen(krhr, repoRoot, dir, defer);
  await againstSimDrives(krhr, repoRoot, dir, defer);
}
