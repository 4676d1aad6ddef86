// A CiA 402 drive built on node-canopen (a CiA 301 stack nobody in this project wrote), with an
// object dictionary that follows the maxon EPOS4 firmware specification for every object krhr's
// bring-up touches: four RPDOs and four TPDOs valid at power-up (EPOS4 default mapping),
// 0x60C2:02 fixed at -3 (read-only), motor rated torque 0x6076 in uN m, 0x6061 that follows
// 0x6060 a little later, the CiA 402 state machine with the abort connection option 0x6007 and
// the quick stop option 0x605A, TPDOs on SYNC, a heartbeat consumer and EMCY with the error
// history 0x1003. Where node-canopen 6.2.1 leaves something to the application (no boot-up
// message, reset communication that does not restore PDO parameters, a heartbeat consumer that
// is not removed when 0x1016 is cleared, no synchronous RPDO), this file does it, as a drive's
// firmware would on top of its stack.
//
// Behaviours a test can switch on: raiseError(code) (EMCY + fault), silence() (the node stops
// answering), abortSdo(index, sub, code) (that object's SDO transfers are aborted).
import { createRequire } from 'node:module';

const require = createRequire(import.meta.url);
const { Device, DataType, AccessType, ObjectType } = require('canopen');

const NMT_INIT = 0;
const NMT_PRE = 127;
const NMT_OP = 5;

const SUPPORTED_MODES = new Set([1, 3, 6, 8, 9, 10]); // pp, pv, hm, csp, csv, cst
const CST = 10;
const VELOCITY_RPM = 0x00b44700;
const VELOCITY_MILLI_RPM = 0xfdb44700;
const COUNTS_PER_TURN = 16384;
const RATED_TORQUE_NM = 0.513; // EC 90 flat
const MODE_DISPLAY_LAG_MS = 20;

// CiA 402 states and their statusword bits 0..6 (bit 4, voltage enabled, while the power stage
// is on), state coding table of CiA 402.
const S = {
  NOT_READY: 'not ready to switch on',
  DISABLED: 'switch on disabled',
  READY: 'ready to switch on',
  SWITCHED_ON: 'switched on',
  ENABLED: 'operation enabled',
  QUICK_STOP: 'quick stop active',
  FAULT_REACTION: 'fault reaction active',
  FAULT: 'fault',
};
const STATUS_BITS = {
  [S.NOT_READY]: 0x00,
  [S.DISABLED]: 0x40,
  [S.READY]: 0x21,
  [S.SWITCHED_ON]: 0x23,
  [S.ENABLED]: 0x37,
  [S.QUICK_STOP]: 0x17,
  [S.FAULT_REACTION]: 0x1f,
  [S.FAULT]: 0x08,
};
const REMOTE = 0x0200;
const WARNING = 0x0080;
export const STATES = S;

function u32(v) {
  return v >>> 0;
}

// PDO defaults of the EPOS4 (firmware specification, "default PDO mapping"): all valid.
function defaultPdos(id) {
  return {
    rpdo: [
      { cobId: 0x200 + id, type: 255, map: [[0x6040, 16]] },
      { cobId: 0x300 + id, type: 255, map: [[0x6040, 16], [0x6060, 8]] },
      { cobId: 0x400 + id, type: 255, map: [[0x6040, 16], [0x607a, 32]] },
      { cobId: 0x500 + id, type: 255, map: [[0x6040, 16], [0x60ff, 32]] },
    ],
    tpdo: [
      { cobId: u32(0x40000180 + id), type: 255, map: [[0x6041, 16]] },
      { cobId: u32(0x40000280 + id), type: 255, map: [[0x6041, 16], [0x6061, 8]] },
      { cobId: u32(0x40000380 + id), type: 255, map: [[0x6041, 16], [0x6064, 32]] },
      { cobId: u32(0x40000480 + id), type: 255, map: [[0x6041, 16], [0x606c, 32]] },
    ],
  };
}

