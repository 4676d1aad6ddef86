// Debian's chromium driven by playwright-core, with the flags this machine needs.
import { existsSync } from 'node:fs';

export const CHROMIUM = process.env.KRHR_CHROMIUM || '/usr/bin/chromium';

export async function launchBrowser() {
  const { chromium } = await import('playwright-core');
  return chromium.launch({
    executablePath: CHROMIUM,
    headless: true,
    args: ['--no-sandbox', '--headless', '--disable-gpu', '--enable-unsafe-swiftshader', '--use-angle=swiftshader',
           '--disable-quic', '--no-first-run', '--disable-background-networking', '--disable-component-update',
           '--disable-sync'],
  });
}

// A page that records console errors and uncaught exceptions.
export async function newPage(browser, { viewport = { width: 1440, height: 900 }, acceptDownloads = false } = {}) {
  const context = await browser.newContext({ viewport, acceptDownloads, deviceScaleFactor: 1 });
  const page = await context.newPage();
  const problems = [];
  page.on('console', (m) => {
    if (m.type() !== 'error') return;
    const url = m.location()?.url ?? '';
    problems.push(`console error: ${m.text()}${url ? ` [${url}]` : ''}`);
  });
  page.on('pageerror', (e) => problems.push(`page error: ${e.message}`));
  return { context, page, problems };
}

export function chromiumPresent() {
  return existsSync(CHROMIUM);
}
