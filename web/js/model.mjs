// What the station told this page: hello (robot, params, modes, simulated, version), this
// client's role and who holds the operator lease, the live parameter values, the program being
// edited and the recent events.
//
// Events (EventTarget): 'hello', 'role' (also when the lease moves between other clients),
// 'params' {detail: name|null}, 'program', 'event' {detail: event}, 'ack' {detail: ack},
// 'error' {detail: error}.
import { get } from './rest.mjs';

import { setRestLease } from './rest.mjs';

const MAX_EVENTS = 300;

export class StationModel extends EventTarget {
  constructor(connection, token) {
    super();
    this.connection = connection;
    this.hasToken = Boolean(token);
    this.hello = null;
    this.role = 'viewer';
    this.leaseHolder = null; // client id holding the lease, 0 when free, null when unknown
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

  // Whether another client holds the lease (false when it is free or unknown).
  get otherOperator() {
    return this.role !== 'operator' && Boolean(this.leaseHolder);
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
        this.leaseHolder = null;
        this.#setRole(m.role);
        if (m.role !== 'operator') {
          get('/api/status').then((st) => {
            if (this.leaseHolder !== null) return; // a lease event was faster
            this.leaseHolder = st?.clients?.operator ?? 0;
            this.emit('role', this.role);
          }).catch(() => {});
        }
        break;
      case 'program':
        this.program = m;
        this.emit('program', m);
        break;
      case 'event':
        this.events.push(m);
        if (this.events.length > MAX_EVENTS) this.events.splice(0, this.events.length - MAX_EVENTS);
        if (m.kind === 'lease') {
          this.leaseHolder = m.holder ?? 0;
          if (m.role) setRestLease(m.lease); // the key goes to the new holder only
          if (m.role === this.role) this.emit('role', this.role); // the banner may change
          else if (m.role) this.#setRole(m.role);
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
