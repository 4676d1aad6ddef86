// The test's side of the tunnels: one UdpBus per bus of the plan, with the devices on it.
import { join } from 'node:path';
import { waitFor } from '../../browser/lib/check.mjs';
import { CanSegment, STATES } from './epos4_device.mjs';
import { NODE_CANOPEN_RATE_HZ, stallTolerant, writeConfig } from './test_config.mjs';
import { canList, KrhrProcess, lostItsPort } from './krhr.mjs';
import { freeUdpPorts, UdpBus } from './udp_bus.mjs';

export const PLAN = [
  { name: 'can0', nodes: [1, 2, 3] },
  { name: 'can1', nodes: [1, 2, 3] },
  { name: 'can2', nodes: [1, 2, 3] },
];

// Opens one tunnel per bus; krhr's ports are chosen (free a moment ago) and can be re-chosen.
export async function openTunnels(count = PLAN.length) {
  const buses = [];
  for (let b = 0; b < count; ++b) buses.push(await UdpBus.open(PLAN[b].name, 0, 0));
  const tunnels = {
    buses,
    krhrPorts: [],
    async choosePorts() {
      this.krhrPorts = await freeUdpPorts(buses.length);
      buses.forEach((bus, i) => { bus.remotePort = this.krhrPorts[i]; });
    },
    // krhr's --can list (frames to our ports, received on krhr's).
    krhrCan() {
      return canList(buses.map((b) => b.localPort), this.krhrPorts);
    },
    async close() {
      await Promise.all(buses.map((b) => b.close()));
    },
  };
  await tunnels.choosePorts();
  return tunnels;
}

// Nine EPOS4-like node-canopen devices, three per bus, in plan (joint) order.
export async function epos4Network() {
  const tunnels = await openTunnels();
  const devices = [];
  tunnels.buses.forEach((bus, b) => {
    const segment = new CanSegment(bus);
    for (const node of PLAN[b].nodes) {
      devices.push(segment.add({ id: node, serial: 100 + 10 * b + node, name: `node ${node} on ${PLAN[b].name}` }));
    }
  });
  return { ...tunnels, devices };
}

// Starts krhr with `args(canList)`; picks new ports and tries again when another process took
// one of those it was given (at most 3 times).
export async function startOnTunnels(binary, tunnels, args, { label = 'krhr', ready = null } = {}) {
  for (let attempt = 0; ; ++attempt) {
    const p = new KrhrProcess(binary, args(tunnels.krhrCan()), { label });
    try {
      if (ready) await p.waitFor(ready, 90000);
      return p;
    } catch (e) {
      if (attempt < 2 && p.exitCode !== null && lostItsPort(p.output())) {
        await tunnels.choosePorts();
        continue;
      }
      throw e;
    }
  }
}

// A station on the tunnels of `net` holding the robot, with the stall-tolerant windows at
// `rateHz` (test_config.mjs); `drives` adds to the drives section.
export async function startHoldingStation(binary, net, { repoRoot, dir, name, rateHz, drives = {}, extraArgs = [] }) {
  const tolerant = stallTolerant(rateHz);
  const config = writeConfig(repoRoot, dir, `${name}.json`, {
    drives: { ...tolerant.drives, ...drives },
    controller: tolerant.controller,
  });
  const args = (can) => ['--can', can, '--config', config, '--allow-non-rt', '--port', '0', '--db', join(dir, `${name}.db`),
    '--start-mode', 'hold', '--print-hz', '1', ...extraArgs];
  const station = await startOnTunnels(binary, net, args, { label: `krhr ${name}`, ready: /krhr: operator station at/ });
  await station.station();
  return station;
}

// Nine EPOS4-like drives (uN m) with a station holding the robot on them, every drive enabled.
export async function holdingEpos4(binary, { repoRoot, dir, defer }, name) {
  const net = await epos4Network();
  defer(() => net.close());
  const station = await startHoldingStation(binary, net, {
    repoRoot, dir, name, rateHz: NODE_CANOPEN_RATE_HZ, drives: { rated_torque_unit: 'uNm' },
  });
  defer(() => station.stop('SIGKILL'));
  await waitFor(() => net.devices.every((d) => d.state === STATES.ENABLED), 'every drive enabled (hold)', { timeoutMs: 30000 });
  return { net, station };
}