export class Epos4Device {
  // transmit(frame): puts a frame on the device's bus. serial: 0x1018:04.
  constructor({ id, transmit, serial = id, name = `node ${id}` }) {
    this.id = id;
    this.name = name;
    this.transmit = transmit;
    this.silent = false;
    this.sdoAborts = new Map(); // "index:sub" -> abort code
    this.state = S.NOT_READY;
    this.lastControlword = 0;
    this.errorCause = null; // an active error's code (the fault reset needs it gone)
    this.lastError = 0; // 0x603F
    this.errorRegister = 0; // 0x1001
    this.theta = 0; // rotor angle [rad]
    this.omega = 0;
    this.appliedPermille = 0;
    // Each drive turns its own joint, a rotor with a strongly damped load and no gravity: the
    // torque krhr commands (gravity compensation included) moves it slowly, never away. The
    // damping sets how slow: krhr's hold loop (60 N m/rad) closes at K/c = 1.5 rad/s on it, so
    // it stays stable with the loop delayed by this process's stalls (up to ~1 s here), which a
    // lightly damped load (c = 4: 15 rad/s, ~0.1 s of delay) is not.
    this.inertia = 0.01; // kg m^2
    this.viscous = 40; // N m s/rad
    this.counters = { syncs: 0, rpdos: 0, tpdos: 0, emcys: 0, heartbeatLosses: 0, bootUps: 0 };
    this.history = []; // states entered, for the tests
    this.hostWatched = 0; // node id in 0x1016:01 (0: none)
    this._modeTimer = null;

    this.device = new Device({ id });
    this._buildDictionary(serial);
    this.device.addListener('message', (m) => this._send(m));
    this.device.nmt.addListener('changeState', (state) => this._onNmtState(state));
    this.device.nmt.addListener('timeout', (node) => this._onHeartbeatTimeout(node));
    this.device.nmt.addListener('reset', () => this._restoreCommunication());
    this.nmtState = NMT_INIT;
    this.device.start();
    this._enter(S.DISABLED);
  }

  // --- the object dictionary ------------------------------------------------------------
  _var(index, name, dataType, accessType, value) {
    const entry = this.device.eds.addEntry(index, {
      parameterName: name,
      objectType: ObjectType.VAR,
      dataType,
      accessType,
      defaultValue: value,
    });
    return entry;
  }

  _buildDictionary(serial) {
    const eds = this.device.eds;
    const id = this.id;
    const deviceType = eds.getEntry(0x1000);
    deviceType.defaultValue = 0x00020192; // CiA 402 servo drive; survives node-canopen's resets
    deviceType.value = 0x00020192;
    // saveDefault: node-canopen's reset puts every simple variable back to its default.
    const keep = { saveDefault: true };
    eds.setSyncCobId(0x80, keep);
    eds.setEmcyCobId(0x80 + id, keep);
    eds.setDeviceName('EPOS4', keep);
    eds.setSoftwareVersion('node-canopen 6.2.1 EPOS4-like', keep);
    eds.setIdentity({ vendorId: 0xfb, productCode: 0x60500000, revisionNumber: 0x01600000, serialNumber: serial }, keep);
    eds.addSdoServerParameter(0, 0x580 + id, 0x600 + id);
    // 0x1003: sub 0 the number of errors (CiA 301; written 0 to clear), newest first.
    const history = eds.addEntry(0x1003, { parameterName: 'Pre-defined error field', objectType: ObjectType.ARRAY });
    for (let s = 1; s <= 8; ++s) {
      history.addSubObject(s, { parameterName: `Standard error field ${s}`, dataType: DataType.UNSIGNED32, accessType: AccessType.READ_ONLY });
    }
    history[0]._raw.writeUInt8(0);
    const consumer = eds.addEntry(0x1016, { parameterName: 'Consumer heartbeat time', objectType: ObjectType.ARRAY });
    consumer.addSubObject(1, { parameterName: 'Consumer heartbeat time 1', dataType: DataType.UNSIGNED32, accessType: AccessType.READ_WRITE, defaultValue: 0 });
    this._var(0x1017, 'Producer heartbeat time', DataType.UNSIGNED16, AccessType.READ_WRITE, 0);

    const pdos = defaultPdos(id);
    pdos.rpdo.forEach((p, n) => this._pdoRecords(0x1400 + n, false, p));
    pdos.tpdo.forEach((p, n) => this._pdoRecords(0x1800 + n, true, p));

    const RW = AccessType.READ_WRITE;
    const RO = AccessType.READ_ONLY;
    this._var(0x6007, 'Abort connection option code', DataType.INTEGER16, RW, 1);
    this._var(0x603f, 'Error code', DataType.UNSIGNED16, RO, 0);
    this._var(0x6040, 'Controlword', DataType.UNSIGNED16, RW, 0);
    this._var(0x6041, 'Statusword', DataType.UNSIGNED16, RO, 0);
    this._var(0x605a, 'Quick stop option code', DataType.INTEGER16, RW, 2);
    this._var(0x6060, 'Modes of operation', DataType.INTEGER8, RW, 0);
    this._var(0x6061, 'Modes of operation display', DataType.INTEGER8, RO, 0);
    this._var(0x6064, 'Position actual value', DataType.INTEGER32, RO, 0);
    this._var(0x606c, 'Velocity actual value', DataType.INTEGER32, RO, 0);
    this._var(0x6071, 'Target torque', DataType.INTEGER16, RW, 0);
    this._var(0x6072, 'Max torque', DataType.UNSIGNED16, RW, 2000);
    this._var(0x6076, 'Motor rated torque', DataType.UNSIGNED32, RO, Math.round(RATED_TORQUE_NM * 1e6)); // uN m
    this._var(0x6077, 'Torque actual value', DataType.INTEGER16, RO, 0);
    this._var(0x607a, 'Target position', DataType.INTEGER32, RW, 0);
    this._var(0x60a9, 'SI unit velocity', DataType.UNSIGNED32, RW, VELOCITY_RPM);
    this._var(0x60ff, 'Target velocity', DataType.INTEGER32, RW, 0);
    const ip = eds.addEntry(0x60c2, { parameterName: 'Interpolation time period', objectType: ObjectType.RECORD });
    ip.addSubObject(1, { parameterName: 'Interpolation time period value', dataType: DataType.UNSIGNED8, accessType: RW, defaultValue: 1 });
    ip.addSubObject(2, { parameterName: 'Interpolation time index', dataType: DataType.INTEGER8, accessType: RO, defaultValue: -3 });
    this._var(0x6502, 'Supported drive modes', DataType.UNSIGNED32, RO, 0x000003a5);
    eds.getEntry(0x6060).addListener('update', () => this._onModeWritten());
  }

