// An operator client of the station's own WebSocket protocol (/ws, schema/ws/): sends commands
// and resolves them with their ack (rejects with the server's error).
import WebSocket from 'ws';

export async function connectOperator(station) {
  const url = `${station.base.replace('http', 'ws')}/ws?token=${station.token}`;
  const ws = new WebSocket(url);
  const pending = new Map();
  let nextId = 1;
  let hello = null;
  let latest = null;
  ws.on('message', (data) => {
    const m = JSON.parse(data.toString());
    if (m.type === 'hello') hello = m;
    else if (m.type === 'state') latest = m;
    else if ((m.type === 'ack' || m.type === 'error') && pending.has(m.id)) {
      const { resolve, reject } = pending.get(m.id);
      pending.delete(m.id);
      if (m.type === 'ack') resolve(m);
      else reject(new Error(`${m.code}: ${m.message}`));
    }
  });
  await new Promise((resolve, reject) => {
    ws.once('open', resolve);
    ws.once('error', reject);
  });
  const deadline = Date.now() + 30000;
  while (!hello || !latest) {
    if (Date.now() > deadline) throw new Error('no hello and state from /ws within 30 s');
    await new Promise((r) => setTimeout(r, 20));
  }
  if (hello.role !== 'operator') throw new Error(`connected as ${hello.role}, not operator`);
  return {
    hello,
    state: () => latest,
    command(name, args = {}) {
      const id = nextId++;
      ws.send(JSON.stringify({ type: 'command', id, name, args }));
      return new Promise((resolve, reject) => {
        pending.set(id, { resolve, reject });
        setTimeout(() => {
          if (pending.delete(id)) reject(new Error(`no answer to ${name} within 30 s`));
        }, 30000);
      });
    },
    close: () => ws.close(),
  };
}

// Moves the simulated platform by hand in guide and changes a parameter twice, so that the
// session holds motion, mode changes and parameter changes.
export async function makeActivity(op) {
  const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
  const home = op.state().pose;
  await op.command('set_param', { name: 'guide_damping_linear', value: 8 });
  await op.command('set_mode', { mode: 'guide' });
  for (const [dx, dz] of [[0.02, 0], [0.02, 0.015], [-0.01, 0.01], [0, 0]]) {
    await op.command('sim_hand', { spring_to: { p: [home.p[0] + dx, home.p[1], home.p[2] + dz], quat_wxyz: home.quat_wxyz } });
    await sleep(400);
  }
  await op.command('sim_hand', { release: true });
  await op.command('set_mode', { mode: 'hold' });
  await op.command('set_param', { name: 'guide_damping_linear', value: 6 });
}
