// REST calls to the station: JSON in and out, the operator token as a Bearer header and, while
// this page holds the operator lease, its key (writes that change the robot need it).

export class RestError extends Error {
  constructor(status, body) {
    super(body?.message || `HTTP ${status}`);
    this.status = status;
    this.code = body?.error ?? '';
    this.field = body?.field ?? '';
  }
}

let token = '';
export function setRestToken(t) {
  token = t;
}

let lease = '';
export function setRestLease(key) {
  lease = key || '';
}

export async function api(method, path, body = undefined) {
  const headers = {};
  if (token) headers.Authorization = `Bearer ${token}`;
  if (lease) headers['X-Krhr-Lease'] = lease;
  if (body !== undefined) headers['Content-Type'] = 'application/json';
  const res = await fetch(path, { method, headers, body: body === undefined ? undefined : JSON.stringify(body) });
  const text = await res.text();
  let data = null;
  try {
    data = text ? JSON.parse(text) : null;
  } catch {
    data = { message: text };
  }
  if (!res.ok) throw new RestError(res.status, data);
  return data;
}

export const get = (path) => api('GET', path);
