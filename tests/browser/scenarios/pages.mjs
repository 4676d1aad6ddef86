// Every page renders without errors, on a laptop and on a tablet screen; a screenshot of each
// is saved as a test artefact (and, with --docs DIR, the Operate page for the README).
import { copyFileSync, mkdirSync } from 'node:fs';
import { join } from 'node:path';
import { check, note, sleep } from '../lib/check.mjs';
import { command, goTo, openStation, realProblems, stateOf, waitMode } from '../lib/ui.mjs';

const PAGES = ['operate', 'teach', 'tune', 'review', 'system'];

export async function run({ station, newPage, shot, docs }) {
  const { page, problems } = await newPage();
  await openStation(page, station.url, { role: 'operator' });
  // A little motion, so that the pictures show a robot that is not at home.
  await command(page, 'set_mode', { mode: 'guide' });
  await waitMode(page, 'guide');
  const home = (await stateOf(page)).pose;
  await command(page, 'sim_hand', { spring_to: { p: [home.p[0] + 0.035, home.p[1] - 0.025, home.p[2] + 0.02], quat_wxyz: home.quat_wxyz } });
  await sleep(1500);
  await command(page, 'sim_hand', { release: true });
  await command(page, 'gripper', { opening: 0.06 });
  await sleep(1500);

  for (const name of PAGES) {
    await goTo(page, name);
    await sleep(name === 'review' || name === 'system' ? 2500 : 800);
    const size = await page.evaluate((n) => document.querySelector(`#page-${n}`).getBoundingClientRect().height, name);
    check(size > 100, `the ${name} page renders`, `${Math.round(size)} px high`);
    const path = await shot(page, name);
    if (name === 'operate' && docs) {
      mkdirSync(docs, { recursive: true });
      copyFileSync(path, join(docs, 'operate.png'));
      note(`copied to ${join(docs, 'operate.png')}`);
    }
  }

  const tablet = await newPage({ viewport: { width: 1024, height: 768 } });
  await openStation(tablet.page, station.url);
  for (const name of ['operate', 'teach']) {
    await goTo(tablet.page, name);
    await sleep(800);
    const overflow = await tablet.page.evaluate(() => document.documentElement.scrollWidth - window.innerWidth);
    check(overflow <= 1, `the ${name} page fits a tablet's width`, `${overflow} px too wide`);
    await shot(tablet.page, `${name}-tablet`);
  }
  const real = await realProblems(station, [...problems, ...tablet.problems], note);
  check(real.length === 0, 'no console errors', real.join(' | '));
}
