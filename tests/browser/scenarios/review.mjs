// Review: the session list shows the current (running) session, its plots draw points, moving the
// cursor moves the 3D replay, a click pins the instant into the URL, a review link opens the same
// instant exactly (readout and legend at the sample of that instant), a picked signal gets its own
// plot and stays in the link, and CSV export of a zoomed range with chosen columns downloads a
// file named after the session and the range, with a progress indication, and MCAP export an
// MCAP file (the magic at both ends; tests/ecosystem/ reads its contents).
import { readFileSync } from 'node:fs';
import { check, note, sleep, waitFor } from '../lib/check.mjs';
import { command, goTo, openStation, realProblems, stateOf, waitMode } from '../lib/ui.mjs';

// Pushes the simulated platform around for a while so that the session has motion in it.
async function makeMotion(page) {
  await command(page, 'set_mode', { mode: 'guide' });
  await waitMode(page, 'guide');
  const home = (await stateOf(page)).pose;
  for (const [dx, dz] of [[0.03, 0], [0.03, 0.02], [-0.02, 0.02], [0, 0]]) {
    await command(page, 'sim_hand', { spring_to: { p: [home.p[0] + dx, home.p[1], home.p[2] + dz], quat_wxyz: home.quat_wxyz } });
    await sleep(700);
  }
  await command(page, 'sim_hand', { release: true });
  await command(page, 'set_mode', { mode: 'hold' });
  await sleep(500);
}

