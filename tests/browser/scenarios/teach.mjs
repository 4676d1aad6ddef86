// Teach flow: guide the simulated robot by dragging the platform in the 3D view, record three
// waypoints (button and keyboard shortcut), see them with their orientation, delete and move one
// and undo both, be asked before New discards unsaved edits, be offered Move to start by Play,
// move to the start hold-to-run, play them: the mode goes to playback and back to hold; leaving
// the page with unsaved edits asks; the saved program survives a page reload.
import { check, note, sleep, waitFor } from '../lib/check.mjs';
import { goTo, openStation, realProblems, stateOf, waitMode } from '../lib/ui.mjs';

const PROGRAM = 'browser-teach';
const dist = (a, b) => Math.hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);

// Drags the platform by (dx, dy) pixels in the Teach view, then lets go.
async function dragPlatform(page, dx, dy) {
  const s = await stateOf(page);
  const at = await page.evaluate((p) => window.krhr.pages.teach.view.screenPointOf(p), s.pose.p);
  await page.mouse.move(at.x, at.y);
  await page.mouse.down();
  // At an operator's pace (about 0.1 m/s): a hand that yanks the platform across 12 cm in half
  // a second can carry it into a singularity margin's stop level (seen in the sanitizer build,
  // whose slower cycles make the same drag faster in simulated time), and the robot then
  // rightly faults.
  const steps = Math.max(10, Math.ceil(Math.hypot(dx, dy) / 5));
  for (let k = 1; k <= steps; k++) {
    await page.mouse.move(at.x + (dx * k) / steps, at.y + (dy * k) / steps);
    await sleep(60);
  }
  await sleep(1200); // the spring pulls the platform to the target
  await page.mouse.up();
  await sleep(400);
  return (await stateOf(page)).pose.p;
}

const waypointRows = (page) => page.locator('#page-teach tr[data-index]').count();

