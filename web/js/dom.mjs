// Small DOM helpers shared by the pages.

export const $ = (selector, root = document) => root.querySelector(selector);
export const $$ = (selector, root = document) => [...root.querySelectorAll(selector)];

const ESCAPES = { '&': '&amp;', '<': '&lt;', '>': '&gt;', '"': '&quot;', "'": '&#39;' };
export const esc = (text) => String(text ?? '').replace(/[&<>"']/g, (c) => ESCAPES[c]);

// Sets textContent only when it changed (cheap at 60 frames per second).
export function setText(node, text) {
  if (node && node.textContent !== text) node.textContent = text;
}

export function setHidden(node, hidden) {
  if (node && node.hidden !== hidden) node.hidden = hidden;
}

// Fills `root` with the markup and returns an object of its [data-ref] elements.
export function mount(root, html) {
  root.innerHTML = html;
  const refs = {};
  for (const node of root.querySelectorAll('[data-ref]')) refs[node.dataset.ref] = node;
  return refs;
}

// True when a keyboard shortcut should not fire because the user is typing.
export function typingInto(target) {
  const tag = target?.tagName;
  return tag === 'INPUT' || tag === 'TEXTAREA' || tag === 'SELECT' || target?.isContentEditable;
}