  // A PDO's communication and mapping records, eight mapping entries each.
  _pdoRecords(comm, transmit, pdo) {
    const eds = this.device.eds;
    const RW = AccessType.READ_WRITE;
    const c = eds.addEntry(comm, { parameterName: transmit ? 'TPDO communication parameter' : 'RPDO communication parameter', objectType: ObjectType.RECORD });
    c.addSubObject(1, { parameterName: 'COB-ID', dataType: DataType.UNSIGNED32, accessType: RW, defaultValue: pdo.cobId });
    c.addSubObject(2, { parameterName: 'Transmission type', dataType: DataType.UNSIGNED8, accessType: RW, defaultValue: pdo.type });
    if (transmit) {
      c.addSubObject(3, { parameterName: 'Inhibit time', dataType: DataType.UNSIGNED16, accessType: RW, defaultValue: 0 });
      c.addSubObject(5, { parameterName: 'Event timer', dataType: DataType.UNSIGNED16, accessType: RW, defaultValue: 0 });
    }
    const m = eds.addEntry(comm + 0x200, { parameterName: transmit ? 'TPDO mapping parameter' : 'RPDO mapping parameter', objectType: ObjectType.RECORD });
    for (let s = 1; s <= 8; ++s) {
      const [index, bits] = pdo.map[s - 1] ?? [0, 0];
      m.addSubObject(s, { parameterName: `Mapped object ${s}`, dataType: DataType.UNSIGNED32, accessType: RW, defaultValue: u32(index * 65536 + bits) });
    }
    m[0]._raw.writeUInt8(pdo.map.length);
  }

  // NMT reset communication: CiA 301 restores the communication parameters (node-canopen only
  // resets simple variables): PDOs, the heartbeat watch; the error history stays.
  _restoreCommunication() {
    const eds = this.device.eds;
    const pdos = defaultPdos(this.id);
    const restore = (comm, pdo) => {
      const c = eds.getEntry(comm);
      c[1].value = pdo.cobId;
      c[2].value = pdo.type;
      const m = eds.getEntry(comm + 0x200);
      for (let s = 1; s <= 8; ++s) {
        const [index, bits] = pdo.map[s - 1] ?? [0, 0];
        m[s].value = u32(index * 65536 + bits);
      }
      m[0].value = pdo.map.length;
    };
    pdos.rpdo.forEach((p, n) => restore(0x1400 + n, p));
    pdos.tpdo.forEach((p, n) => restore(0x1800 + n, p));
    eds.getEntry(0x1016)[1].value = 0;
    this._forgetHost();
    this._writeStatusword();
  }

