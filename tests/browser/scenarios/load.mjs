// The page loads with no console errors, the header shows operator and mode, states keep
// arriving (their rate is a figure: on a loaded machine the scheduler decides it), the 3D
// canvas is not blank, and the token left the address bar.
import { check, note, sleep, waitFor } from '../lib/check.mjs';
import { openStation, realProblems } from '../lib/ui.mjs';

export async function run({ station, newPage, shot }) {
  const { page, problems } = await newPage();
  await openStation(page, station.url, { role: 'operator' });

  check(!page.url().includes('token='), 'the token is removed from the address bar', page.url());
  check(await page.evaluate(() => sessionStorage.getItem('krhr.token')) === station.token, 'the token is kept for the tab (sessionStorage)');
  const role = (await page.textContent('#hdr-role')).trim();
  check(role === 'operator', 'the header shows the operator role', role);
  await page.waitForFunction(() => document.querySelector('#hdr-mode').textContent.trim() === 'hold');
  check(true, 'the header shows the mode (hold)');
  check((await page.textContent('#hdr-connection')).includes('connected'), 'the header shows the connection');
  check(await page.isEnabled('#hdr-stop'), 'the STOP button is enabled for the operator');

  await sleep(2000); // past start-up (module loading, shader compilation): measure the steady state
  const n0 = await page.evaluate(() => window.krhr.connection.stateCount);
  const t0 = Date.now();
  await waitFor(async () => (await page.evaluate(() => window.krhr.connection.stateCount)) >= n0 + 250,
    '250 more states', { timeoutMs: 60000, intervalMs: 250 });
  const n1 = await page.evaluate(() => window.krhr.connection.stateCount);
  const rate = (n1 - n0) / ((Date.now() - t0) / 1000);
  check(true, 'states keep arriving', `${n1 - n0} states, ${rate.toFixed(1)} /s`);

  // The renderer keeps its drawing buffer, so the canvas can be read back here.
  const pixels = await page.evaluate(() => {
    const canvas = document.querySelector('#page-operate .viewport canvas');
    const w = canvas.width, h = canvas.height;
    const c2 = document.createElement('canvas');
    c2.width = w; c2.height = h;
    const ctx = c2.getContext('2d');
    ctx.drawImage(canvas, 0, 0);
    const data = ctx.getImageData(0, 0, w, h).data;
    const bg = [0xdf, 0xe5, 0xec];
    let differing = 0;
    const colours = new Set();
    for (let i = 0; i < data.length; i += 4 * 7) {
      const d = Math.abs(data[i] - bg[0]) + Math.abs(data[i + 1] - bg[1]) + Math.abs(data[i + 2] - bg[2]);
      if (d > 40) differing += 1;
      colours.add(`${data[i] >> 4},${data[i + 1] >> 4},${data[i + 2] >> 4}`);
    }
    return { w, h, fraction: differing / (data.length / (4 * 7)), colours: colours.size };
  });
  check(pixels.w > 200 && pixels.h > 200, 'the 3D canvas has a size', `${pixels.w} x ${pixels.h}`);
  check(pixels.fraction > 0.02 && pixels.colours > 12, 'the 3D canvas is not blank',
        `${(pixels.fraction * 100).toFixed(1)} % of pixels off the background, ${pixels.colours} colours`);
  await shot(page, 'operate');
  const real = await realProblems(station, problems, note);
  check(real.length === 0, 'no console errors', real.join(' | '));
}
