// One requestAnimationFrame loop for the whole page. Each frame, subscribers get the newest
// state (or null when none arrived since the last frame). A hidden tab gets no frames, so
// nothing is drawn and nothing queues up: the next visible frame shows the newest state.

const subscribers = new Set();
let lastSeen = null;

export function onFrame(fn) {
  subscribers.add(fn);
  return () => subscribers.delete(fn);
}

export function startFrameLoop(connection) {
  const tick = (now) => {
    requestAnimationFrame(tick);
    const s = connection.latestState;
    const fresh = s && s !== lastSeen ? s : null;
    if (fresh) lastSeen = s;
    for (const fn of subscribers) {
      try {
        fn(fresh, now);
      } catch (e) {
        console.error(e); // a broken widget must not stop the others
      }
    }
  };
  requestAnimationFrame(tick);
}
