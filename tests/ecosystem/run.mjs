// Runs one interop scenario against a fresh simulated station, with the ecosystem's own client
// libraries (npm, test-only): @mcap/core (+ fzstd for zstd) reads the MCAP exports,
// @foxglove/ws-protocol's FoxgloveClient (over the `ws` package) reads the live stream.
//   node tests/ecosystem/run.mjs <scenario> --krhr PATH
// Exit codes: 0 passed, 1 failed, 77 skipped (node_modules missing outside CI).
import { existsSync } from 'node:fs';
import { dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { checksPassed } from '../browser/lib/check.mjs';

const SKIP = 77;
const here = dirname(fileURLToPath(import.meta.url));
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
const scenarioFile = join(here, 'scenarios', `${scenario}.mjs`);
if (!existsSync(scenarioFile)) {
  console.error(`unknown scenario ${scenario}`);
  process.exit(2);
}
for (const name of ['@mcap/core', 'fzstd', '@foxglove/ws-protocol', 'ws']) {
  try {
    await import(name);
  } catch {
    const what = `${name} is not installed (npm ci at the repository root)`;
    if (process.env.CI) {
      console.error(`ecosystem test ${scenario}: ${what} — CI must have it (.ci/setup installs it)`);
      process.exit(1);
    }
    console.log(`SKIPPED ecosystem test ${scenario}: ${what}`);
    process.exit(SKIP);
  }
}

const { run } = await import(scenarioFile);
const started = Date.now();
const cleanups = [];
let code = 0;
try {
  await run({ krhr, onCleanup: (fn) => cleanups.push(fn) });
  console.log(`ecosystem test ${scenario}: ${checksPassed()} checks passed in ${((Date.now() - started) / 1000).toFixed(1)} s`);
} catch (e) {
  console.error(`ecosystem test ${scenario}: ${e.stack || e.message}`);
  code = 1;
} finally {
  for (const fn of cleanups.reverse()) await Promise.resolve().then(fn).catch(() => {});
}
process.exit(code);
