// The session store's banner under the header: shown while logging is stopped (full disk, the
// free-space watermark) with the reason, and after samples were lost, with the count. The robot
// is not affected by either; the banner says so. Reads `store` of GET /api/status every 3 s.
import { esc } from './dom.mjs';
import { get } from './rest.mjs';

const PERIOD_MS = 3000;

function mib(bytes) {
  return `${(bytes / 1048576).toFixed(1)} MiB`;
}

export function setupStoreBanner() {
  const banner = document.createElement('div');
  banner.id = 'banner-store';
  banner.className = 'banner fault';
  banner.hidden = true;
  const fault = document.querySelector('#banner-fault');
  if (fault) fault.after(banner);
  else document.body.prepend(banner);

  const show = (store) => {
    if (!store) {
      banner.hidden = true;
      return;
    }
    if (!store.logging) {
      banner.innerHTML = `<b>Logging stopped${store.stopped_at != null ? ` at t = ${esc(store.stopped_at.toFixed(1))} s` : ''}:</b> ` +
        `${esc(store.stop_reason ?? 'the session store cannot write')}. ${esc(store.rows_lost)} rows not recorded so far ` +
        `(${esc(mib(store.room_bytes))} left). The robot is not affected; free disk space (or delete old sessions) to resume.`;
      banner.hidden = false;
    } else if (store.rows_lost > 0) {
      banner.innerHTML = `<b>Session log incomplete:</b> ${esc(store.rows_lost)} rows were not recorded ` +
        '(see the data_gap events of the session). Logging works again.';
      banner.hidden = false;
    } else {
      banner.hidden = true;
    }
  };

  const poll = async () => {
    if (!document.hidden) {
      try {
        show((await get('/api/status')).store);
      } catch {
        // Offline: the connection banner says so.
      }
    }
    setTimeout(poll, PERIOD_MS);
  };
  poll();
}
