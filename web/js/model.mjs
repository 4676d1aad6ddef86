// What the station told this page: hello (robot, params, modes, simulated, version), this
// client's role, the live parameter values, the program being edited and the recent events.
//
// Events (EventTarget): 'hello', 'role', 'params' {detail: name|null}, 'program', 'event'
// {detail: event}, 'ack' {detail: ack}, 'error' {detail: error}.

import { setRestLease } from './rest.mjs';

const MAX_EVENTS = 300;

export class StationModel extends EventTarget {
  constructor(connection, token) {
    super();
    this.connection = connection;
    this.hasToken = Boolean(token);
    this.hello = null;
    this.role = 'viewer';
    this.params = new Map();
    this.program = null;
    this.events = [];
    connection.addEventListener('message', (e) => this.#onMessage(e.detail));
    connection.addEventListener('status', (e) => {
      if (e.detail.status === 'closed') this.#setRole('viewer');
    });
  }

  get isOperator() {
    return this.role === 'operator' && this.connection.open;
  }

  get simulated() {
    return Boolean(this.hello?.simulated);
  }

  get robot() {
    return this.hello?.robot ?? {};
  }

  param(name) {
    return this.params.get(name);
  }

  // A live parameter's value, or `fallback` when the station has no such parameter.
  paramValue(name, fallback) {
    const p = this.params.get(name);
    return p ? p.value : fallback;
  }

  emit(type, detail = null) {
    this.dispatchEvent(new CustomEvent(type, { detail }));
  }

  #setRole(role) {
    if (role === this.role) return;
    this.role = role;
    this.emit('role', role);
  }

  #onMessage(m) {
    switch (m.type) {
      case 'hello':
        this.hello = m;
        setRestLease(m.lease);
        this.params = new Map(m.params.map((p) => [p.name, { ...p }]));
        this.emit('hello', m);
        this.emit('params', null);
        this.role = '';
        this.#setRole(m.role);
        break;
      case 'program':
        this.program = m;
        this.emit('program', m);
        break;
      case 'event':
        this.events.push(m);
        if (this.events.length > MAX_EVENTS) this.events.splice(0, this.events.length - MAX_EVENTS);
        if (m.kind === 'lease' && m.role) {
          this.#setRole(m.role);
          setRestLease(m.lease);
        }
        if (m.kind === 'param_change' && this.params.has(m.name) && Number.isFinite(m.new)) {
          this.params.get(m.name).value = m.new;
          this.emit('params', m.name);
        }
        this.emit('event', m);
        break;
      case 'ack':
        if (m.role === 'operator') this.#setRole('operator');
        if (m.lease) setRestLease(m.lease);
        if (m.name && Number.isFinite(m.value) && this.params.has(m.name)) {
          this.params.get(m.name).value = m.value;
          this.emit('params', m.name);
        }
        this.emit('ack', m);
        break;
      case 'error':
        this.emit('error', m);
        break;
      default:
        break;
    }
  }
}
