// Robot configurations for the interop tests: the shipped geometry (config/robot.json) with
// the drive and controller sections a test needs, written to a temporary file.
import { readFileSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';

// Supervision windows of seconds instead of the robot's 10-20 ms: this machine is shared and,
// under a load of 20 on its 2 cores, leaves a process unscheduled for up to a second or two (a
// process that does not run cannot answer; node-canopen's nine drives share one JavaScript
// thread). The real robot keeps the short windows and real-time scheduling; here the tests assert
// behaviour (bring-up, exchange, faults they cause on purpose), and print timing as figures.
export const SUPERVISION_S = 3; // heartbeats both ways; missed cycles as far as 1000 reach
export function stallTolerant(rateHz) {
  return {
    drives: {
      rate_hz: rateHz,
      heartbeat_ms: 50,
      heartbeat_loss_periods: (SUPERVISION_S * 1000) / 50,
      max_missed_cycles: Math.min(1000, SUPERVISION_S * rateHz), // 1000 at most: 1 s at 1 kHz
      feedback_wait_fraction: 0.8, // until the deadline of issue 12 part 2 derives it from the plan
      sdo_timeout_ms: 5000,
      mode_timeout_ms: 5000,
      boot_timeout_ms: 10000,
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
