// Hash routes: #operate, #teach, #tune, #review?session=3&t=12.5, #system.

const listeners = new Set();

export function parseRoute(hash = location.hash) {
  const text = hash.replace(/^#/, '');
  const [name, query = ''] = text.split('?');
  return { page: name || 'operate', params: new URLSearchParams(query) };
}

export function onRoute(fn) {
  listeners.add(fn);
  window.addEventListener('hashchange', () => fn(parseRoute()));
  fn(parseRoute());
}

// Rewrites the current page's parameters in the address bar without a navigation.
export function replaceRouteParams(page, params) {
  const query = new URLSearchParams(params).toString();
  const hash = `#${page}${query ? `?${query}` : ''}`;
  if (hash !== location.hash) history.replaceState(history.state, '', location.pathname + location.search + hash);
}
