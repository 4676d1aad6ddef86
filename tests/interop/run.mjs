// Runs one CANopen interop scenario against the krhr binary:
//   node tests/interop/run.mjs <scenario> --krhr PATH
// The peers are node-canopen devices or masters (root node_modules/, npm ci) on cannelloni UDP
// tunnels, or a second krhr (sim-drives). Exit codes: 0 passed, 1 failed, 77 skipped (node-canopen
// missing outside CI). KRHR_INTEROP_KEEP=1 keeps the scenario's folder.
import { existsSync, mkdtempSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import { missing, runScenario, scenarioCommandLine } from '../browser/lib/scenario_runner.mjs';

const here = dirname(fileURLToPath(import.meta.url));
const repoRoot = resolve(here, '..', '..');
const { scenario, file, krhr } = scenarioCommandLine(here);
if (!existsSync(join(repoRoot, 'node_modules', 'canopen', 'package.json'))) {
  missing('interop', scenario, 'node-canopen is not installed (npm ci at the repository root)');
}
const dir = mkdtempSync(join(tmpdir(), 'krhr-interop-'));
const { run } = await import(file);
await runScenario('interop', scenario, (defer) => {
  defer(() => {
    if (process.env.KRHR_INTEROP_KEEP) console.log(`kept ${dir}`);
    else rmSync(dir, { recursive: true, force: true });
  });
  return run({ krhr, repoRoot, dir, defer });
});
