// After a server restart the page says that the connection is lost, reconnects on its own,
// says so, and is the operator again with fresh states.
import { check, note, waitFor } from '../lib/check.mjs';
import { openStation, realProblems } from '../lib/ui.mjs';

export async function run({ station, newPage, shot, restartStation }) {
  const { page, problems } = await newPage();
  await openStation(page, station.url, { role: 'operator' });
  const { port, token } = station;
  await station.stop();
  await waitFor(() => page.isVisible('#banner-offline'), 'the offline banner');
  const banner = await page.textContent('#banner-offline');
  check(/lost|reconnecting/i.test(banner), 'the page says the connection is lost and that it reconnects', banner.trim().slice(0, 80));
  check((await page.textContent('#hdr-connection')).includes('offline'), 'the header shows offline');
  check(await page.isDisabled('#hdr-stop'), 'commands are disabled while offline');
  await shot(page, 'reconnecting');

  const again = await restartStation({ port, extraArgs: ['--token', token] });
  const seq0 = await page.evaluate(() => window.krhr.connection.stateCount);
  await waitFor(() => page.evaluate(() => window.krhr.connection.open && window.krhr.model.role === 'operator'), 'the reconnection', { timeoutMs: 30000 });
  await waitFor(async () => (await page.evaluate(() => window.krhr.connection.stateCount)) > seq0 + 20, 'states again');
  check(!(await page.isVisible('#banner-offline')), 'the banner goes away after the reconnection', `station ${again.base}`);
  check(await page.isEnabled('#hdr-stop'), 'the page is the operator again');
  // Failed connection attempts while the server was down log console errors; those are expected
  // (the WebSocket's, and a REST poll such as the store banner's /api/status every 3 s that
  // happened to fall into the down time).
  const real = (await realProblems(again, problems, note)).filter((p) => !/WebSocket connection to .* failed/.test(p)
    && !/ERR_CONNECTION_REFUSED/.test(p));
  check(real.length === 0, 'no other console errors', real.join(' | '));
}
