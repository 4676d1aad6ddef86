// Every page renders without errors on a laptop and on both tablet sizes (1024x768 landscape,
// 800x1280 portrait): no control outside the window, cut off or overlapping another; on Operate
// the pose and the jog pad are on screen together, on Tune the status. A screenshot of each
// page at each size is saved as a test artefact (and, with --docs DIR, those of the tablet sizes
// copied to DIR/screens/, the Operate page at laptop size to DIR/operate.png for the README).
import { copyFileSync, mkdirSync } from 'node:fs';
import { join } from 'node:path';
import { check, note, sleep, waitFor } from '../lib/check.mjs';
import { fullyOnScreen, layoutProblems } from '../lib/layout.mjs';
import { command, goTo, openStation, realProblems, stateOf, waitMode } from '../lib/ui.mjs';

const PAGES = ['operate', 'teach', 'tune', 'review', 'system'];
const SIZES = [
  { name: 'laptop', width: 1440, height: 900 },
  { name: 'tablet', width: 1024, height: 768 },
  { name: 'portrait', width: 800, height: 1280 },
];

export async function run({ station, newPage, shot, docs }) {
  const { page, problems } = await newPage();
  await openStation(page, station.url, { role: 'operator' });
  // A little motion and a taught path, so that the pictures show a robot that is not at home.
  await command(page, 'set_mode', { mode: 'guide' });
  await waitMode(page, 'guide');
  const home = (await stateOf(page)).pose;
  for (const [dx, dy, dz] of [[0.025, -0.02, 0.015], [-0.01, 0.015, 0.01], [0.01, 0.02, 0.0]]) {
    await command(page, 'sim_hand', { spring_to: { p: [home.p[0] + dx, home.p[1] + dy, home.p[2] + dz], quat_wxyz: home.quat_wxyz } });
    await sleep(1200);
    await command(page, 'record_waypoint', {});
  }
  await command(page, 'sim_hand', { release: true });
  await command(page, 'gripper', { opening: 0.06 });
  await sleep(1500);
  check((await stateOf(page)).mode === 'guide', 'the motion for the pictures ended without a fault', (await stateOf(page)).fault?.detail ?? '');

  const pages = [{ page, problems }];
  for (const size of SIZES) {
    const view = size.name === 'laptop' ? { page, problems } : await newPage({ viewport: { width: size.width, height: size.height } });
    if (view.page !== page) {
      pages.push(view);
      await openStation(view.page, station.url);
      await view.page.click('#hdr-take'); // the operator's view, with every control enabled
      await waitFor(() => view.page.evaluate(() => window.krhr.model.role === 'operator'), 'the take-over');
    }
    for (const name of PAGES) {
      await goTo(view.page, name);
      if (name === 'review') {
        await waitFor(() => view.page.evaluate(() => window.krhr.pages.review.plots.pointCount > 0), 'review plots', { timeoutMs: 20000 });
      }
      await sleep(name === 'system' ? 1200 : 300);
      await view.page.evaluate(() => window.scrollTo(0, 0));
      const height = await view.page.evaluate((n) => document.querySelector(`#page-${n}`).getBoundingClientRect().height, name);
      check(height > 100, `${size.name} ${size.width}x${size.height}: the ${name} page renders`, `${Math.round(height)} px high`);
      const layout = await layoutProblems(view.page);
      check(layout.length === 0, `${size.name}: no control of ${name} outside the window, cut off or overlapping`, layout.slice(0, 6).join(' | '));
      if (name === 'operate' && size.name !== 'laptop') {
        const on = await fullyOnScreen(view.page, ['#page-operate .pose-card', '#page-operate .jog-card', '#page-operate .viewport']);
        check(on['#page-operate .pose-card'] && on['#page-operate .jog-card'], `${size.name}: the pose and the jog pad are on screen together`, JSON.stringify(on));
      }
      if (name === 'tune') {
        const on = await fullyOnScreen(view.page, ['#page-tune .tune-status', '#page-tune tr[data-param] .c-status']);
        check(Object.values(on).every(Boolean), `${size.name}: Tune's status is on screen`, JSON.stringify(on));
      }
      const path = await shot(view.page, `${name}-${size.width}x${size.height}`);
      if (docs && size.name !== 'laptop') {
        mkdirSync(join(docs, 'screens'), { recursive: true });
        copyFileSync(path, join(docs, 'screens', `${name}-${size.width}x${size.height}.png`));
      }
      if (docs && name === 'operate' && size.name === 'laptop') {
        mkdirSync(docs, { recursive: true });
        copyFileSync(path, join(docs, 'operate.png'));
      }
      if (name === 'operate' && view.page !== page) {
        // A full stack of toasts stays clear of the jog pad.
        for (let k = 0; k < 3; k++) {
          await view.page.evaluate(() => import('/js/toast.mjs').then((m) => m.toast('a notice for the layout check', 'error')));
        }
        const clash = await view.page.evaluate(() => {
          const jog = document.querySelector('#page-operate .jog-card').getBoundingClientRect();
          return [...document.querySelectorAll('#toasts .toast')].map((t) => t.getBoundingClientRect())
            .some((r) => r.left < jog.right && r.right > jog.left && r.top < jog.bottom && r.bottom > jog.top);
        });
        const count = await view.page.locator('#toasts .toast').count();
        check(count > 0 && !clash, `${size.name}: toasts do not cover the jog pad`, `${count} toasts shown`);
        await view.page.evaluate(() => document.querySelectorAll('#toasts .toast').forEach((t) => t.remove()));
      }
    }
    const overflow = await view.page.evaluate(() => document.documentElement.scrollWidth - window.innerWidth);
    check(overflow <= 1, `${size.name}: no page is wider than the window`, `${overflow} px too wide`);
  }
  if (docs) note(`screenshots copied to ${join(docs, 'screens')}`);
  const real = await realProblems(station, pages.flatMap((p) => p.problems), note);
  check(real.length === 0, 'no console errors', real.join(' | '));
}
