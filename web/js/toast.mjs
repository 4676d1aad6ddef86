// Short notices under the header, centred (refusals stay longer). They never take a click
// (pointer-events: none), so they cannot cover a control such as the jog pad.

export function toast(text, kind = 'info') {
  const box = document.getElementById('toasts');
  const node = document.createElement('div');
  node.className = `toast ${kind}`;
  node.textContent = text;
  box.append(node);
  while (box.children.length > 3) box.firstElementChild.remove();
  setTimeout(() => node.remove(), kind === 'error' ? 8000 : 3500);
}

// What the station answered, in words for the person at the station (the error codes and the
// field names of the protocol are for programs).
export function refusalText(error) {
  switch (error.code) {
    case 'not_operator':
      return error.message || 'this browser is not the operator';
    case 'disconnected':
      return 'not connected to the station';
    case 'timeout':
      return 'the station did not answer in time';
    case 'busy':
      return 'the station is busy; try again';
    default:
      return error.message || 'refused';
  }
}

// The standard reporting of a refused command: what was refused and why.
export function reportRefusal(what, error) {
  toast(`${what}: ${refusalText(error)}`, 'error');
}