export async function run({ station, newPage, shot }) {
  const { page, problems } = await newPage();
  await openStation(page, station.url, { role: 'operator' });
  await goTo(page, 'teach');

  await page.click('#page-teach [data-mode="guide"]');
  await waitMode(page, 'guide');
  check(true, 'guide mode from the Teach page');

  const home = (await stateOf(page)).pose.p;
  const p1 = await dragPlatform(page, 90, 0);
  check(dist(p1, home) > 0.01, 'dragging the platform in 3D moves the simulated robot', `${(dist(p1, home) * 1000).toFixed(1)} mm`);

  const recorded = await page.evaluate(() => window.krhr.connection.send('record_waypoint', {}).then(
    (a) => ({ ok: true, a }), (e) => ({ ok: false, code: e.code, message: e.message })));
  check(recorded.ok, 'record_waypoint acknowledged', recorded.message ?? `index ${recorded.a?.index}`);
  await waitFor(async () => (await waypointRows(page)) === 1, 'one waypoint listed');

  const p2 = await dragPlatform(page, 0, -80);
  await page.click('#page-teach [data-ref="record"]');
  await waitFor(async () => (await waypointRows(page)) === 2, 'two waypoints listed');
  check(true, 'the Record button adds a waypoint');
  const p3 = await dragPlatform(page, -110, 40);
  // A key press on a loaded machine can come while the page is busy elsewhere: when no third
  // row shows within 10 s the test notes what the page said (a refusal shows as a toast) and
  // presses W again, as an operator would, at most three times.
  let third = false;
  for (let press = 1; press <= 3 && !third; ++press) {
    await page.locator('#page-teach .viewport canvas').focus().catch(() => {});
    await page.keyboard.press('w');
    third = await waitFor(async () => (await waypointRows(page)) >= 3, 'three waypoints listed', { timeoutMs: 10000 })
      .then(() => true, () => false);
    if (!third) {
      const s = await stateOf(page);
      note(`W press ${press}: ${await waypointRows(page)} rows, mode ${s.mode}${s.fault ? ` ${JSON.stringify(s.fault)}` : ''}, operator ${await page.evaluate(() => window.krhr.model.isOperator)}, toasts "${(await page.textContent('#toasts')).trim().slice(-160)}"`);
    }
  }
  check(third, 'the W shortcut adds a waypoint');
  // Should an earlier press have been answered after all, the extra waypoint is taken back.
  for (let rows = await waypointRows(page); rows > 3; rows = await waypointRows(page)) {
    note(`${rows} waypoints after the W presses: undoing one`);
    await page.evaluate(() => window.krhr.connection.send('undo', {}));
    await waitFor(async () => (await waypointRows(page)) < rows, 'one waypoint fewer');
  }
  check(dist(p2, p1) > 0.005 && dist(p3, p2) > 0.005, 'the three waypoints differ',
        [p1, p2, p3].map((p) => p.map((v) => (v * 1000).toFixed(0)).join('/')).join(' ; '));
  const program = await page.evaluate(() => window.krhr.model.program);
  check(program?.waypoints?.length === 3, 'the server\'s program holds three waypoints');

  // The table shows the orientation and the gripper of every waypoint.
  const head = await page.textContent('#page-teach .wp-table thead');
  check(['roll', 'pitch', 'yaw', 'grip'].every((w) => head.includes(w)), 'the waypoint table shows roll, pitch, yaw and the gripper', head.replace(/\s+/g, ' ').trim());
  const cells = await page.locator('#page-teach tr[data-index="0"] td').allTextContents();
  check(cells[0].trim() === '1' && cells.slice(4, 7).every((c) => Number.isFinite(Number(c))), 'waypoints are numbered from 1, angles in degrees', cells.slice(0, 8).join(' | '));

  // Delete waypoint 2 and move waypoint 3 up: Undo takes each back exactly.
  const taught = JSON.stringify(program.waypoints);
  const wpsNow = () => page.evaluate(() => JSON.stringify(window.krhr.model.program.waypoints));
  await page.click('#page-teach tr[data-index="1"] [data-act="del"]');
  await waitFor(async () => (await waypointRows(page)) === 2, 'two waypoints after the delete');
  const toastText = await page.textContent('#toasts');
  check(/Waypoint 2 deleted/.test(toastText), 'the delete names the waypoint from 1', toastText.trim().slice(0, 80));
  await page.click('#page-teach [data-ref="undo"]');
  await waitFor(async () => (await wpsNow()) === taught, 'the deleted waypoint back');
  check(true, 'Undo brings a deleted waypoint back, unchanged');
  await page.click('#page-teach tr[data-index="2"] [data-act="up"]');
  await waitFor(async () => (await wpsNow()) !== taught, 'the moved waypoint');
  check(/Undo move waypoint 3 to 2/.test(await page.textContent('#page-teach [data-ref="undo"]')), 'the Undo button says what it takes back');
  await page.keyboard.press('Control+z');
  await waitFor(async () => (await wpsNow()) === taught, 'the order back');
  check(true, 'Undo (Ctrl+Z) takes a move back');

  // New with unsaved edits asks first; Cancel keeps them.
  await page.click('#page-teach [data-ref="newProg"]');
  await page.waitForSelector('dialog[open]');
  check(/Unsaved changes/.test(await page.textContent('dialog[open]')), 'New with unsaved edits asks first');
  await shot(page, 'teach-unsaved');
  await page.click('dialog[open] [data-choice="0"]'); // Cancel
  await sleep(300);
  check(await waypointRows(page) === 3, 'Cancel keeps the unsaved program');

  await page.click('#page-teach [data-mode="hold"]');
  await waitMode(page, 'hold');

  // Play away from the start offers Move to start instead of failing.
  await page.click('#page-teach [data-ref="play"]');
  await waitFor(() => page.evaluate(() => document.querySelector('#page-teach [data-ref="toStartBox"]').classList.contains('offer')), 'the Move to start offer');
  check(/from waypoint 1/.test(await page.textContent('#page-teach [data-ref="toStartNote"]')), 'Play away from the start offers Move to start',
        (await page.textContent('#page-teach [data-ref="toStartNote"]')).trim());

  // Move to start: hold the button until the robot is at waypoint 1. It is hold-to-run: a stall
  // of the page beyond the station's 300 ms deadman stops the robot short of the start, as it
  // must (seen on a loaded machine: the robot back in hold 60 mm short, the button still
  // pressed); then the test does what an operator does, lets go and holds it again.
  const start = program.waypoints[0].p;
  const toStart = page.locator('#page-teach [data-ref="toStart"]');
  let arrived = false;
  for (let attempt = 1; attempt <= 5 && !arrived; ++attempt) {
    // The page enables the button on a later frame (the robot resting, the program known); a
    // press on a disabled button does nothing, which a busy machine made the test do.
    await waitFor(() => toStart.isEnabled(), 'Move to start enabled', { timeoutMs: 30000 });
    const box = await toStart.boundingBox();
    await page.mouse.move(box.x + box.width / 2, box.y + box.height / 2);
    await page.mouse.down();
    const pressedAt = Date.now();
    let outcome;
    try {
      outcome = await waitFor(async () => {
        const s = await stateOf(page);
        if (dist(s.pose.p, start) < 0.002 && ['idle', 'finished'].includes(s.playback?.state ?? 'idle')) return 'arrived';
        if (Date.now() - pressedAt > 2000 && s.mode === 'hold') return `stopped ${(dist(s.pose.p, start) * 1000).toFixed(1)} mm short`;
        return false;
      }, 'the robot at the first waypoint', { timeoutMs: 60000, intervalMs: 50 });
    } finally {
      await page.mouse.up();
    }
    arrived = outcome === 'arrived';
    if (!arrived) note(`move to start, press ${attempt}: ${outcome}; holding it again`);
  }
  check(arrived, 'move to start (hold-to-run) brings the robot to waypoint 1');
  await waitMode(page, 'hold');

  // Play: sample the mode often enough to see playback, then hold again.
  await page.evaluate(() => {
    window.__modes = [];
    window.__modeTimer = setInterval(() => {
      const m = window.krhr.connection.latestState?.mode;
      if (m && window.__modes[window.__modes.length - 1] !== m) window.__modes.push(m);
    }, 10);
  });
  await page.click('#page-teach [data-ref="play"]');
  await waitFor(() => page.evaluate(() => window.__modes.includes('playback')), 'mode playback', { timeoutMs: 30000 });
  check(true, 'Play: the mode goes to playback');
  await shot(page, 'teach-playback');
  await waitFor(() => page.evaluate(() => {
    const m = window.__modes;
    return m.lastIndexOf('hold') > m.indexOf('playback') && m.indexOf('playback') >= 0;
  }), 'mode back to hold', { timeoutMs: 90000, intervalMs: 200 });
  const modes = await page.evaluate(() => { clearInterval(window.__modeTimer); return window.__modes; });
  check(!modes.includes('fault'), 'the playback ends in hold, without a fault', modes.join(' -> '));
  const end = (await stateOf(page)).pose.p;
  check(dist(end, program.waypoints[2].p) < 0.003, 'the robot ends at the last waypoint', `${(dist(end, program.waypoints[2].p) * 1000).toFixed(2)} mm`);

  // Save, reload: the program is still there.
  await page.fill('#page-teach [data-ref="name"]', PROGRAM);
  await page.click('#page-teach [data-ref="save"]');
  await waitFor(() => page.evaluate((n) => window.krhr.model.program?.name === n && window.krhr.model.program.saved, PROGRAM), 'program saved');
  check(true, `program "${PROGRAM}" saved`);
  await shot(page, 'teach');

  // Leaving the page with unsaved edits asks (the browser's own prompt); then undo the edit.
  await page.fill('#page-teach tr[data-index="0"] input[data-dwell]', '0.5');
  await page.press('#page-teach tr[data-index="0"] input[data-dwell]', 'Tab');
  await waitFor(() => page.evaluate(() => window.krhr.model.program?.saved === false), 'an unsaved edit');
  const prompted = new Promise((resolve) => page.once('dialog', (d) => { resolve(d.type()); d.dismiss().catch(() => {}); }));
  await page.close({ runBeforeUnload: true });
  const kind = await Promise.race([prompted, sleep(10000).then(() => 'none')]);
  check(kind === 'beforeunload', 'leaving the page with unsaved edits asks first', kind);
  check(!page.isClosed(), 'dismissing the prompt keeps the page');
  await page.click('#page-teach [data-ref="undo"]');
  await waitFor(() => page.evaluate(() => window.krhr.model.program?.saved === true), 'the edit undone: saved again');
  await page.reload();
  await openStation(page, page.url(), { role: 'operator' });
  await goTo(page, 'teach');
  await waitFor(async () => (await waypointRows(page)) === 3, 'three waypoints after the reload');
  check(true, 'the program survives a page reload (three waypoints listed)');
  const programs = await station.api('GET', '/api/programs');
  const list = Array.isArray(programs.json) ? programs.json : programs.json?.programs ?? [];
  check(list.some((p) => p.name === PROGRAM), 'GET /api/programs lists the saved program');
  const real = await realProblems(station, problems, note);
  check(real.length === 0, 'no console errors', real.join(' | '));
}
