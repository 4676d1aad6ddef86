// Runs one browser scenario against a fresh simulated station:
//   node tests/browser/run.mjs <scenario> --krhr PATH [--artifacts DIR] [--web DIR] [--docs DIR]
// Starts `krhr --sim --port 0 --db <fresh file> --duration 400`, drives Debian's chromium with
// playwright-core, saves screenshots into the artifacts folder. Exit codes: 0 passed, 1 failed,
// 77 skipped (chromium or node_modules missing outside CI, or a server feature not there yet).
import { existsSync, mkdirSync } from 'node:fs';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import { chromiumPresent, CHROMIUM, launchBrowser, newPage } from './lib/browser.mjs';
import { missing, runScenario, scenarioCommandLine } from './lib/scenario_runner.mjs';
import { startStation } from './lib/station.mjs';

const here = dirname(fileURLToPath(import.meta.url));
const { scenario, file, krhr, opt } =
  scenarioCommandLine(here, ' [--artifacts DIR] [--web DIR] [--docs DIR]');
const artifacts = resolve(opt('artifacts') ?? join(process.cwd(), 'artifacts'));
const web = opt('web');
const docs = opt('docs');

if (!chromiumPresent()) missing('browser', scenario, `no chromium at ${CHROMIUM}`);
try {
  await import('playwright-core');
} catch {
  missing('browser', scenario, 'playwright-core is not installed (npm ci at the repository root)');
}
const webRoot = web ?? join(here, '..', '..', 'web');
if (!existsSync(join(webRoot, 'vendor', 'three', 'build', 'three.module.js'))) {
  missing('browser', scenario, `${join(webRoot, 'vendor')} is missing (npm ci at the repository root copies it there)`);
}

mkdirSync(artifacts, { recursive: true });
const { run } = await import(file);
// The station's --duration is only a safety net (every scenario stops its station): long enough
// for the longest scenario on a loaded machine.
const STATION_SECONDS = 400;
let station = null;
let browser = null;
await runScenario('browser', scenario, async (defer) => {
  // Last out: the station (the current one: a scenario may have restarted it), then the browser.
  defer(() => station?.stop());
  defer(() => browser?.close());
  station = await startStation(krhr, { web, duration: STATION_SECONDS });
  browser = await launchBrowser();
  console.log(`browser test ${scenario}: station ${station.base}, chromium ${browser.version()}`);
  await run({
    station, browser, artifacts, docs, krhr,
    // Starts another station (e.g. on the same port after stopping the first); stopped at the end.
    restartStation: async (options) => {
      station = await startStation(krhr, { web, duration: STATION_SECONDS, ...options });
      return station;
    },
    newPage: (options) => newPage(browser, options),
    shot: async (page, name) => {
      const path = join(artifacts, `${scenario}-${name}.png`);
      await page.screenshot({ path });
      console.log(`  --  screenshot ${path}`);
      return path;
    },
  });
}, {
  onFailure: () => {
    if (!station) return;
    // The events and faults it printed, then its last status lines (one a second).
    const lines = station.output().split('\n');
    const status = lines.filter((l) => /^t=\s/.test(l));
    const said = lines.filter((l) => l.trim() && !/^t=\s/.test(l)).join('\n');
    console.error(`--- krhr output but its status lines (last 4000 characters) ---\n${said.slice(-4000)}`);
    console.error(`--- krhr's last status lines ---\n${status.slice(-3).join('\n')}`);
  },
});