  // --- frames ---------------------------------------------------------------------------
  _send(message) {
    if (this.silent) return;
    if ((message.id & 0x780) === 0x180 || (message.id & 0x780) === 0x280) this.counters.tpdos += 1;
    this.transmit({ id: message.id, data: Buffer.from(message.data), rtr: false });
  }

  receive(frame) {
    if (this.silent || frame.rtr) return;
    const { id, data } = frame;
    if (id === 0x600 + this.id && this._screenSdo(data)) return;
    if (id === 0x80 && this.nmtState === NMT_OP) this._onSync();
    if (id === 0x200 + this.id) this.counters.rpdos += 1;
    if ((id & 0x780) === 0x700 && (id & 0x7f) === this.hostWatched) this._hostHeartbeatSeen = true;
    this.device.receive({ id, data, len: data.length });
  }

  _onNmtState(state) {
    const previous = this.nmtState;
    this.nmtState = state;
    if (state === NMT_PRE && previous === NMT_INIT) {
      // node-canopen's reset put the application's variables back to their defaults: the CiA 402
      // state and the error it is in stay, as on the drive.
      this._writeStatusword();
      this.device.eds.getEntry(0x603f).value = this.lastError;
      this.device.eds.setErrorRegister(this.errorRegister);
      // CiA 301: the boot-up message (node-canopen 6.2.1 sends none).
      this.counters.bootUps += 1;
      this._send({ id: 0x700 + this.id, data: Buffer.from([0x00]) });
    }
  }

  // EPOS4 rules the generic SDO server does not know; true when this request was answered.
  _screenSdo(data) {
    const command = data[0] >> 5;
    if (command !== 1 && command !== 2) return false; // only initiate requests
    const index = data.readUInt16LE(1);
    const sub = data[3];
    const abort = (code) => {
      const r = Buffer.alloc(8);
      r[0] = 0x80;
      r.writeUInt16LE(index, 1);
      r[3] = sub;
      r.writeUInt32LE(code >>> 0, 4);
      this._send({ id: 0x580 + this.id, data: r });
      return true;
    };
    const injected = this.sdoAborts.get(`${index}:${sub}`);
    if (injected !== undefined) return abort(injected);
    if (command !== 1 || (data[0] & 0x02) === 0) return false; // rules below: expedited writes
    const size = data[0] & 0x01 ? 4 - ((data[0] >> 2) & 3) : 4;
    const value = data.readUIntLE(4, size);
    const eds = this.device.eds;
    const comm = index >= 0x1600 && index <= 0x1603 ? index - 0x200 : index >= 0x1a00 && index <= 0x1a03 ? index - 0x200 : index;
    const isPdoComm = (comm >= 0x1400 && comm <= 0x1403) || (comm >= 0x1800 && comm <= 0x1803);
    if (isPdoComm) {
      const cobId = eds.getEntry(comm)[1].value >>> 0;
      const valid = (cobId & 0x80000000) === 0;
      if (index === comm && sub === 1) {
        if (value & 0x20000000) return abort(0x06090030); // 29-bit frames not supported
        if (valid && (value & 0x80000000) === 0 && (value & 0x7ff) !== (cobId & 0x7ff)) return abort(0x06090030);
      } else if (index !== comm) {
        // Mapping: only while the PDO is not valid, entries only while sub 0 is 0.
        if (valid) return abort(0x08000022);
        const mapping = eds.getEntry(index);
        if (sub !== 0 && mapping[0].value !== 0) return abort(0x08000022);
        if (sub !== 0 && value !== 0) {
          const object = eds.getEntry(value >>> 16);
          if (!object) return abort(0x06020000);
          const target = (value >>> 8) & 0xff ? object[(value >>> 8) & 0xff] : object;
          if (!target || target.size * 8 !== (value & 0xff)) return abort(0x06040041);
        }
      }
    }
    if (index === 0x6060 && !SUPPORTED_MODES.has(value << 24 >> 24)) return abort(0x06090030);
    if (index === 0x60a9 && value >>> 0 !== VELOCITY_RPM && value >>> 0 !== VELOCITY_MILLI_RPM) return abort(0x06090030);
    if (index === 0x1003 && sub === 0) {
      if (value !== 0) return abort(0x06090030);
      this._clearHistory();
    }
    if (index === 0x1016 && sub === 1) {
      // node-canopen adds consumers but never removes one: the application tracks the watch.
      this._forgetHost();
      this.hostWatched = value >>> 16 & 0xff && value & 0xffff ? value >>> 16 & 0xff : 0;
    }
    return false;
  }

