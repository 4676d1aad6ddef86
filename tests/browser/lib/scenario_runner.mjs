// What the node test runners (tests/browser, tests/ecosystem, tests/interop) share: their
// command line `node run.mjs <scenario> --krhr PATH [--NAME VALUE ...]`, the skip when a
// package is missing (exit 77 outside CI; under CI=... a failure), and running one scenario
// with its cleanups. Exit codes: 0 passed, 1 failed, 2 bad usage, 77 skipped.
import { existsSync } from 'node:fs';
import { join } from 'node:path';
import { checksPassed, Skip } from './check.mjs';

export const SKIP = 77;

// The scenario named on the command line, its file in `here`/scenarios/, `--krhr` and the other
// options (`opt(name)`: the value after --name, or null). Exits 2 on bad usage.
export function scenarioCommandLine(here, usageExtra = '') {
  const argv = process.argv.slice(2);
  const scenario = argv[0];
  const opt = (name) => {
    const i = argv.indexOf(`--${name}`);
    return i > 0 && i + 1 < argv.length ? argv[i + 1] : null;
  };
  const krhr = opt('krhr');
  if (!scenario || !krhr) {
    console.error(`usage: node run.mjs <scenario> --krhr PATH${usageExtra}`);
    process.exit(2);
  }
  const file = join(here, 'scenarios', `${scenario}.mjs`);
  if (!existsSync(file)) {
    console.error(`unknown scenario ${scenario}`);
    process.exit(2);
  }
  return { scenario, file, krhr, opt };
}

// Ends the run because `what` is missing: skipped outside CI, failed under CI (.ci/setup must
// have installed it).
export function missing(kind, scenario, what) {
  if (process.env.CI) {
    console.error(`${kind} test ${scenario}: ${what}; CI must have it (.ci/setup installs it)`);
    process.exit(1);
  }
  console.log(`SKIPPED ${kind} test ${scenario}: ${what} (run .ci/setup)`);
  process.exit(SKIP);
}

// Runs `body(defer)`: `defer(fn)` queues a cleanup; the cleanups run in reverse order whatever
// happened. A Skip thrown by the scenario skips it; any other error fails it, and `onFailure`
// (if given) prints what helps to understand it. Prints the outcome and exits.
export async function runScenario(kind, scenario, body, { onFailure = null } = {}) {
  const cleanups = [];
  const started = Date.now();
  let code = 0;
  try {
    await body((fn) => cleanups.push(fn));
    console.log(`${kind} test ${scenario}: ${checksPassed()} checks passed in ${((Date.now() - started) / 1000).toFixed(1)} s`);
  } catch (e) {
    if (e instanceof Skip) {
      console.log(`SKIPPED ${kind} test ${scenario}: ${e.message}`);
      code = SKIP;
    } else {
      console.error(`${kind} test ${scenario}: ${e.stack || e.message}`);
      if (onFailure) await Promise.resolve().then(onFailure).catch(() => {});
      code = 1;
    }
  } finally {
    for (const fn of cleanups.reverse()) {
      try {
        await fn();
      } catch (e) {
        console.error(`cleanup: ${e.message}`);
      }
    }
  }
  process.exit(code);
}
