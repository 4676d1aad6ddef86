// The simulated hand: in simulation the operator grabs the platform in the 3D view and drags
// it; that sends sim_hand spring targets (at most every 50 ms) and a release when let go.
import { reportRefusal } from './toast.mjs';

const PERIOD_MS = 50;

export function attachSimHand(view, connection, model) {
  let last = 0;
  let pending = null;
  let timer = null;
  let refused = false;
  const flush = () => {
    timer = null;
    if (!pending) return;
    last = performance.now();
    const args = { spring_to: { p: pending.p, quat_wxyz: pending.q } };
    pending = null;
    connection.send('sim_hand', args).catch((e) => {
      if (!refused) reportRefusal('Simulated hand', e);
      refused = true;
    });
  };
  view.enablePlatformDrag({
    canDrag: () => model.simulated && model.isOperator,
    onDrag: (p, q) => {
      pending = { p, q };
      const wait = PERIOD_MS - (performance.now() - last);
      if (wait <= 0) flush();
      else if (timer === null) timer = setTimeout(flush, wait);
    },
    onRelease: () => {
      if (timer !== null) clearTimeout(timer);
      timer = null;
      pending = null;
      refused = false;
      connection.post('sim_hand', { release: true });
    },
  });
}
