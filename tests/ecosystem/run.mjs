// Runs one interop scenario against a fresh simulated station, with the ecosystem's own client
// libraries (npm, test-only): @mcap/core (+ fzstd for zstd) reads the MCAP exports,
// @foxglove/ws-protocol's FoxgloveClient (over the `ws` package) reads the live stream.
//   node tests/ecosystem/run.mjs <scenario> --krhr PATH
// Exit codes: 0 passed, 1 failed, 77 skipped (node_modules missing outside CI).
import { dirname } from 'node:path';
import { fileURLToPath } from 'node:url';
import { missing, runScenario, scenarioCommandLine } from '../browser/lib/scenario_runner.mjs';

const { scenario, file, krhr } = scenarioCommandLine(dirname(fileURLToPath(import.meta.url)));
for (const name of ['@mcap/core', 'fzstd', '@foxglove/ws-protocol', 'ws']) {
  try {
    await import(name);
  } catch {
    missing('ecosystem', scenario, `${name} is not installed (npm ci at the repository root)`);
  }
}
const { run } = await import(file);
await runScenario('ecosystem', scenario, (defer) => run({ krhr, onCleanup: defer }));
