// Foxglove WebSocket clients of the station's /foxglove stream: @foxglove/ws-protocol's
// FoxgloveClient over the `ws` package (node 20 has no WebSocket of its own).
import wsProtocol from '@foxglove/ws-protocol'; // CommonJS: no named exports in node

import WebSocket from 'ws';

const { FoxgloveClient } = wsProtocol;

export const foxgloveUrl = (station) => `${station.base.replace('http', 'ws')}/foxglove`;

// Connects, waits for Server Info and the advertisement; counts and keeps what arrives.
export async function connectFoxglove(station, { keep = 50 } = {}) {
  const ws = new WebSocket(foxgloveUrl(station), [FoxgloveClient.SUPPORTED_SUBPROTOCOL]);
  const client = new FoxgloveClient({ ws });
  const c = {
    ws, client, serverInfo: null, channels: [], statuses: [],
    byChannel: new Map(), // channel id -> { count, last: [{timestamp, json}] }
    bySubscription: new Map(), // subscription id -> channel id
    total: 0,
  };
  client.on('serverInfo', (info) => { c.serverInfo = info; });
  client.on('advertise', (channels) => { c.channels.push(...channels); });
  client.on('status', (s) => { c.statuses.push(s); });
  client.on('message', ({ subscriptionId, timestamp, data }) => {
    const channelId = c.bySubscription.get(subscriptionId);
    const entry = c.byChannel.get(channelId) ?? { count: 0, last: [], first: null };
    entry.count += 1;
    c.total += 1;
    const json = JSON.parse(new TextDecoder().decode(data));
    const m = { timestamp, json, at: performance.now() };
    entry.first ??= m;
    entry.last.push(m);
    if (entry.last.length > keep) entry.last.shift();
    c.byChannel.set(channelId, entry);
  });
  await new Promise((resolve, reject) => {
    client.on('open', resolve);
    client.on('error', reject);
  });
  const deadline = Date.now() + 30000;
  while (!c.serverInfo || c.channels.length === 0) {
    if (Date.now() > deadline) throw new Error('no serverInfo and advertise within 30 s');
    await new Promise((r) => setTimeout(r, 20));
  }
  c.subscribeAll = () => {
    for (const ch of c.channels) c.bySubscription.set(client.subscribe(ch.id), ch.id);
  };
  c.unsubscribeAll = () => {
    for (const id of c.bySubscription.keys()) client.unsubscribe(id);
  };
  c.channel = (topic) => c.channels.find((ch) => ch.topic === topic);
  c.count = (topic) => c.byChannel.get(c.channel(topic).id)?.count ?? 0;
  c.latest = (topic) => c.byChannel.get(c.channel(topic).id)?.last.at(-1);
  c.close = () => client.close();
  return c;
}

// The HTTP status of a refused WebSocket upgrade (or 101 when it was accepted).
export function upgradeStatus(url, { protocols = [FoxgloveClient.SUPPORTED_SUBPROTOCOL], headers = {} } = {}) {
  return new Promise((resolve) => {
    const ws = new WebSocket(url, protocols, { headers });
    ws.on('unexpected-response', (_req, res) => { resolve(res.statusCode); ws.terminate(); });
    ws.on('open', () => { resolve(101); ws.close(); });
    ws.on('error', () => {});
  });
}
