// The session CSV export (GET /api/sessions/{id}/export.csv, `krhr sessions export --csv`) as
// rows keyed by column name ("p_x [m]" -> p_x): numbers (an empty cell, a NaN logged, is null),
// the mode as text.
export function parseSessionCsv(text) {
  const lines = text.split('\n').filter((l) => l.length > 0);
  const names = lines[0].split(',').map((h) => h.replace(/ \[.*\]$/, ''));
  return lines.slice(1).map((line) => {
    const cells = line.split(',');
    const row = {};
    names.forEach((name, i) => {
      const cell = cells[i];
      row[name] = name === 'mode' ? cell : cell === '' ? null : Number(cell);
    });
    return row;
  });
}
