// Short notices in the bottom-right corner (refusals stay longer).

export function toast(text, kind = 'info') {
  const box = document.getElementById('toasts');
  const node = document.createElement('div');
  node.className = `toast ${kind}`;
  node.textContent = text;
  box.append(node);
  while (box.children.length > 4) box.firstElementChild.remove();
  setTimeout(() => node.remove(), kind === 'error' ? 8000 : 3500);
}

// The standard reporting of a refused command: the server's own message.
export function reportRefusal(what, error) {
  const field = error.field ? ` (${error.field})` : '';
  toast(`${what} refused${field}: ${error.message}`, 'error');
}
