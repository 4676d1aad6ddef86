// Small test helpers: named checks that print as they pass, polling waits, skips.

export class Skip extends Error {}

let passed = 0;
export function check(condition, what, detail = '') {
  if (!condition) throw new Error(`FAILED: ${what}${detail ? ` (${detail})` : ''}`);
  passed += 1;
  console.log(`  ok  ${what}${detail ? ` (${detail})` : ''}`);
}
export const checksPassed = () => passed;

export function note(text) {
  console.log(`  --  ${text}`);
}

// Polls fn() until it returns a truthy value; returns it, or throws after timeoutMs.
// Generous by default: a loaded machine stalls the browser and the station now and then.
export async function waitFor(fn, what, { timeoutMs = 30000, intervalMs = 100 } = {}) {
  const end = Date.now() + timeoutMs;
  let last;
  for (;;) {
    try {
      last = await fn();
      if (last) return last;
    } catch (e) {
      last = e.message;
    }
    if (Date.now() > end) throw new Error(`FAILED: timed out after ${timeoutMs} ms waiting for ${what} (last: ${JSON.stringify(last)})`);
    await new Promise((r) => setTimeout(r, intervalMs));
  }
}

export const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
