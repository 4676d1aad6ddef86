// Robot configurations for the interop tests: the shipped geometry (config/robot.json) with
// the drive and controller sections a test needs, written to a temporary file.
import { readFileSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';

// Supervision windows of 1 s instead of the robot's 10-20 ms: this machine is shared and stalls
// for up to a few hundred milliseconds (a process that does not run cannot answer). The real
// robot keeps the short windows and real-time scheduling; here the tests assert behaviour
// (bring-up, exchange, faults they cause on purpose), and print timing as figures.
export function stallTolerant(rateHz) {
  return {
    drives: {
      rate_hz: rateHz,
      heartbeat_ms: 50,
      heartbeat_loss_periods: 20, // 1 s
      max_missed_cycles: Math.min(1000, rateHz), // 1 s
      // The UDP round trip through another process: the host waits this much longer than the
      // plan's deadline on the wire (515 us at the default plan), 965 us in all at 1 kHz.
      tunnel_delay_us: Math.round(0.45e6 / rateHz),
    },
    controller: { overrun_budget_per_s: rateHz, enable_timeout_s: 10 },
  };
}

// node-canopen runs its nine drives in one JavaScript process: on this shared 2-core machine it
// keeps up with 250 Hz (the rate the tests against it use), not with 1 kHz (see the figures the
// tests print). krhr against krhr (sim-drives) runs at 1 kHz.
export const NODE_CANOPEN_RATE_HZ = 250;

export function writeConfig(repoRoot, dir, name, sections) {
  const base = JSON.parse(readFileSync(join(repoRoot, 'config', 'robot.json'), 'utf8'));
  const merged = { ...base };
  for (const [key, value] of Object.entries(sections)) merged[key] = { ...(base[key] ?? {}), ...value };
  const path = join(dir, name);
  writeFileSync(path, JSON.stringify(merged, null, 2));
  return path;
}
