// One CAN bus tunnelled over UDP (cannelloni format): a socket on a loopback port that talks to
// one peer (krhr). Each frame sent is one datagram; frames received are emitted as 'frame'.
import dgram from 'node:dgram';
import { EventEmitter } from 'node:events';
import { decode, encode } from './cannelloni.mjs';

export class UdpBus extends EventEmitter {
  constructor(name, socket, remotePort) {
    super();
    this.name = name;
    this.socket = socket;
    this.remotePort = remotePort;
    this.seq = 0;
    this.expectedSeq = null;
    this.counters = { sent: 0, received: 0, malformed: 0, missing: 0, foreign: 0 };
    socket.on('message', (msg, rinfo) => this._onMessage(msg, rinfo));
  }

  // Binds localPort (0: any) on 127.0.0.1; frames go to remotePort.
  static open(name, localPort, remotePort) {
    return new Promise((resolve, reject) => {
      const socket = dgram.createSocket({ type: 'udp4', recvBufferSize: 4 << 20 });
      socket.once('error', reject);
      socket.bind(localPort, '127.0.0.1', () => {
        socket.removeListener('error', reject);
        socket.on('error', () => {}); // ICMP unreachable while the peer is not up yet
        resolve(new UdpBus(name, socket, remotePort));
      });
    });
  }

  get localPort() {
    return this.socket.address().port;
  }

  send(frame) {
    const packet = encode(this.seq, [frame]);
    this.seq = (this.seq + 1) & 0xff;
    this.counters.sent += 1;
    this.socket.send(packet, this.remotePort, '127.0.0.1');
  }

  _onMessage(msg, rinfo) {
    if (rinfo.address !== '127.0.0.1' || rinfo.port !== this.remotePort) {
      this.counters.foreign += 1;
      return;
    }
    let packet;
    try {
      packet = decode(msg);
    } catch {
      this.counters.malformed += 1;
      return;
    }
    if (this.expectedSeq !== null && packet.seq !== this.expectedSeq) {
      this.counters.missing += (packet.seq - this.expectedSeq) & 0xff;
    }
    this.expectedSeq = (packet.seq + 1) & 0xff;
    for (const f of packet.frames) {
      if (f.kind !== 'standard') continue;
      this.counters.received += 1;
      this.emit('frame', f);
    }
  }

  close() {
    return new Promise((resolve) => this.socket.close(resolve));
  }
}

// Loopback UDP ports that were free a moment ago (all distinct).
export async function freeUdpPorts(n) {
  const sockets = [];
  for (let i = 0; i < n; ++i) {
    const s = dgram.createSocket('udp4');
    await new Promise((resolve) => s.bind(0, '127.0.0.1', resolve));
    sockets.push(s);
  }
  const ports = sockets.map((s) => s.address().port);
  await Promise.all(sockets.map((s) => new Promise((resolve) => s.close(resolve))));
  return ports;
}
