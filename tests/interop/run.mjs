// Runs one CANopen interop scenario against the krhr binary:
//   node tests/interop/run.mjs <scenario> --krhr PATH
// The peers are node-canopen devices or masters (root node_modules/, npm ci) on cannelloni UDP
// tunnels, or a second krhr (sim-drives). Exit codes: 0 passed, 1 failed, 77 skipped (node-canopen
// missing outside CI).
import { existsSync, mkdtempSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import { checksPassed } from '../browser/lib/check.mjs';

const SKIP = 77;
const here = dirname(fileURLToPath(import.meta.url));
const repoRoot = resolve(here, '..', '..');
const argv = process.argv.slice(2);
const scenario = argv[0];
const opt = (name) => {
  const i = argv.indexOf(`--${name}`);
  return i > 0 && i + 1 < argv.length ? argv[i + 1] : null;
};
const krhr = opt('krhr');
if (!scenario || !krhr) {
  console.error('usage: node run.mjs <scenario> --krhr PATH');
  process.exit(2);
}
const file = join(here, 'scenarios', `${scenario}.mjs`);
if (!existsSync(file)) {
  console.error(`unknown scenario ${scenario}`);
  process.exit(2);
}
if (!existsSync(join(repoRoot, 'node_modules', 'canopen', 'package.json'))) {
  const what = 'node-canopen is not installed (npm ci at the repository root)';
  if (process.env.CI) {
    console.error(`interop test ${scenario}: ${what}; CI must have it (.ci/setup)`);
    process.exit(1);
  }
  console.log(`SKIPPED interop test ${scenario}: ${what}`);
  process.exit(SKIP);
}

const dir = mkdtempSync(join(tmpdir(), 'krhr-interop-'));
const cleanups = [];
const started = Date.now();
let code = 0;
try {
  const { run } = await import(file);
  await run({ krhr, repoRoot, dir, defer: (fn) => cleanups.push(fn) });
  console.log(`interop test ${scenario}: ${checksPassed()} checks passed in ${((Date.now() - started) / 1000).toFixed(1)} s`);
} catch (e) {
  console.error(`interop test ${scenario}: ${e.stack || e.message}`);
  code = 1;
} finally {
  for (const fn of cleanups.reverse()) {
    try {
      await fn();
    } catch (e) {
      console.error(`cleanup: ${e.message}`);
    }
  }
  if (process.env.KRHR_INTEROP_KEEP) console.log(`kept ${dir}`);
  else rmSync(dir, { recursive: true, force: true });
}
process.exit(code);