  // --- CiA 402 --------------------------------------------------------------------------
  _enter(state) {
    if (this.state === state) return;
    this.state = state;
    this.history.push(state);
    this._writeStatusword();
  }

  _writeStatusword() {
    let sw = STATUS_BITS[this.state] | REMOTE;
    if (this.errorCause !== null && this.state !== S.FAULT) sw |= WARNING;
    this.device.eds.getEntry(0x6041).value = sw;
  }

  _applyControlword(cw) {
    const resetEdge = (cw & 0x80) !== 0 && (this.lastControlword & 0x80) === 0;
    this.lastControlword = cw;
    if (this.state === S.FAULT) {
      if (resetEdge && this.errorCause === null) {
        this._enter(S.DISABLED);
        this.lastError = 0;
        this.errorRegister = 0;
        this.device.eds.getEntry(0x603f).value = 0;
        this.device.eds.setErrorRegister(0);
        this.device.emcy.write(0x0000, Buffer.alloc(5));
      }
      return;
    }
    if (this.state === S.FAULT_REACTION || this.state === S.NOT_READY) return;
    if (cw & 0x80) return;
    const disableVoltage = (cw & 0x02) === 0;
    const quickStop = !disableVoltage && (cw & 0x04) === 0;
    const shutdown = (cw & 0x07) === 0x06;
    const switchOn = (cw & 0x0f) === 0x07;
    const enable = (cw & 0x0f) === 0x0f;
    const s = this.state;
    if (disableVoltage) {
      if (s !== S.DISABLED) this._enter(S.DISABLED);
    } else if (quickStop) {
      if (s === S.ENABLED) this._quickStop();
      else if (s === S.READY || s === S.SWITCHED_ON) this._enter(S.DISABLED);
    } else if (shutdown) {
      if (s === S.DISABLED || s === S.SWITCHED_ON || s === S.ENABLED) this._enter(S.READY);
    } else if (switchOn) {
      if (s === S.READY || s === S.ENABLED) this._enter(S.SWITCHED_ON);
    } else if (enable) {
      if (s === S.SWITCHED_ON || (s === S.QUICK_STOP && this._quickStopOption() >= 5)) this._enter(S.ENABLED);
    }
  }

  _quickStopOption() {
    return this.device.eds.getEntry(0x605a).value;
  }

  // 0x605A 1..4: brake, then switch on disabled; 5..8: brake and stay in quick stop active.
  _quickStop() {
    this._enter(S.QUICK_STOP);
    const option = this._quickStopOption();
    if (option >= 0 && option <= 4) setTimeout(() => this.state === S.QUICK_STOP && this._enter(S.DISABLED), 10);
  }

  _onModeWritten() {
    clearTimeout(this._modeTimer);
    // The display follows the mode once the drive has switched (EPOS4: not at once).
    this._modeTimer = setTimeout(() => {
      this.device.eds.getEntry(0x6061).value = this.device.eds.getEntry(0x6060).value;
    }, MODE_DISPLAY_LAG_MS);
  }

  // --- errors and supervision -----------------------------------------------------------
  _pushHistory(code) {
    const h = this.device.eds.getEntry(0x1003);
    for (let s = 8; s > 1; --s) h[s].raw = Buffer.from(h[s - 1].raw);
    const raw = Buffer.alloc(4);
    raw.writeUInt16LE(code, 0);
    h[1].raw = raw;
    h[0]._raw.writeUInt8(Math.min(h[0].value + 1, 8));
  }

  _clearHistory() {
    const h = this.device.eds.getEntry(0x1003);
    for (let s = 1; s <= 8; ++s) h[s].raw = Buffer.alloc(4);
    h[0]._raw.writeUInt8(0);
  }

  // An error with `register` bits (0x1001): EMCY, history, and a fault when `fault`.
  raiseError(code, { register = 0x01, fault = true, persist = false } = {}) {
    this.errorRegister = register;
    this.lastError = code;
    this.device.eds.setErrorRegister(register);
    this.device.eds.getEntry(0x603f).value = code;
    this._pushHistory(code);
    this.counters.emcys += 1;
    // Positional: node-canopen 6.2.1's write({ code, info }) loses the code (sends 0x0000).
    this.device.emcy.write(code, Buffer.alloc(5));
    this.errorCause = persist ? code : null;
    if (fault && this.state !== S.FAULT) {
      this._enter(S.FAULT_REACTION);
      this.appliedPermille = 0;
      setTimeout(() => this._enter(S.FAULT), 2);
    } else {
      this._writeStatusword();
    }
  }

