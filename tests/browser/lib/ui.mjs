// Page-level steps shared by the scenarios.
import { waitFor } from './check.mjs';

// Opens the station page and waits until the hello arrived and states flow.
export async function openStation(page, url, { role = null } = {}) {
  await page.goto(url);
  await waitFor(() => page.evaluate(() => Boolean(window.krhr?.model.hello && window.krhr.connection.latestState)),
    'hello and a first state');
  if (role) await waitFor(() => page.evaluate((r) => window.krhr.model.role === r, role), `role ${role}`);
}

export async function goTo(page, name) {
  await page.evaluate((n) => { location.hash = n; }, name);
  await waitFor(() => page.evaluate((n) => document.querySelector(`#page-${n}`)?.classList.contains('active'), name), `page ${name}`);
}

export const stateOf = (page) => page.evaluate(() => window.krhr.connection.latestState);

// Sends a command through the page's own connection; resolves {ok, ack} or {ok:false, code, message}.
export const command = (page, name, args = {}) => page.evaluate(([n, a]) =>
  window.krhr.connection.send(n, a).then((ack) => ({ ok: true, ack }),
    (e) => ({ ok: false, code: e.code, field: e.field, message: e.message })), [name, args]);

export async function waitMode(page, mode, timeoutMs = 30000) {
  await waitFor(async () => (await stateOf(page))?.mode === mode, `mode ${mode}`, { timeoutMs });
}

// Console problems, less the 404s of REST routes this station does not have yet (other issues
// add them): those are listed as notes instead, so that each scenario fails only for its own part.
export async function realProblems(station, problems, note) {
  const missing = [];
  for (const route of ['/api/programs', '/api/sessions']) {
    const r = await station.api('GET', route);
    if (r.status === 404 && /no API route/.test(r.text)) missing.push(route);
  }
  return problems.filter((p) => {
    const m = /404.*\[https?:\/\/[^/]+(\/api\/[^?\] ]*)/.exec(p);
    if (m && missing.some((route) => m[1].startsWith(route))) {
      note(`ignored: ${p} (the station has no ${m[1]} route yet)`);
      return false;
    }
    return true;
  });
}
