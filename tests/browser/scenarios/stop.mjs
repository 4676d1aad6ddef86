// STOP above everything: with a confirmation dialog open, the STOP button (on top of the
// dialog's backdrop), Esc and the space bar all reach estop and cancel the dialog; a viewer can
// stop too, and the session log says who stopped. A push shows its force in the 3D view, and a
// margin fault names the margin and its value in the banner and in the stored events.
import { check, note, sleep, waitFor } from '../lib/check.mjs';
import { command, goTo, openStation, realProblems, stateOf, waitMode } from '../lib/ui.mjs';

async function resetFault(page) {
  const r = await command(page, 'reset_fault');
  if (!r.ok) throw new Error(`reset_fault refused: ${r.message}`);
  await waitMode(page, 'hold', 20000);
}

async function storedEvents(station) {
  const sessions = (await station.api('GET', '/api/sessions')).json.sessions;
  const running = sessions.find((s) => s.running);
  return (await station.api('GET', `/api/sessions/${running.id}/events`)).json.events;
}

export async function run({ station, newPage, shot }) {
  const { page, problems } = await newPage();
  await openStation(page, station.url, { role: 'operator' });
  await goTo(page, 'operate');

  // 1. The Disable confirmation is open: STOP is still on top and stops.
  await page.click('#page-operate [data-mode="disabled"]');
  await page.waitForSelector('dialog[open]');
  const onTop = await page.evaluate(() => {
    const b = document.querySelector('#hdr-stop').getBoundingClientRect();
    return document.elementFromPoint(b.left + b.width / 2, b.top + b.height / 2)?.id;
  });
  check(onTop === 'hdr-stop', 'with a dialog open, nothing covers the STOP button', `element at its centre: ${onTop}`);
  await shot(page, 'dialog-open');
  await page.click('#hdr-stop');
  await waitMode(page, 'fault');
  check(await page.locator('dialog[open]').count() === 0, 'STOP (button) with the Disable dialog open: estop, and the dialog is cancelled');
  check((await stateOf(page)).fault?.code === 1, 'the fault is the STOP (code 1), not a disable');
  await resetFault(page);

  // 2. A safety confirmation on Tune is open: Esc stops.
  await goTo(page, 'tune');
  const before = (await station.api('GET', '/api/params')).json.find((p) => p.name === 'hold_damping').value;
  const field = page.locator('tr[data-param="hold_damping"] input[type="number"]');
  await field.fill(String(before === 0.3 ? 0.35 : 0.3));
  await field.press('Enter');
  await page.waitForSelector('dialog[open]');
  await page.keyboard.press('Escape');
  await waitMode(page, 'fault');
  check(await page.locator('dialog[open]').count() === 0, 'Esc with the Tune confirmation open: estop, and the dialog is cancelled');
  const after = (await station.api('GET', '/api/params')).json.find((p) => p.name === 'hold_damping').value;
  check(after === before, 'the cancelled change was not applied', `${before} -> ${after}`);
  await resetFault(page);

  // 3. The space bar stops, also with the focus on a button, which it does not press.
  await goTo(page, 'operate');
  await page.focus('#page-operate [data-mode="guide"]');
  await page.keyboard.press(' ');
  await waitMode(page, 'fault');
  check(true, 'the space bar with the focus on the Guide button: estop, not guide');
  await resetFault(page);

  // 4. A viewer may stop; the log says who stopped.
  const viewer = await newPage();
  await openStation(viewer.page, `${station.base}/`, { role: 'viewer' });
  check(await viewer.page.isEnabled('#hdr-stop'), 'a viewer\'s STOP button is enabled');
  await viewer.page.click('#hdr-stop');
  await waitMode(page, 'fault');
  check(true, 'STOP by a viewer stops the robot');
  const reset = await command(viewer.page, 'reset_fault');
  check(!reset.ok && reset.code === 'not_operator', 'a viewer cannot reset the fault', reset.message);
  await resetFault(page);
  const stops = await waitFor(async () => {
    const faults = (await storedEvents(station)).filter((e) => e.kind === 'fault' && e.code === 1);
    return faults.length >= 4 ? faults : null;
  }, 'four STOP faults in the session log', { timeoutMs: 10000 });
  check(stops.slice(0, 3).every((e) => e.role === 'operator'), 'an operator STOP is logged with role operator', stops.map((e) => e.role).join(', '));
  check(stops[3].role === 'viewer' && /by a viewer/.test(stops[3].text), 'a viewer STOP is logged with role viewer', stops[3].text);

  // 5. A drag (in guide: the platform follows) shows the hand's force as an arrow with its value.
  await command(page, 'set_mode', { mode: 'guide' });
  await waitMode(page, 'guide');
  // Keep the hand moving, to and fro: in guide the platform follows the hand, so its spring is
  // stretched (and the arrow shown) only while the drag goes on. The label is read beside the
  // force of the state the page drew last (software rendering on a loaded machine lags the
  // telemetry). A grab that did not take (the page drew the platform elsewhere than the state
  // said, on a machine that stalls) is let go and taken again where the platform is now. How far
  // the spring stretches depends on how fast the page moves the hand (a guided platform follows
  // well): 0.5 N is a force, well above the label's rounding.
  const readForce = () => page.evaluate(() => {
    const label = document.querySelector('#page-operate .view-label.force');
    const f = window.krhr.pages.operate.latest?.sim_hand?.force ?? [0, 0, 0];
    const n = Math.hypot(...f);
    return label && !label.hidden && n > 0.5 && /^\d+\.\d N$/.test(label.textContent) ? { text: label.textContent, n } : null;
  });
  let force = null;
  const until = Date.now() + 60000;
  for (let grab = 1; !force && Date.now() < until; grab++) {
    const s = await stateOf(page);
    const at = await page.evaluate((p) => window.krhr.pages.operate.view.screenPointOf(p), s.pose.p);
    await page.mouse.move(at.x, at.y);
    await page.mouse.down();
    const held = Date.now() + 15000;
    for (let k = 1; !force && Date.now() < Math.min(held, until); k++) {
      await page.mouse.move(at.x + 150 * Math.sin(0.5 * k), at.y + 30 * Math.sin(0.3 * k));
      await sleep(40);
      force = await readForce();
    }
    if (!force) {
      const seen = await page.evaluate(() => {
        const label = document.querySelector('#page-operate .view-label.force');
        const hand = window.krhr.pages.operate.latest?.sim_hand;
        return `hand active ${hand?.active ?? false}, force ${Math.hypot(...(hand?.force ?? [0, 0, 0])).toFixed(2)} N, label ${label ? (label.hidden ? 'hidden' : JSON.stringify(label.textContent)) : 'missing'}`;
      });
      note(`grab ${grab}: no force label within 15 s (${seen}); grabbing again`);
      await page.mouse.up();
      await sleep(500);
    }
  }
  check(force !== null, 'while dragging, the force label is shown');
  const cap = await page.evaluate(() => window.krhr.model.hello.sim?.hand_max_force_N ?? 30);
  check(Math.abs(Number.parseFloat(force.text) - force.n) < 0.051 && force.n <= cap + 1e-6,
    'while dragging, the 3D view shows the applied force in newtons', `${force.text} (state ${force.n.toFixed(1)} N, cap ${cap} N)`);
  await shot(page, 'drag-force');
  await page.mouse.up();
  await waitFor(() => page.evaluate(() => document.querySelector('#page-operate .view-label.force').hidden), 'the arrow gone after the release');
  check(true, 'the arrow goes when the hand lets go');

  // 6. A margin fault says which margin and its value.
  await command(page, 'set_param', { name: 'margin_warn', value: 0.56 });
  await command(page, 'set_param', { name: 'margin_stop', value: 0.55 });
  const home = (await stateOf(page)).pose;
  await command(page, 'sim_hand', { spring_to: { p: [home.p[0], home.p[1], home.p[2] - 0.25], quat_wxyz: home.quat_wxyz } });
  await waitMode(page, 'fault', 30000);
  await command(page, 'sim_hand', { release: true });
  const banner = await waitFor(async () => {
    const text = await page.textContent('#banner-fault');
    return /margin/.test(text) ? text : null;
  }, 'the fault banner');
  // The stop level is margin_stop, or lower where the robot already stood below it (it may
  // then only climb out: the level follows 0.02 under the margin).
  const said = banner.match(/(leg \d margin (I1|I2|I3|II)|platform margin) (\d\.\d{3}), stop level (\d\.\d{3})/);
  check(/Fault 12/.test(banner) && said && Number(said[3]) <= Number(said[4]) && Number(said[4]) <= 0.55,
    'the fault banner names the margin, its value and the stop level', banner.trim().slice(0, 160));
  await shot(page, 'margin-fault');
  const stored = await waitFor(async () => (await storedEvents(station)).find((e) => e.kind === 'fault' && e.code === 12), 'the stored fault');
  check(/^(leg[123]_(I1|I2|I3|II)|platform_inv_cond)$/.test(stored.name) && stored.new_value < stored.old_value,
    'the stored fault event names the margin (its column) with its value and the stop level', `${stored.name} ${stored.new_value} < ${stored.old_value}`);
  check(stored.role === 'system', 'a supervisor fault is logged with role system');
  // No reset at the end: the hand's push (towards 0.25 m below home) carries the platform far
  // down during the damped stop, out of the workspace box, where hold would fault again.

  const real = await realProblems(station, [...problems, ...viewer.problems], note);
  check(real.length === 0, 'no console errors', real.join(' | '));
}
