// Issue 12, 3a: a node-canopen drive that sends an EMCY (and goes to CiA 402 fault, as an EPOS4
// does) makes krhr raise fault 30 naming the joint and the EMCY; SIGTERM still ends cleanly.
import { check, note, sleep, waitFor } from '../../browser/lib/check.mjs';
import { STATES } from '../lib/epos4_device.mjs';
import { holdingEpos4 } from '../lib/network.mjs';

export async function run({ krhr, repoRoot, dir, defer }) {
  const { net, station } = await holdingEpos4(krhr, { repoRoot, dir, defer }, 'emcy');
  await sleep(1000);

  const culprit = net.devices[4]; // node 2 on can1: joint th_22
  const raisedAt = Date.now();
  culprit.raiseError(0x2310, { register: 0x03 }); // continuous overcurrent, device output side
  const { status, events } = await station.fault();
  note(`fault ${status.fault.code} ${((Date.now() - raisedAt) / 1000).toFixed(2)} s after the EMCY was sent`);
  check(status.fault.code === 30, 'fault 30: a drive reported a fault', JSON.stringify(status.fault));
  const fault = events.find((x) => x.kind === 'fault');
  check(fault.code === 30 && /joint th_22/.test(fault.text) && /EMCY 0x2310 continuous overcurrent/.test(fault.text),
    'the fault names the joint and the EMCY', fault.text);
  const emcy = events.find((x) => x.kind === 'emcy' && x.code === 0x2310);
  check(emcy && emcy.detail === 2, 'the EMCY itself is logged with the node id', emcy ? JSON.stringify(emcy) : 'none');
  // The station disables the others with its next RPDOs; this process sees them when it runs.
  const others = net.devices.filter((d) => d !== culprit);
  await waitFor(() => others.every((d) => d.state !== STATES.ENABLED),
    'the other drives disabled by the fault', { timeoutMs: 20000 });
  note(`drive states after the fault: ${net.devices.map((d) => d.state).join(', ')}`);

  check(await station.stop('SIGTERM') === 0, 'SIGTERM ends krhr with exit code 0');
  check(net.devices.every((d) => d.value(0x1016, 1) === 0), 'every drive handed back (host watch cleared)');
}