export async function run({ station, newPage, shot }) {
  const { page, problems } = await newPage({ acceptDownloads: true });
  await openStation(page, station.url, { role: 'operator' });
  await makeMotion(page);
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

  // Hover two instants: the replay platform moves between them.
  const over = page.locator('#page-review .uplot .u-over').first();
  const box = await over.boundingBox();
  const replayAt = async (fx) => {
    const before = await page.evaluate(() => window.krhr.pages.review.linksKey ?? null);
    await page.mouse.move(box.x + box.width * fx, box.y + box.height / 2);
    // The links come from GET /api/sessions/{id}/bodies?t= (the review's store worker): wait
    // for the answer about this instant, not for a fixed time.
    await waitFor(() => page.evaluate((k) => {
      const r = window.krhr.pages.review;
      return !r.linksBusy && !r.pendingLinks && (r.linksKey ?? null) !== k;
    }, before), 'the links of the hovered instant', { timeoutMs: 20000, intervalMs: 50 });
    return page.evaluate(() => {
      const r = window.krhr.pages.review;
      return {
        p: r.replay.platform.position.toArray(),
        links: r.replay.legs.every((l) => l.group.visible),
        text: document.querySelector('#page-review [data-ref="instant"]').textContent,
      };
    });
  };
  // Instants before, during and after the guided motion (wherever it fell in the session: a
  // loaded machine may take long to start the browser).
  const fractions = await page.evaluate(() => {
    const { main } = window.krhr.pages.review;
    const u = window.krhr.pages.review.plots.plots[0];
    const guide = main.t.filter((_, i) => main.mode[i] === 'guide');
    const frac = (t) => (u.valToPos(t, 'x')) / u.over.clientWidth;
    const g0 = guide[0], g1 = guide[guide.length - 1];
    return [0.02, frac(g0 + 0.2 * (g1 - g0)), frac(g0 + 0.45 * (g1 - g0)), frac(g0 + 0.7 * (g1 - g0)), frac(g1), 0.98];
  });
  const positions = [];
  for (const fx of fractions) positions.push(await replayAt(fx));
  const spread = Math.max(...positions.map((a) => Math.hypot(a.p[0] - positions[0].p[0], a.p[2] - positions[0].p[2])));
  check(new Set(positions.map((a) => a.text)).size > 3, 'the cursor instant follows the mouse', positions.map((a) => a.text).join(' | '));
  check(spread > 0.01, 'moving the cursor moves the 3D replay', `${(spread * 1000).toFixed(1)} mm between instants`);
  check(positions.every((a) => a.links), 'the replay draws every link of the recorded instant');

  // A picked signal: any logged column, to a new plot; the choice is in the link.
  const plotsBefore = await page.locator('#page-review .uplot').count();
  await page.selectOption('#page-review [data-ref="signal"]', 'theta_dot_4');
  await page.selectOption('#page-review [data-ref="signalPlot"]', '@new');
  await page.click('#page-review [data-ref="addSignal"]');
  await waitFor(async () => (await page.locator('#page-review .uplot').count()) === plotsBefore + 1, 'a new plot for the signal', { timeoutMs: 15000 });
  const title = await page.textContent('#page-review .plot-title[data-plot="new1"]');
  check(/theta_dot_4/.test(title), 'a picked signal is plotted in a new plot', title);
  await waitFor(() => /sig=new1\.theta_dot_4/.test(decodeURIComponent(page.url())), 'the signal in the link');
  check(true, 'the picked signal is kept in the link');

  // Click pins the instant into the URL; a review link opens that instant.
  const over2 = page.locator('#page-review .uplot .u-over').first();
  const box2 = await over2.boundingBox();
  await page.mouse.click(box2.x + box2.width * 0.6, box2.y + box2.height / 2);
  await waitFor(() => /#review\?session=\d+&t=/.test(page.url()), 'the instant in the URL');
  const link = page.url();
  const pinned = Number(new URL(link).hash.split('t=')[1].split('&')[0]);
  check(link.includes(`session=${running.id}`), 'the URL names the session and the instant', new URL(link).hash);
  await shot(page, 'review');

  // A deep link at an instant of our choosing, between plotted points: it opens exactly there.
  const want = Math.round(pinned * 250) / 250 + 0.0011; // about 1 ms after a sample, not on one
  const deep = `${station.base}/#review?session=${running.id}&t=${want.toFixed(4)}&sig=new1.theta_dot_4`;
  const { page: second } = await newPage();
  await second.goto(deep);
  const opened = await waitFor(() => second.evaluate(() => {
    const r = window.krhr?.pages.review;
    if (!r?.pinnedRow || !r.plots.pointCount) return null;
    const u = r.plots.plots[0];
    return { pinned: r.pinnedT, row: r.pinnedRow.t - r.main.t0, legend: u.data[0][u.legend.idx],
             instant: document.querySelector('#page-review [data-ref="instant"]').textContent,
             plots: r.plots.drawn.map((d) => d.key) };
  }), 'the deep link opened', { timeoutMs: 30000 });
  check(Math.abs(opened.pinned - want) < 1e-9, 'a deep link pins its own instant', `t = ${opened.pinned}`);
  // The stored sample nearest to that instant, asked of the REST API directly.
  const t0 = await second.evaluate(() => window.krhr.pages.review.main.t0);
  const near = (await station.api('GET', `/api/sessions/${running.id}/samples?fields=p&max_points=100000&from=${t0 + want - 0.05}&to=${t0 + want + 0.05}`)).json.t
    .map((t) => t - t0).reduce((a, t) => (Math.abs(t - want) < Math.abs(a - want) ? t : a), Infinity);
  check(Math.abs(opened.row - near) < 1e-9, 'the readout is the stored sample nearest to that instant', `${opened.instant} for t = ${want.toFixed(4)}, nearest sample ${near.toFixed(4)}`);
  check(opened.instant.startsWith(`t ${opened.row.toFixed(3)} s`), 'the instant shown is that sample\'s time', opened.instant);
  check(Math.abs(opened.legend - opened.row) < 1e-9, 'the plot legends show that same sample', `legend at ${opened.legend}`);
  check(opened.plots.includes('new1'), 'the link brings the picked signal back', opened.plots.join(', '));
  await second.context().close();

  // Zoom by dragging, choose columns, export: the file is named after the session and the range.
  await page.mouse.move(box2.x + box2.width * 0.2, box2.y + box2.height / 2);
  await page.mouse.down();
  await page.mouse.move(box2.x + box2.width * 0.5, box2.y + box2.height / 2, { steps: 5 });
  await page.mouse.up();
  await waitFor(() => /from=.*&to=/.test(page.url()), 'the zoom in the link');
  await page.click('#page-review [data-ref="columnsBox"] summary');
  for (const g of ['q', 'theta', 'theta_dot', 'torque', 'gripper', 'beta', 'margins', 'timing']) {
    await page.uncheck(`#page-review [data-group="${g}"]`);
  }
  await page.click('#page-review [data-ref="columnsBox"] summary');
  const [download] = await Promise.all([page.waitForEvent('download', { timeout: 30000 }), page.click('#page-review [data-ref="export"]')]);
  const name = download.suggestedFilename();
  check(new RegExp(`^session-${running.id}_\\d+\\.\\d-\\d+\\.\\ds\\.csv$`).test(name), 'the CSV is named after the session and the range', name);
  const file = await download.path();
  const lines = readFileSync(file, 'utf8').split(/\r?\n/).filter(Boolean);
  check(lines.length > 10, 'CSV export downloads a file', `${lines.length} lines`);
  check(lines[0] === 't [s],p_x [m],p_y [m],p_z [m],mode,theta_dot_4 [rad/s]', 'the CSV holds the chosen columns (and the picked signal)', lines[0]);
  check(lines[1].split(',').some((v) => Number.isFinite(Number(v)) && v !== ''), 'the CSV rows hold numbers');
  const progress = await page.textContent('#page-review [data-ref="exportText"]');
  check(/rows/.test(progress) && progress.includes(name), 'the export shows its progress and what it wrote', progress.trim());

  // MCAP of the visible range: the file opens and closes with the MCAP magic.
  const [mcap] = await Promise.all([page.waitForEvent('download', { timeout: 30000 }), page.click('#page-review [data-ref="exportMcap"]')]);
  const bytes = readFileSync(await mcap.path());
  const magic = Buffer.from([0x89, 0x4d, 0x43, 0x41, 0x50, 0x30, 0x0d, 0x0a]); // \x89MCAP0\r\n
  check(mcap.suggestedFilename().endsWith('.mcap') && bytes.length > 2 * magic.length &&
    bytes.subarray(0, 8).equals(magic) && bytes.subarray(-8).equals(magic),
  'MCAP export downloads an MCAP file', `${mcap.suggestedFilename()}, ${bytes.length} bytes`);

  const real = await realProblems(station, problems, note);
  check(real.length === 0, 'no console errors', real.join(' | '));
}
