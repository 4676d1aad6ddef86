// Faults an operator can rehearse (issue 16): in simulation the System page offers them,
// marked "simulation"; injecting one ends in its fault (code and text in the header's fault
// and in the stored events), and STOP stays reachable meanwhile. A viewer's button is disabled.
import { check, waitFor } from '../lib/check.mjs';
import { goTo, openStation, realProblems, stateOf, waitMode } from '../lib/ui.mjs';

export async function run({ station, newPage, shot }) {
  const { page, problems } = await newPage();
  await openStation(page, station.url, { role: 'operator' });
  await waitMode(page, 'hold');
  await goTo(page, 'system');
  const card = page.locator('#page-system [data-ref="rehearsal"]');
  await card.waitFor({ state: 'visible' });
  const head = await card.locator('.card-head').innerText();
  check(/rehearse a fault/i.test(head) && /simulation/i.test(head), 'System offers "Rehearse a fault" marked simulation', head);
  check(await card.locator('[data-ref="faultInject"]').isEnabled(), 'the operator may inject');

  await card.locator('[data-ref="faultKind"]').selectOption('busoff');
  await card.locator('[data-ref="faultTarget"]').selectOption('can1');
  const spec = await card.locator('[data-ref="faultSpec"]').innerText();
  check(spec === 'busoff:can1', 'the spec shown is what will be sent', spec);
  await shot(page, 'rehearse-before');
  await card.locator('[data-ref="faultInject"]').click();
  await waitMode(page, 'fault');
  const fault = (await stateOf(page)).fault;
  check(fault?.code === 32, 'the rehearsed bus-off ends in fault 32', JSON.stringify(fault));
  const stopCovered = await page.evaluate(() => {
    const b = document.querySelector('#hdr-stop').getBoundingClientRect();
    return document.elementFromPoint(b.left + b.width / 2, b.top + b.height / 2)?.id !== 'hdr-stop';
  });
  check(!stopCovered, 'STOP stays reachable during the rehearsal');
  await shot(page, 'rehearse-fault');

  const sessions = (await station.api('GET', '/api/sessions')).json.sessions;
  const running = sessions.find((s) => s.running);
  let events = [];
  await waitFor(async () => {
    events = (await station.api('GET', `/api/sessions/${running.id}/events`)).json.events;
    return events.some((e) => e.kind === 'fault');
  }, 'the stored fault');
  const injected = events.find((e) => e.name === 'sim_fault');
  check(injected?.text?.startsWith('simulation: injected bus-off') && injected.role === 'operator',
    'the session says the fault was rehearsed, and by whom', JSON.stringify(injected));
  const stored = events.find((e) => e.kind === 'fault');
  check(stored.code === 32 && stored.text.includes('can1 is bus-off'), 'the stored fault names the bus', stored.text);

  // A viewer sees the panel but cannot inject.
  const viewer = await newPage();
  await openStation(viewer.page, station.url);
  await goTo(viewer.page, 'system');
  const viewerButton = viewer.page.locator('#page-system [data-ref="faultInject"]');
  await viewerButton.waitFor({ state: 'visible' });
  check(!(await viewerButton.isEnabled()), "a viewer's Inject button is disabled");

  const real = await realProblems(station, [...problems, ...viewer.problems], () => {});
  check(real.length === 0, 'no console errors', real.join(' | '));
}
