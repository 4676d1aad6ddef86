// Reads an MCAP file twice with @mcap/core — the indexed reader (footer, summary and its CRC,
// chunk indexes, message indexes, chunk CRCs) and the stream reader (every record in file order,
// chunk CRCs) — checks what neither reader checks itself (the data section CRC, the summary
// offsets, the message indexes' counts), and returns the file's channels, messages and metadata.
import { McapIndexedReader, McapStreamReader } from '@mcap/core';
import { decompress } from 'fzstd';
import { crc32 } from 'node:zlib';
import { check } from '../../browser/lib/check.mjs';

const decompressHandlers = {
  zstd: (buffer, decompressedSize) => decompress(buffer, new Uint8Array(Number(decompressedSize))),
};

const u64 = (view, at) => view.getBigUint64(at, true);

// Opcodes and byte length of the records in bytes[start, start + length).
function recordsIn(bytes, start, length) {
  const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  const out = [];
  let at = Number(start);
  const end = Number(start + length);
  while (at < end) {
    const op = view.getUint8(at);
    const size = Number(u64(view, at + 1));
    out.push({ op, at, size });
    at += 9 + size;
  }
  if (at !== end) throw new Error(`summary group records end at ${at}, not ${end}`);
  return out;
}

export async function readMcap(bytes, label) {
  const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  const readable = {
    size: async () => BigInt(bytes.byteLength),
    read: async (offset, length) => bytes.subarray(Number(offset), Number(offset + length)),
  };
  const indexed = await McapIndexedReader.Initialize({ readable, decompressHandlers });
  check(indexed.footer.summaryCrc !== 0, `${label}: the indexed reader validated the summary CRC`);
  check(indexed.dataSectionCrc === crc32(bytes.subarray(0, Number(indexed.dataEndOffset))),
    `${label}: the data section CRC is the CRC-32 of every byte before Data End`,
    `0x${indexed.dataSectionCrc.toString(16)}`);

  // Summary offsets point at groups of records of their opcode.
  for (const [opcode, offset] of indexed.summaryOffsetsByOpcode) {
    const records = recordsIn(bytes, offset.groupStart, offset.groupLength);
    if (!records.every((r) => r.op === opcode)) throw new Error(`${label}: summary group 0x${opcode.toString(16)} holds other records`);
  }
  check(indexed.summaryOffsetsByOpcode.size >= 4, `${label}: summary offsets for schemas, channels, statistics, chunk indexes`,
    [...indexed.summaryOffsetsByOpcode.keys()].map((o) => `0x${o.toString(16)}`).join(' '));

  const channels = [...indexed.channelsById.values()].map((c) => {
    const s = indexed.schemasById.get(c.schemaId);
    return { id: c.id, topic: c.topic, encoding: c.messageEncoding, schemaName: s?.name,
      schemaEncoding: s?.encoding, schema: s ? new TextDecoder().decode(s.data) : undefined };
  });
  const topicOf = new Map(channels.map((c) => [c.id, c.topic]));

  // Message indexes after each chunk: one per channel, their entries counting every message.
  const indexedCounts = new Map();
  for (const ci of indexed.chunkIndexes) {
    for (const [channelId, at] of ci.messageIndexOffsets) {
      const o = Number(at);
      if (view.getUint8(o) !== 0x07 || view.getUint16(o + 9, true) !== channelId) {
        throw new Error(`${label}: no message index of channel ${channelId} at ${o}`);
      }
      const entries = view.getUint32(o + 11, true) / 16;
      indexedCounts.set(channelId, (indexedCounts.get(channelId) ?? 0) + entries);
    }
  }

  const byTopic = new Map(channels.map((c) => [c.topic, []]));
  for await (const m of indexed.readMessages()) {
    byTopic.get(topicOf.get(m.channelId)).push({
      logTime: m.logTime, publishTime: m.publishTime, sequence: m.sequence,
      json: JSON.parse(new TextDecoder().decode(m.data)),
    });
  }
  const stats = indexed.statistics;
  let total = 0;
  for (const c of channels) {
    const n = byTopic.get(c.topic).length;
    total += n;
    const counted = Number(stats.channelMessageCounts.get(c.id) ?? 0n);
    if (counted !== n || (indexedCounts.get(c.id) ?? 0) !== n) {
      throw new Error(`${label}: ${c.topic}: ${n} messages read, ${counted} in the statistics, ${indexedCounts.get(c.id)} in the message indexes`);
    }
  }
  check(Number(stats.messageCount) === total, `${label}: the indexed reader read every message the statistics count`,
    `${total} messages in ${indexed.chunkIndexes.length} chunks, ${bytes.byteLength} bytes`);

  const metadata = new Map();
  for await (const m of indexed.readMetadata()) metadata.set(m.name, m.metadata);

  // The stream reader: the same messages, in file order, every chunk CRC checked again.
  const stream = new McapStreamReader({ decompressHandlers, validateCrcs: true });
  const streamed = new Map();
  const kinds = new Set();
  for (let at = 0; at < bytes.byteLength; at += 65536) {
    stream.append(bytes.subarray(at, Math.min(bytes.byteLength, at + 65536)));
    for (let r; (r = stream.nextRecord());) {
      kinds.add(r.type);
      if (r.type === 'Message') streamed.set(r.channelId, (streamed.get(r.channelId) ?? 0) + 1);
    }
  }
  check(stream.done(), `${label}: the stream reader reached the footer and the closing magic`,
    [...kinds].join(', '));
  for (const c of channels) {
    if ((streamed.get(c.id) ?? 0) !== byTopic.get(c.topic).length) {
      throw new Error(`${label}: ${c.topic}: stream reader ${streamed.get(c.id)} vs indexed ${byTopic.get(c.topic).length}`);
    }
  }
  check(true, `${label}: the stream reader read the same messages`);
  return { channels, byTopic, metadata, statistics: stats, header: indexed.header };
}
