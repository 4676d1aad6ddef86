// Number and time formatting for readouts (display only).

export const mm = (m, digits = 1) => (Number.isFinite(m) ? (m * 1000).toFixed(digits) : '–');
export const deg = (rad, digits = 1) => (Number.isFinite(rad) ? ((rad * 180) / Math.PI).toFixed(digits) : '–');
export const fixed = (x, digits = 3) => (Number.isFinite(x) ? x.toFixed(digits) : '–');
export const pct = (fraction, digits = 1) => (Number.isFinite(fraction) ? (fraction * 100).toFixed(digits) + ' %' : '–');

// Roll-pitch-yaw (Z-Y-X Tait-Bryan: R = Rz(yaw) Ry(pitch) Rx(roll)) of a unit quaternion, radians.
export function rpyOfQuat([w, x, y, z]) {
  const roll = Math.atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y));
  const pitch = Math.asin(Math.max(-1, Math.min(1, 2 * (w * y - z * x))));
  const yaw = Math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z));
  return [roll, pitch, yaw];
}

// A value shown with a precision that suits its range.
export function paramText(value, min, max) {
  if (!Number.isFinite(value)) return '–';
  const span = Math.abs(max - min) || Math.abs(value) || 1;
  const digits = Math.max(0, Math.min(6, 3 - Math.floor(Math.log10(span))));
  return String(Number(value.toFixed(digits)));
}

export function duration(seconds) {
  if (!Number.isFinite(seconds)) return '–';
  const s = Math.round(seconds);
  const h = Math.floor(s / 3600);
  const m = Math.floor((s % 3600) / 60);
  const r = s % 60;
  return h ? `${h} h ${String(m).padStart(2, '0')} min` : m ? `${m} min ${String(r).padStart(2, '0')} s` : `${r} s`;
}

export function dateTime(iso) {
  if (!iso) return '–';
  const d = new Date(iso);
  if (Number.isNaN(d.getTime())) return String(iso);
  return d.toLocaleString(undefined, { year: 'numeric', month: '2-digit', day: '2-digit',
                                       hour: '2-digit', minute: '2-digit', second: '2-digit' });
}
