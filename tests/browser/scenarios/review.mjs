// Review: the session list shows the current (running) session, its plots draw points, moving the
// cursor moves the 3D replay, a click pins the instant into the URL, a review link opens the same
// instant, CSV export of the visible range downloads a file with a header row, and MCAP export an
// MCAP file (the magic at both ends; tests/ecosystem/ reads its contents).
import { readFileSync } from 'node:fs';
import { check, note, sleep, waitFor } from '../lib/check.mjs';
import { command, goTo, openStation, realProblems, stateOf, waitMode } from '../lib/ui.mjs';

// Pushes the simulated platform around for a while so that the session has motion in it.
// Returns the session times (s) during which it moved.
async function makeMotion(page) {
  await command(page, 'set_mode', { mode: 'guide' });
  await waitMode(page, 'guide');
  const { pose: home, t: from } = await stateOf(page);
  for (const [dx, dz] of [[0.03, 0], [0.03, 0.02], [-0.02, 0.02], [0, 0]]) {
    await command(page, 'sim_hand', { spring_to: { p: [home.p[0] + dx, home.p[1], home.p[2] + dz], quat_wxyz: home.quat_wxyz } });
    await sleep(700);
  }
  const to = (await stateOf(page)).t;
  await command(page, 'sim_hand', { release: true });
  await command(page, 'set_mode', { mode: 'hold' });
  await sleep(500);
  return { from, to };
}

export async function run({ station, newPage, shot }) {
  const { page, problems } = await newPage({ acceptDownloads: true });
  await openStation(page, station.url, { role: 'operator' });
  const motion = await makeMotion(page);
  await sleep(600); // the session writer commits about every 100 ms

  const running = (await station.api('GET', '/api/sessions')).json.sessions.find((s) => s.running);
  check(Boolean(running), 'the station reports a running session', `session ${running?.id}`);
  await goTo(page, 'review');
  const row = page.locator(`#page-review tr[data-id="${running.id}"]`);
  await row.waitFor();
  check(/running/.test(await row.textContent()), 'the sessions list shows the current session as running');

  await waitFor(() => page.evaluate(() => window.krhr.pages.review.plots.pointCount > 0), 'plotted points', { timeoutMs: 30000 });
  const points = await page.evaluate(() => window.krhr.pages.review.plots.pointCount);
  const plots = await page.locator('#page-review .uplot').count();
  check(plots >= 4 && points > 100, 'the session plots draw points', `${plots} plots, ${points} points`);

  // Hover instants before and during the motion (however long the page took to load under a
  // busy machine): the replay platform moves between them.
  const over = page.locator('#page-review .uplot .u-over').first();
  const box = await over.boundingBox();
  const xOf = (t) => page.evaluate((tAbs) => {
    const r = window.krhr.pages.review;
    return r.plots.plots[0].valToPos(tAbs - r.main.t0, 'x');
  }, t);
  const replayAt = async (t) => {
    await page.mouse.move(box.x + await xOf(t), box.y + box.height / 2);
    await sleep(400); // the links come from GET /api/kinematics/bodies
    return page.evaluate(() => {
      const r = window.krhr.pages.review;
      return {
        p: r.replay.platform.position.toArray(),
        links: r.replay.legs.every((l) => l.group.visible),
        text: document.querySelector('#page-review [data-ref="instant"]').textContent,
      };
    });
  };
  const positions = [];
  const span = motion.to - motion.from;
  const instants = [motion.from / 2, ...[0.15, 0.35, 0.55, 0.75, 0.95].map((f) => motion.from + f * span)];
  for (const t of instants) positions.push(await replayAt(t));
  const spread = Math.max(...positions.map((a) => Math.hypot(a.p[0] - positions[0].p[0], a.p[2] - positions[0].p[2])));
  check(new Set(positions.map((a) => a.text)).size > 3, 'the cursor instant follows the mouse', positions.map((a) => a.text).join(' | '));
  check(spread > 0.01, 'moving the cursor moves the 3D replay', `${(spread * 1000).toFixed(1)} mm between instants`);
  check(positions.every((a) => a.links), 'the replay draws every link of the recorded instant');

  // Click pins the instant into the URL; a review link opens that instant.
  await page.mouse.click(box.x + box.width * 0.6, box.y + box.height / 2);
  await waitFor(() => /#review\?session=\d+&t=/.test(page.url()), 'the instant in the URL');
  const link = page.url();
  const pinned = Number(new URL(link).hash.split('t=')[1]);
  check(link.includes(`session=${running.id}`), 'the URL names the session and the instant', new URL(link).hash);
  await shot(page, 'review');

  const { page: second } = await newPage();
  await second.goto(link);
  await waitFor(() => second.evaluate(() => window.krhr?.pages.review.pinnedT != null && window.krhr.pages.review.plots.pointCount > 0), 'the review link opened', { timeoutMs: 30000 });
  const opened = await second.evaluate(() => window.krhr.pages.review.pinnedT);
  check(Math.abs(opened - pinned) < 1e-3, 'a review link opens the same instant', `t = ${opened.toFixed(3)} s`);
  await second.context().close();

  // CSV of the visible range: a header row, then numbers.
  const [download] = await Promise.all([page.waitForEvent('download'), page.click('#page-review [data-ref="export"]')]);
  const file = await download.path();
  const lines = readFileSync(file, 'utf8').split(/\r?\n/).filter(Boolean);
  check(lines.length > 10, 'CSV export downloads a file', `${download.suggestedFilename()}, ${lines.length} lines`);
  check(/(^|,)"?t\b/.test(lines[0]) && /p_x/.test(lines[0]), 'the CSV starts with a header row', lines[0].slice(0, 100));
  check(lines[1].split(',').some((v) => Number.isFinite(Number(v)) && v !== ''), 'the CSV rows hold numbers');

  // MCAP of the visible range: the file opens and closes with the MCAP magic.
  const [mcap] = await Promise.all([page.waitForEvent('download'), page.click('#page-review [data-ref="exportMcap"]')]);
  const bytes = readFileSync(await mcap.path());
  const magic = Buffer.from([0x89, 0x4d, 0x43, 0x41, 0x50, 0x30, 0x0d, 0x0a]); // \x89MCAP0\r\n
  check(mcap.suggestedFilename().endsWith('.mcap') && bytes.length > 2 * magic.length &&
    bytes.subarray(0, 8).equals(magic) && bytes.subarray(-8).equals(magic),
  'MCAP export downloads an MCAP file', `${mcap.suggestedFilename()}, ${bytes.length} bytes`);

  const real = await realProblems(station, problems, note);
  check(real.length === 0, 'no console errors', real.join(' | '));
}
