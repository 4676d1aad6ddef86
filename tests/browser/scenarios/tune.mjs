// Tune: a damping change is acknowledged, shows up in /api/params and in the events (the live
// event stream and, where the review API exists, the session's stored events); an out-of-range
// value is refused with the server's reason; a safety-relevant one asks for confirmation.
import { check, note, waitFor } from '../lib/check.mjs';
import { goTo, openStation, realProblems } from '../lib/ui.mjs';

const DAMPING = 'guide_damping_linear';
const SAFETY = 'hold_damping';

const paramValue = async (station, name) => {
  const r = await station.api('GET', '/api/params');
  return r.json.find((p) => p.name === name)?.value;
};

async function setField(page, name, value) {
  const field = page.locator(`tr[data-param="${name}"] input[type="number"]`);
  await field.fill(String(value));
  await field.press('Enter');
}

const outcome = (page, name) => page.locator(`tr[data-param="${name}"] .outcome`).textContent();

export async function run({ station, newPage, shot }) {
  const { page, problems } = await newPage();
  await openStation(page, station.url, { role: 'operator' });
  await goTo(page, 'tune');

  const rows = await page.locator('tr[data-param]').count();
  const fromHello = await page.evaluate(() => window.krhr.model.hello.params.length);
  check(rows === fromHello && rows > 10, 'every parameter from hello is listed', `${rows} rows`);
  const unitAndRange = await page.locator(`tr[data-param="${DAMPING}"]`).textContent();
  check(/N s\/m/.test(unitAndRange) && /0 … 60/.test(unitAndRange), 'a row shows unit and range', unitAndRange.replace(/\s+/g, ' ').trim().slice(0, 90));

  // A plain change: acknowledged, in /api/params, in the event stream and the change log.
  const before = await paramValue(station, DAMPING);
  const value = before === 9.5 ? 8.5 : 9.5;
  await setField(page, DAMPING, value);
  await waitFor(async () => /applied/.test(await outcome(page, DAMPING)), 'the ack shown in the row');
  check(true, `${DAMPING} ${before} -> ${value} acknowledged`, await outcome(page, DAMPING));
  check(await paramValue(station, DAMPING) === value, 'the new value is in /api/params');
  const event = await waitFor(() => page.evaluate(([n, v]) => window.krhr.model.events.find((e) =>
    e.kind === 'param_change' && e.name === n && e.new === v), [DAMPING, value]), 'the param_change event');
  check(event.old === before, 'the event carries old and new values', `${event.old} -> ${event.new}`);
  const logged = await page.locator('[data-ref="log"]').textContent();
  check(logged.includes(DAMPING), 'the change log on the page lists it');

  const sessions = await station.api('GET', '/api/sessions');
  if (sessions.status === 404) {
    note('GET /api/sessions not there yet: the stored events are not checked');
  } else {
    const current = sessions.json.sessions.find((s) => s.running) ?? sessions.json.sessions[0];
    const stored = await waitFor(async () => {
      const r = await station.api('GET', `/api/sessions/${current.id}/events`);
      return r.json?.events?.find((e) => e.kind === 'param_change' && e.name === DAMPING);
    }, 'the stored param_change event', { timeoutMs: 30000 });
    check(Math.abs(stored.new_value - value) < 1e-12, 'the change is in the session events', `session ${current.id}`);
  }

  // Out of range: refused with the server's reason, nothing changed, the field shows the value in force.
  await setField(page, DAMPING, 1000);
  await waitFor(async () => /refused/.test(await outcome(page, DAMPING)), 'the refusal shown in the row');
  const refusal = await outcome(page, DAMPING);
  check(/must be in/.test(refusal), 'the refusal shows the server\'s reason', refusal);
  check(await paramValue(station, DAMPING) === value, 'a refused value changes nothing');
  check(Number(await page.inputValue(`tr[data-param="${DAMPING}"] input[type="number"]`)) === value, 'the field returns to the value in force');

  // Safety-relevant: a confirmation; cancel keeps the value, confirm applies it.
  const safetyBefore = await paramValue(station, SAFETY);
  const safetyNew = safetyBefore === 0.3 ? 0.35 : 0.3;
  await setField(page, SAFETY, safetyNew);
  await page.waitForSelector('dialog[open]');
  check(/safety-relevant/.test(await page.textContent('dialog[open]')), 'a safety-relevant change asks for confirmation');
  await shot(page, 'tune-confirm');
  await page.click('dialog[open] [data-answer="no"]');
  await waitFor(async () => /not changed/.test(await outcome(page, SAFETY)), 'cancelled');
  check(await paramValue(station, SAFETY) === safetyBefore, 'cancel leaves it unchanged');
  await setField(page, SAFETY, safetyNew);
  await page.click('dialog[open] [data-answer="yes"]');
  await waitFor(async () => /applied/.test(await outcome(page, SAFETY)), 'applied after confirmation');
  check(await paramValue(station, SAFETY) === safetyNew, 'confirm applies it', `${safetyBefore} -> ${safetyNew}`);

  await shot(page, 'tune');
  const real = await realProblems(station, problems, note);
  check(real.length === 0, 'no console errors', real.join(' | '));
}
