// Parameters that persist: a live value and a named set saved on Tune survive a restart of the
// station on the same database; after it the set is compared and loaded (its changes listed and
// confirmed first), one parameter is reset and then all. Review of the new, shorter session with
// the older one overlaid keeps the new session's time axis.
import { rmSync } from 'node:fs';
import { dirname } from 'node:path';
import { check, note, waitFor } from '../lib/check.mjs';
import { goTo, openStation, realProblems } from '../lib/ui.mjs';

const NAME = 'guide_damping_linear';
const SET = 'browser set';

const liveValue = async (station, name) => (await station.api('GET', '/api/params')).json.find((p) => p.name === name).value;

async function setField(page, name, value) {
  const field = page.locator(`tr[data-param="${name}"] input[type="number"]`);
  await field.fill(String(value));
  await field.press('Enter');
  await waitFor(async () => /applied/.test(await page.locator(`tr[data-param="${name}"] .outcome`).textContent()), `${name} applied`);
}

export async function run({ station, newPage, shot, restartStation }) {
  const { page, problems } = await newPage();
  await openStation(page, station.url, { role: 'operator' });
  await goTo(page, 'tune');
  const configured = await page.evaluate((n) => window.krhr.model.param(n).default, NAME);
  const defaultCell = (await page.textContent(`tr[data-param="${NAME}"] .c-default`)).replace(/\D*$/, '').trim();
  check(configured === 6 && defaultCell.endsWith('6'), 'Tune shows each parameter\'s default', `${NAME} default ${defaultCell}`);

  // A live change, then a set saved from the live values.
  await setField(page, NAME, 9.5);
  await page.fill('#page-tune [data-ref="setName"]', SET);
  await page.click('#page-tune [data-ref="saveSet"]');
  await waitFor(() => page.evaluate((s) => [...document.querySelectorAll('#page-tune [data-ref="setList"] option')].some((o) => o.value === s), SET), 'the set listed');
  check(true, `the parameter set "${SET}" is saved from the live values`);
  await setField(page, NAME, 7.5);

  // Restart the station on the same database and port, once this session is clearly the longer
  // of the two (for the overlay below).
  const { port, token, db } = station;
  await waitFor(() => page.evaluate(() => window.krhr.connection.latestState?.t > 15), 'a 15 s first session', { timeoutMs: 30000 });
  await station.stop({ keep: true });
  const again = await restartStation({ port, db, extraArgs: ['--token', token] });
  check(/live parameters from .*1 restored/s.test(again.output()), 'the restarted station says what it restored', again.output().match(/krhr: live parameters[^\n]*/)?.[0] ?? '');
  await waitFor(() => page.evaluate(() => window.krhr.connection.open && window.krhr.model.role === 'operator'), 'the page reconnected', { timeoutMs: 20000 });
  check(await liveValue(again, NAME) === 7.5, 'a live value survives the restart', `${NAME} = ${await liveValue(again, NAME)}`);
  await waitFor(async () => Number(await page.inputValue(`tr[data-param="${NAME}"] input[type="number"]`)) === 7.5, 'the field shows it');
  check(await page.locator(`tr[data-param="${NAME}"]`).evaluate((tr) => tr.classList.contains('changed')), 'the row is marked as changed from its default');

  // Review the new session with the older, longer one overlaid: the time axis stays the new one's.
  const sessions = (await again.api('GET', '/api/sessions')).json.sessions;
  const current = sessions.find((s) => s.running);
  const older = sessions.find((s) => !s.running);
  await goTo(page, 'review');
  await page.locator(`#page-review tr[data-id="${current.id}"]`).click();
  await waitFor(() => page.evaluate((id) => window.krhr.pages.review.sessionId === id && window.krhr.pages.review.plots.pointCount > 0, current.id), 'the new session open', { timeoutMs: 20000 });
  const own = await page.evaluate(() => window.krhr.pages.review.plots.range);
  await page.selectOption('#page-review [data-ref="compare"]', String(older.id));
  await waitFor(() => page.evaluate(() => Boolean(window.krhr.pages.review.compare)), 'the overlay', { timeoutMs: 20000 });
  const withCompare = await page.evaluate(() => window.krhr.pages.review.plots.range);
  check(older.duration_s > own.max && Math.abs(withCompare.max - own.max) < 1e-6, 'an overlaid longer session keeps the main session\'s time range',
        `main 0..${own.max.toFixed(1)} s, overlay ${older.duration_s.toFixed(1)} s long, axis 0..${withCompare.max.toFixed(1)} s`);

  await goTo(page, 'tune');

  // The set is still there: compared with the live values, then loaded after a confirmation.
  await page.click('#page-tune [data-ref="refreshSets"]');
  await waitFor(() => page.evaluate((s) => [...document.querySelectorAll('#page-tune [data-ref="setList"] option')].some((o) => o.value === s), SET), 'the set after the restart');
  await page.selectOption('#page-tune [data-ref="setList"]', SET);
  const compare = await page.textContent('#page-tune [data-ref="compare"]');
  check(compare.includes(NAME) && /1 of \d+ differ/.test(compare), 'the set is compared with the live values', compare.replace(/\s+/g, ' ').trim().slice(0, 100));
  await page.click('#page-tune [data-ref="loadSet"]');
  await page.waitForSelector('dialog[open]');
  const dialog = await page.textContent('dialog[open]');
  check(dialog.includes(NAME) && /1 parameter changes/.test(dialog) && /all or none/.test(dialog), 'loading lists its changes and asks first', dialog.replace(/\s+/g, ' ').trim().slice(0, 120));
  await shot(page, 'load-set');
  await page.click('dialog[open] [data-answer="yes"]');
  await waitFor(async () => (await liveValue(again, NAME)) === 9.5, 'the set applied');
  check(true, 'the loaded set is applied');
  await waitFor(async () => /applied/.test(await page.textContent('#page-tune [data-ref="status"]')), 'the status line');
  check(true, 'Tune\'s status line says it was applied', (await page.textContent('#page-tune [data-ref="status"]')).trim());

  // Reset one parameter, then all.
  await page.click(`tr[data-param="${NAME}"] [data-reset]`);
  await waitFor(async () => (await liveValue(again, NAME)) === configured, 'the reset of one parameter');
  check(true, 'the reset of one parameter returns it to its default', `${NAME} = ${configured}`);
  await setField(page, 'redundancy_damping', 0.2);
  await page.click('#page-tune [data-ref="resetAll"]');
  await page.waitForSelector('dialog[open]');
  await page.click('dialog[open] [data-answer="yes"]');
  await waitFor(async () => (await liveValue(again, 'redundancy_damping')) === 0.15, 'reset all');
  check(true, 'Reset all returns every parameter to its default');

  const real = (await realProblems(again, problems, note)).filter((p) => !/WebSocket connection to .* failed/.test(p));
  check(real.length === 0, 'no other console errors', real.join(' | '));
  rmSync(dirname(db), { recursive: true, force: true });
}
