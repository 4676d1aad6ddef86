// Runs a krhr process (the station, sim-drives, drives scan/check) for a test: collects its
// output, waits for lines, talks REST to a station, ends it with a signal.
import { execFileSync, spawn } from 'node:child_process';

const URL_LINE = /krhr: operator station at (http:\/\/\S+)/;

export class KrhrProcess {
  constructor(binary, args, { label = 'krhr' } = {}) {
    this.label = label;
    this.args = args;
    this.out = '';
    this.child = spawn(binary, args, { stdio: ['ignore', 'pipe', 'pipe'] });
    this.child.stdout.setEncoding('utf8').on('data', (c) => { this.out += c; });
    this.child.stderr.setEncoding('utf8').on('data', (c) => { this.out += c; });
    this.exited = new Promise((resolve) => {
      this.child.on('exit', (code, signal) => resolve(code ?? (signal ? 128 : 1)));
    });
    this.exitCode = null;
    this.exited.then((c) => { this.exitCode = c; });
  }

  output() {
    return this.out;
  }

  // Resolves with the first match of `pattern` in the output; rejects when the process exits
  // or `timeoutMs` passes first.
  waitFor(pattern, timeoutMs = 60000) {
    return new Promise((resolve, reject) => {
      const started = Date.now();
      const poll = () => {
        const m = pattern.exec(this.out);
        if (m) return resolve(m);
        if (this.exitCode !== null) return reject(new Error(`${this.label} exited (${this.exitCode}) before printing ${pattern}:\n${this.tail()}`));
        if (Date.now() - started > timeoutMs) return reject(new Error(`${this.label} printed no ${pattern} within ${timeoutMs} ms:\n${this.tail()}`));
        setTimeout(poll, 50);
      };
      poll();
    });
  }

  tail(n = 4000) {
    return this.out.slice(-n);
  }

  // For a station: its URL (from the output), then REST calls.
  async station(timeoutMs = 60000) {
    const m = await this.waitFor(URL_LINE, timeoutMs);
    const url = new URL(m[1]);
    this.base = `${url.protocol}//${url.host}`;
    this.token = url.searchParams.get('token');
    const session = /krhr: session (\d+) recorded/.exec(this.out);
    this.session = session ? Number(session[1]) : null;
    return this;
  }

  async api(path) {
    const res = await fetch(this.base + path);
    return res.json();
  }

  // Waits (polling, up to `timeoutMs`) until the station is in fault and the session's events
  // hold the fault; returns { status, events }.
  async fault(timeoutMs = 20000) {
    const end = Date.now() + timeoutMs;
    for (;;) {
      const status = await this.api('/api/status');
      if (status.mode === 'fault') {
        const { events } = await this.api(`/api/sessions/${this.session}/events`);
        if (events.some((e) => e.kind === 'fault')) return { status, events };
      }
      if (Date.now() > end) throw new Error(`FAILED: no fault within ${timeoutMs} ms (mode ${status.mode})`);
      await new Promise((r) => setTimeout(r, 100));
    }
  }

  async stop(signal = 'SIGTERM', timeoutMs = 30000) {
    if (this.exitCode === null) {
      this.child.kill(signal);
      const timer = setTimeout(() => this.child.kill('SIGKILL'), timeoutMs);
      await this.exited;
      clearTimeout(timer);
    }
    return this.exitCode;
  }
}

// `--can` list for krhr's side of the tunnels: frames to the test's ports, received on krhr's.
export function canList(testPorts, krhrPorts) {
  return testPorts.map((p, i) => `udp://127.0.0.1:${p}?local=${krhrPorts[i]}`).join(',');
}

// A krhr that could not bind its local port (another process took the free port we found):
// the caller picks new ports and starts again.
export function lostItsPort(output) {
  return /bind to local port \d+: Address already in use/.test(output);
}

// True for a sanitizer build of krhr (`krhr --version` says so): instrumented code does not keep
// 1 kHz (an AddressSanitizer station took 1-1.5 ms a cycle, sim-drives as much), so the
// tests that need the rate of the real binary run such a build slower.
export function sanitizerBuild(binary) {
  return /sanitizer build/.test(execFileSync(binary, ['--version'], { encoding: 'utf8' }));
}