  _onHeartbeatTimeout(node) {
    if (node !== this.hostWatched || !this._hostHeartbeatSeen) return;
    this.counters.heartbeatLosses += 1;
    const option = this.device.eds.getEntry(0x6007).value;
    this.raiseError(0x8130, { register: 0x11, fault: option === 1 });
    if (option === 2 && this.state !== S.FAULT && this.state !== S.FAULT_REACTION) this._enter(S.DISABLED);
    if (option === 3 && this.state === S.ENABLED) this._quickStop();
  }

  // node-canopen 6.2.1 keeps a consumer (and its timer) when 0x1016 is cleared or rewritten.
  _forgetHost() {
    for (const consumer of Object.values(this.device.nmt.consumers)) clearTimeout(consumer.timer);
    this.device.nmt.consumers = {};
    this.hostWatched = 0;
    this._hostHeartbeatSeen = false;
  }

  silence() {
    this.silent = true;
  }

  abortSdo(index, sub, code) {
    this.sdoAborts.set(`${index}:${sub}`, code >>> 0);
  }

  // --- the cycle ------------------------------------------------------------------------
  _periodSeconds() {
    const ip = this.device.eds.getEntry(0x60c2);
    return ip[1].value * 10 ** ip[2].value || 1e-3;
  }

  // On SYNC, before node-canopen sends the TPDOs: the command received since the previous SYNC
  // acts now (synchronous RPDO), the motor moves one period, the actual values are sampled.
  _onSync() {
    this.counters.syncs += 1;
    const eds = this.device.eds;
    this._applyControlword(eds.getEntry(0x6040).value);
    const on = this.state === S.ENABLED && eds.getEntry(0x6061).value === CST;
    const limit = eds.getEntry(0x6072).value;
    const target = eds.getEntry(0x6071).value;
    this.appliedPermille = on ? Math.max(-limit, Math.min(limit, target)) : 0;
    const dt = this._periodSeconds();
    const torque = (this.appliedPermille * RATED_TORQUE_NM) / 1000;
    // Implicit in the damping (c dt / J is far above 1 at 250 Hz), explicit in the torque.
    this.omega = (this.omega + (dt * torque) / this.inertia) / (1 + (dt * this.viscous) / this.inertia);
    this.theta += dt * this.omega;
    eds.getEntry(0x6064).value = Math.round((this.theta * COUNTS_PER_TURN) / (2 * Math.PI));
    const rpm = (this.omega * 60) / (2 * Math.PI);
    eds.getEntry(0x606c).value = Math.round(eds.getEntry(0x60a9).value >>> 0 === VELOCITY_MILLI_RPM ? rpm * 1000 : rpm);
    eds.getEntry(0x6077).value = this.appliedPermille;
    this._writeStatusword();
  }

  // For the tests: what the drive holds now.
  get statusword() {
    return this.device.eds.getEntry(0x6041).value;
  }
  value(index, sub = null) {
    const e = this.device.eds.getEntry(index);
    return (sub === null ? e : e[sub]).value;
  }
}

// Frames another device on the bus can act on: NMT, SYNC, EMCY and heartbeats. (A device ignores
// the others' PDOs and SDO answers; not handing them over saves node-canopen the work.)
function concernsOtherNodes(id) {
  return id === 0 || (id & 0x780) === 0x080 || (id & 0x780) === 0x700;
}

// One CAN bus joining a UDP tunnel (the host) and the devices on it: what a device sends goes to
// the host and to the other devices, as on a real bus.
export class CanSegment {
  constructor(bus) {
    this.bus = bus;
    this.devices = [];
    bus.on('frame', (f) => {
      for (const d of this.devices) d.receive(f);
    });
  }

  transmitterFor(index) {
    return (frame) => {
      this.bus.send(frame);
      if (!concernsOtherNodes(frame.id)) return;
      queueMicrotask(() => {
        this.devices.forEach((d, i) => i !== index && d.receive(frame));
      });
    };
  }

  add(options) {
    const index = this.devices.length;
    const device = new Epos4Device({ ...options, transmit: this.transmitterFor(index) });
    this.devices.push(device);
    return device;
  }
}
