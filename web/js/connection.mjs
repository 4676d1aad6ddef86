// The WebSocket to the station (/ws): connects with the operator token (in the subprotocol
// `krhr.token.<token>`, next to `krhr`), reconnects on its own, numbers commands and resolves
// each with its ack or rejects it with the server's error.
//
// Events (EventTarget): 'status' {detail: {status, attempt}}, 'message' {detail: message}
// for every server message but state. States are not dispatched: the latest one is kept in
// `latestState` and counted; the frame loop reads it once per animation frame, so a hidden tab
// (no animation frames) drops states instead of queueing work.

const COMMAND_TIMEOUT_MS = 4000;
const RETRY_MS = [500, 1000, 2000, 3000];
const TOKEN_CHARS = /^[A-Za-z0-9._~-]+$/;

export class CommandError extends Error {
  constructor(reply) {
    super(reply.message || reply.code || 'refused');
    this.code = reply.code;
    this.field = reply.field ?? '';
    this.reply = reply;
  }
}

export class Connection extends EventTarget {
  constructor(token) {
    super();
    this.token = token;
    this.status = 'connecting';
    this.attempt = 0;
    this.latestState = null;
    this.stateCount = 0;
    this.stateRate = 0;
    this.everConnected = false;
    this.ws = null;
    this.nextId = 1;
    this.pending = new Map();
    this.rateWindow = { t0: performance.now(), n: 0, history: [] };
    setInterval(() => this.#updateRate(), 1000);
  }

  connect() {
    const scheme = location.protocol === 'https:' ? 'wss' : 'ws';
    // The token rides in a subprotocol of the upgrade request, a header: never in a URL (which
    // proxies and logs keep). The server answers `krhr`. A token with characters no station
    // accepts could not be a subprotocol (the constructor would throw): not sent.
    const protocols = ['krhr'];
    if (TOKEN_CHARS.test(this.token)) protocols.push(`krhr.token.${this.token}`);
    const ws = new WebSocket(`${scheme}://${location.host}/ws`, protocols);
    this.ws = ws;
    this.#setStatus(this.everConnected ? 'reconnecting' : 'connecting');
    ws.onopen = () => {
      this.attempt = 0;
      this.everConnected = true;
      this.#setStatus('open');
    };
    ws.onmessage = (e) => this.#receive(e.data);
    ws.onclose = () => {
      if (this.ws !== ws) return;
      this.ws = null;
      this.latestState = null;
      for (const [, p] of this.pending) p.reject(new CommandError({ code: 'disconnected', message: 'connection lost' }));
      this.pending.clear();
      const delay = RETRY_MS[Math.min(this.attempt, RETRY_MS.length - 1)];
      this.attempt += 1;
      this.#setStatus('closed');
      setTimeout(() => this.connect(), delay);
    };
  }

  get open() {
    return this.ws?.readyState === WebSocket.OPEN;
  }

  // Sends a command; resolves with the ack, rejects with a CommandError (code, field, message).
  send(name, args = {}) {
    if (!this.open) {
      return Promise.reject(new CommandError({ code: 'disconnected', message: 'not connected to the station' }));
    }
    const id = this.nextId++;
    this.ws.send(JSON.stringify({ type: 'command', id, name, args }));
    return new Promise((resolve, reject) => {
      const timer = setTimeout(() => {
        this.pending.delete(id);
        reject(new CommandError({ code: 'timeout', message: `no answer to ${name} within ${COMMAND_TIMEOUT_MS / 1000} s` }));
      }, COMMAND_TIMEOUT_MS);
      this.pending.set(id, {
        name,
        resolve: (m) => { clearTimeout(timer); resolve(m); },
        reject: (e) => { clearTimeout(timer); reject(e); },
      });
    });
  }

  // Fire and forget (jog and heartbeat streams): errors are reported once through `onError`.
  post(name, args = {}, onError = null) {
    this.send(name, args).catch((e) => onError?.(e));
  }

  #receive(text) {
    let m;
    try {
      m = JSON.parse(text);
    } catch {
      return;
    }
    if (m.type === 'state') {
      this.latestState = m;
      this.stateCount += 1;
      this.rateWindow.n += 1;
      return;
    }
    if ((m.type === 'ack' || m.type === 'error') && m.id != null && this.pending.has(m.id)) {
      const p = this.pending.get(m.id);
      this.pending.delete(m.id);
      if (m.type === 'ack') p.resolve(m);
      else p.reject(new CommandError(m));
    }
    this.dispatchEvent(new CustomEvent('message', { detail: m }));
  }

  // States per second over the last 3 s (bursts after a busy moment average out).
  #updateRate() {
    const now = performance.now();
    const w = this.rateWindow;
    w.history.push({ dt: (now - w.t0) / 1000, n: w.n });
    if (w.history.length > 3) w.history.shift();
    const dt = w.history.reduce((a, h) => a + h.dt, 0);
    this.stateRate = dt > 0 ? w.history.reduce((a, h) => a + h.n, 0) / dt : 0;
    w.t0 = now;
    w.n = 0;
  }

  #setStatus(status) {
    this.status = status;
    this.dispatchEvent(new CustomEvent('status', { detail: { status, attempt: this.attempt } }));
  }
}
