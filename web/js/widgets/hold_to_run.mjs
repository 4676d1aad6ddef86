// Hold-to-run: while a control is held (pointer, or Enter on the keyboard: the space bar is
// STOP), `tick()` runs every `periodMs`; release, leaving, losing focus or hiding the tab ends
// it at once. The server's dead-man timeout stops the motion if the ticks stop arriving for any
// other reason.

export function holdToRun(button, { start = () => {}, tick, stop = () => {}, periodMs }) {
  let timer = null;
  const end = () => {
    if (timer === null) return;
    clearInterval(timer);
    timer = null;
    button.classList.remove('active', 'held');
    stop();
  };
  const begin = () => {
    if (timer !== null || button.disabled) return;
    button.classList.add('active', 'held');
    start();
    tick();
    timer = setInterval(() => {
      if (button.disabled) end();
      else tick();
    }, periodMs);
  };
  button.addEventListener('pointerdown', (e) => {
    if (e.button !== 0) return;
    e.preventDefault();
    button.setPointerCapture?.(e.pointerId);
    begin();
  });
  button.addEventListener('pointerup', end);
  button.addEventListener('pointercancel', end);
  button.addEventListener('lostpointercapture', end);
  button.addEventListener('keydown', (e) => {
    if (e.key === 'Enter' && !e.repeat) { e.preventDefault(); begin(); }
  });
  button.addEventListener('keyup', (e) => { if (e.key === 'Enter') end(); });
  button.addEventListener('blur', end);
  button.addEventListener('contextmenu', (e) => e.preventDefault());
  document.addEventListener('visibilitychange', () => { if (document.hidden) end(); });
  window.addEventListener('blur', end);
  return { end, get held() { return timer !== null; } };
}
