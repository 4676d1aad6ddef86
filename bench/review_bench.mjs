// The review of a long session, end to end: a made-up session of --minutes (default 60) at
// 250 Hz in a fresh database (krhr_make_session), the station on it, Debian's chromium with the
// Review page. Prints how long opening the session takes (click -> facts, plots and the 3D view
// at the cursor shown), the REST calls behind it, and the CSV export over HTTP in MB/s.
//   node bench/review_bench.mjs --krhr build/release/krhr \
//        --make build/release/bench/krhr_make_session [--minutes 60] [--opens 5]
import { execFileSync } from 'node:child_process';
import { mkdtempSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { launchBrowser, newPage } from '../tests/browser/lib/browser.mjs';
import { startStation } from '../tests/browser/lib/station.mjs';

const argv = process.argv.slice(2);
const opt = (name, fallback) => {
  const i = argv.indexOf(`--${name}`);
  return i >= 0 && i + 1 < argv.length ? argv[i + 1] : fallback;
};
const krhr = opt('krhr', 'build/release/krhr');
const make = opt('make', 'build/release/bench/krhr_make_session');
const minutes = Number(opt('minutes', '60'));
const opens = Number(opt('opens', '5'));

const dir = mkdtempSync(join(tmpdir(), 'krhr-review-bench-'));
const db = join(dir, 'review.db');
let station = null;
let browser = null;
try {
  let t = Date.now();
  process.stdout.write(execFileSync(make, ['--db', db, '--minutes', String(minutes), '--rate', '250']));
  console.log(`  written in ${((Date.now() - t) / 1000).toFixed(1)} s`);
  station = await startStation(krhr, { db, duration: 3600 });
  const timed = async (path) => {
    const t0 = performance.now();
    const r = await fetch(station.base + path);
    const body = await r.arrayBuffer();
    return { ms: performance.now() - t0, bytes: body.byteLength, status: r.status };
  };
  const fields = 'p,q,gripper,margins,torque,mode,theta';
  for (let k = 0; k < 3; k++) {
    const s = await timed(`/api/sessions/1/samples?fields=${fields}&max_points=2000`);
    const e = await timed('/api/sessions/1/events');
    console.log(`REST: whole-session samples ${s.ms.toFixed(0)} ms (${(s.bytes / 1e6).toFixed(2)} MB), events ${e.ms.toFixed(0)} ms`);
  }
  const tenMin = await timed('/api/sessions/1/export.csv?from=0&to=600');
  console.log(`CSV export over HTTP, first 10 min (150 000 rows, every column): ${(tenMin.bytes / 1e6).toFixed(1)} MB in ` +
    `${(tenMin.ms / 1000).toFixed(2)} s = ${(tenMin.bytes / 1e6 / (tenMin.ms / 1000)).toFixed(1)} MB/s`);

  browser = await launchBrowser();
  const { page } = await newPage(browser, { viewport: { width: 1440, height: 900 } });
  await page.goto(`${station.url}#review`);
  await page.waitForFunction(() => window.krhr?.model.hello && document.querySelector('#page-review tr[data-id="1"]'), null, { timeout: 30000 });
  // The click's own time (the input event's timestamp in the page), whatever Playwright does
  // before it delivers the click.
  await page.evaluate(() => document.addEventListener('click', (e) => { window.lastClickAt = e.timeStamp; }, true));
  const opened = (id) => page.waitForFunction((want) => {
    const r = window.krhr.pages.review;
    const ready = r.sessionId === want && r.lastOpenMs !== undefined && r.plots.pointCount > 0 && !r.linksBusy &&
      r.replay?.legs.every((l) => l.group.visible);
    return ready ? performance.now() : null;
  }, id, { timeout: 60000, polling: 'raf' });
  const times = [];
  const calls = [];
  for (let k = 0; k < opens; k++) {
    // Away to the running session and back, so that every open fetches session 1 again; the
    // running session's open finished (its 3D too) and the page quiet before the click.
    await page.click('#page-review tr[data-id="2"]');
    await opened(2);
    await page.waitForTimeout(500);
    await page.evaluate(() => { window.krhr.pages.review.lastOpenMs = undefined; });
    t = await page.evaluate(() => performance.now());
    await page.click('#page-review tr[data-id="1"]');
    const end = await (await opened(1)).jsonValue();
    const { inner, at, click } = await page.evaluate(() => ({
      inner: window.krhr.pages.review.lastOpenMs, at: window.krhr.pages.review.lastOpenAt, click: window.lastClickAt }));
    times.push(end - click);
    calls.push(end - t);
    // Split: the click event to the page's handler, the page's open (REST, parse, draw:
    // lastOpenMs), then the 3D links at the cursor and the frames that show it all.
    console.log(`open ${k + 1}: ${(end - click).toFixed(0)} ms from the click to facts, plots and the 3D at the cursor ` +
      `(to the handler ${(at - click).toFixed(0)} ms, page ${inner.toFixed(0)} ms, 3D links and frames ${(end - at - inner).toFixed(0)} ms; ` +
      `${(end - t).toFixed(0)} ms from Playwright's click call)`);
  }
  calls.sort((a, b) => a - b);
  console.log(`from Playwright's click call (its actionability checks included): median ${calls[Math.floor(calls.length / 2)].toFixed(0)} ms`);
  times.sort((a, b) => a - b);
  console.log(`${minutes} min session at 250 Hz opens in ${times[Math.floor(times.length / 2)].toFixed(0)} ms (median of ${times.length}), ` +
    `best ${times[0].toFixed(0)} ms, worst ${times[times.length - 1].toFixed(0)} ms (goal < 1500 ms)`);
} finally {
  await browser?.close().catch(() => {});
  await station?.stop().catch(() => {});
  rmSync(dir, { recursive: true, force: true });
}
