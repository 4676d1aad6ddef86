// The operator token: taken from the address bar once (?token=...), kept for this tab only
// (sessionStorage) and removed from the address bar so that it is not bookmarked or shared.
const KEY = 'krhr.token';

export function takeToken() {
  const url = new URL(location.href);
  const fromUrl = url.searchParams.get('token');
  if (fromUrl !== null) {
    if (fromUrl) sessionStorage.setItem(KEY, fromUrl);
    else sessionStorage.removeItem(KEY);
    url.searchParams.delete('token');
    history.replaceState(history.state, '', url.pathname + url.search + url.hash);
  }
  return sessionStorage.getItem(KEY) || '';
}
