// Viewer (no token): every command control is disabled but STOP, the page says how to become the
// operator, and a command forced through the socket is refused with not_operator (STOP is not:
// anyone watching may stop the robot).
// Take-over: a second page with the token is a viewer until it takes control; the first one
// is told and becomes a viewer; when the second one leaves, the first one's banner says that
// nobody holds the lease any more.
import { check, note, sleep, waitFor } from '../lib/check.mjs';
import { command, goTo, openStation, realProblems, stateOf } from '../lib/ui.mjs';

export async function run({ station, newPage, shot }) {
  const { page, problems } = await newPage();
  await openStation(page, `${station.base}/`, { role: 'viewer' });
  check((await page.textContent('#hdr-role')).trim() === 'viewer', 'the header shows the viewer role');
  check(await page.isVisible('#banner-viewer'), 'a note says how to become the operator',
        (await page.textContent('#banner-viewer')).trim().slice(0, 80));
  check(!(await page.isVisible('#hdr-take')), 'no take-over button without a token');
  check(await page.isEnabled('#hdr-stop'), 'the STOP button is enabled: viewers may stop');
  for (const name of ['operate', 'teach', 'tune']) {
    await goTo(page, name);
    const { total, enabled } = await page.evaluate((n) => {
      const controls = [...document.querySelectorAll(`#page-${n} fieldset.needs-operator :is(button, input, select, textarea)`)];
      return { total: controls.length, enabled: controls.filter((c) => !c.matches(':disabled')).map((c) => c.textContent || c.ariaLabel || c.type) };
    }, name);
    check(total > 0 && enabled.length === 0, `every command control on ${name} is disabled`, `${total} controls${enabled.length ? `, enabled: ${enabled.join(', ')}` : ''}`);
  }
  await goTo(page, 'operate');
  await shot(page, 'viewer');
  const guide = await command(page, 'set_mode', { mode: 'guide' });
  check(!guide.ok && guide.code === 'not_operator', 'a forced set_mode is refused with not_operator', guide.message);
  const take = await command(page, 'take_control');
  check(!take.ok && take.code === 'not_operator', 'take_control without a token is refused');
  await sleep(300);
  check((await stateOf(page)).mode === 'hold', 'the robot stayed in hold');
  const stop = await command(page, 'estop');
  check(stop.ok, 'a viewer\'s estop is accepted');
  await waitFor(async () => (await stateOf(page)).mode === 'fault', 'the viewer\'s stop');
  const reset = await command(page, 'reset_fault');
  check(!reset.ok && reset.code === 'not_operator', 'a viewer cannot reset the fault');
  const put = await station.api('PUT', '/api/params/guide_damping_linear', { body: { value: 7 } });
  check(put.status === 401, 'REST parameter change without the token is refused', `HTTP ${put.status}`);

  const first = await newPage();
  await openStation(first.page, station.url, { role: 'operator' });
  const cleared = await command(first.page, 'reset_fault');
  check(cleared.ok, 'the operator resets the viewer\'s stop');
  await waitFor(async () => (await stateOf(first.page)).mode === 'hold', 'hold after the reset', { timeoutMs: 20000 });
  const second = await newPage();
  await openStation(second.page, station.url, { role: 'viewer' });
  check(await second.page.isVisible('#hdr-take'), 'a second client with the token is a viewer with a take-over button');
  check(await second.page.isDisabled('#page-operate [data-mode="guide"]'), 'its controls are disabled until it takes over');
  await second.page.click('#hdr-take');
  await waitFor(() => second.page.evaluate(() => window.krhr.model.role === 'operator'), 'the take-over');
  check(await second.page.isEnabled('#page-operate [data-mode="guide"]'), 'after take_control its controls are enabled');
  await waitFor(() => first.page.evaluate(() => window.krhr.model.role === 'viewer'), 'the first client told');
  check(await first.page.isDisabled('#page-operate [data-mode="guide"]'), 'the previous operator becomes a viewer, its controls disabled');
  await shot(first.page, 'viewer-taken-over');
  const refused = await command(first.page, 'set_mode', { mode: 'guide' });
  check(!refused.ok && refused.code === 'not_operator', 'the previous operator\'s commands are refused');
  check(/Another client is the operator/.test(await first.page.textContent('#banner-viewer')), 'its banner says another client is the operator');
  await second.context.close();
  await waitFor(async () => /Nobody is the operator/.test(await first.page.textContent('#banner-viewer')), 'the banner after the take-over ended');
  check(await first.page.isVisible('#banner-viewer [data-take]'), 'when the new operator leaves, the former one is told the lease is free, with Take control');

  const real = await realProblems(station, [...problems, ...first.problems, ...second.problems], note);
  check(real.length === 0, 'no console errors', real.join(' | '));
}
