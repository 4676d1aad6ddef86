// cannelloni UDP format version 2, written here from the format description (header: version,
// op code, sequence number, frame count big-endian; per frame: can_id big-endian with the
// EFF/RTR/ERR flags of linux/can.h, len, data), independently of krhr's C++ codec.
export const VERSION = 2;
export const OP_DATA = 0;
const EFF = 0x80000000;
const RTR = 0x40000000;
const ERR = 0x20000000;
const FD = 0x80;

// frames: [{ id, data: Buffer, rtr }] (classic, 11-bit identifiers).
export function encode(seq, frames) {
  let size = 5;
  for (const f of frames) size += 5 + (f.rtr ? 0 : f.data.length);
  const out = Buffer.alloc(size);
  out[0] = VERSION;
  out[1] = OP_DATA;
  out[2] = seq & 0xff;
  out.writeUInt16BE(frames.length, 3);
  let at = 5;
  for (const f of frames) {
    if (f.id > 0x7ff || (!f.rtr && f.data.length > 8)) throw new Error(`frame not encodable: ${JSON.stringify(f)}`);
    out.writeUInt32BE((f.id | (f.rtr ? RTR : 0)) >>> 0, at);
    out[at + 4] = f.rtr ? (f.dlc ?? 0) : f.data.length;
    at += 5;
    if (!f.rtr) {
      f.data.copy(out, at);
      at += f.data.length;
    }
  }
  return out;
}

// Returns { seq, frames: [{ id, data, rtr, kind }] }; kind is 'standard', 'extended',
// 'error' or 'fd'. Throws for a malformed packet.
export function decode(buf) {
  if (buf.length < 5) throw new Error('packet shorter than its header');
  if (buf[0] !== VERSION) throw new Error(`version ${buf[0]}`);
  if (buf[1] !== OP_DATA) throw new Error(`op code ${buf[1]}`);
  const seq = buf[2];
  const count = buf.readUInt16BE(3);
  const frames = [];
  let at = 5;
  for (let i = 0; i < count; ++i) {
    if (at + 5 > buf.length) throw new Error('truncated frame header');
    const rawId = buf.readUInt32BE(at);
    let len = buf[at + 4];
    at += 5;
    const fd = (len & FD) !== 0;
    len &= ~FD;
    if (fd) at += 1;
    const rtr = (rawId & RTR) !== 0;
    const dataLength = rtr ? 0 : len;
    if (at + dataLength > buf.length) throw new Error('truncated frame data');
    const data = Buffer.from(buf.subarray(at, at + dataLength));
    at += dataLength;
    let kind = 'standard';
    if (rawId & ERR) kind = 'error';
    else if (rawId & EFF) kind = 'extended';
    else if (fd) kind = 'fd';
    frames.push({ id: kind === 'standard' ? rawId & 0x7ff : rawId & 0x1fffffff, data, rtr, dlc: len, kind });
  }
  if (at !== buf.length) throw new Error('bytes after the announced frames');
  return { seq, frames };
}
