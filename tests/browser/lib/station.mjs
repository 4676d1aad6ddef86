// Starts `krhr --sim` on a free port with a fresh database and returns its URL and token. Its
// --duration only ends a station a crashed test left behind: stop() ends it; a scenario on a
// loaded machine may take minutes.
import { spawn } from 'node:child_process';
import { mkdtempSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';

const URL_LINE = /krhr: operator station at (https?:\/\/\S+)/;

export async function startStation(krhr, { duration = 900, extraArgs = [], web = null, port = 0, db = null } = {}) {
  const dir = mkdtempSync(join(tmpdir(), 'krhr-browser-'));
  db ??= join(dir, 'session.db');
  const args = ['--sim', '--port', String(port), '--db', db, '--duration', String(duration), ...extraArgs];
  if (web) args.push('--web', web);
  const child = spawn(krhr, args, { stdio: ['ignore', 'pipe', 'pipe'] });
  let output = '';
  const printed = await new Promise((resolve, reject) => {
    const timer = setTimeout(() => reject(new Error(`krhr printed no URL within 60 s:\n${output}`)), 60000);
    const onData = (chunk) => {
      output += chunk;
      const m = URL_LINE.exec(output);
      if (m) {
        clearTimeout(timer);
        resolve(m[1]);
      }
    };
    child.stdout.setEncoding('utf8').on('data', onData);
    child.stderr.setEncoding('utf8').on('data', onData);
    child.on('exit', (code) => { clearTimeout(timer); reject(new Error(`krhr exited (${code}) before printing its URL:\n${output}`)); });
  });
  const parsed = new URL(printed);
  // A token given on the command line is not printed: taken from the arguments.
  const given = extraArgs.indexOf('--token');
  const token = parsed.searchParams.get('token') ?? (given >= 0 ? extraArgs[given + 1] : null);
  const base = `${parsed.protocol}//${parsed.host}`;
  const url = parsed.searchParams.has('token') || !token ? printed : `${base}/?token=${token}`;
  return {
    url, token, base, db, dir, child,
    output: () => output,
    // REST helper: JSON, with the operator token when asked.
    async api(method, path, { body, auth = false } = {}) {
      const headers = {};
      if (auth) headers.Authorization = `Bearer ${token}`;
      if (body !== undefined) headers['Content-Type'] = 'application/json';
      const res = await fetch(base + path, { method, headers, body: body === undefined ? undefined : JSON.stringify(body) });
      const text = await res.text();
      let json = null;
      try { json = JSON.parse(text); } catch { /* not JSON */ }
      return { status: res.status, json, text };
    },
    port: Number(parsed.port),
    // keep: leave the database (and its folder) for a station started on it next.
    async stop({ keep = false } = {}) {
      if (child.exitCode === null) {
        child.kill('SIGTERM');
        await new Promise((resolve) => {
          const t = setTimeout(() => { child.kill('SIGKILL'); resolve(); }, 5000);
          child.on('exit', () => { clearTimeout(t); resolve(); });
        });
      }
      if (!keep) rmSync(dir, { recursive: true, force: true });
    },
  };
}
