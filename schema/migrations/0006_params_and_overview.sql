-- krhr session store, version 6: live parameters that survive restarts, named parameter sets,
-- and a per-bucket summary of the samples that lets a long session open quickly.

-- The value in force of every live parameter changed at least once, kept by the session writer
-- in the transaction that records the change (the history is `param_changes`). At start the
-- station applies these values over its configuration (see the README, "Live parameters").
CREATE TABLE live_params (
  name TEXT PRIMARY KEY,
  value REAL NOT NULL,
  session_id INTEGER REFERENCES sessions (id) ON DELETE SET NULL,  -- where it was last changed
  t REAL,                                                          -- when, in that session
  role TEXT NOT NULL DEFAULT 'system' CHECK (role IN ('operator', 'viewer', 'system')),
  updated_at TEXT NOT NULL
) WITHOUT ROWID;

-- Named parameter sets that an operator saves, compares and loads (GET/PUT /api/param-sets).
-- A set may hold only some parameters; loading it changes only those.
CREATE TABLE param_sets (
  id INTEGER PRIMARY KEY,
  name TEXT NOT NULL UNIQUE CHECK (length(name) > 0),
  notes TEXT NOT NULL DEFAULT '',
  created_at TEXT NOT NULL,
  updated_at TEXT NOT NULL
);

CREATE TABLE param_set_values (
  set_id INTEGER NOT NULL REFERENCES param_sets (id) ON DELETE CASCADE,
  name TEXT NOT NULL,
  value REAL NOT NULL,
  PRIMARY KEY (set_id, name)
) WITHOUT ROWID;

-- Fixed time buckets of the stored samples (bucket = floor(t / width_s), width_s 0.25 s), each
-- with the extremes of every value column, written by the session writer with the samples. The
-- review reads these instead of every row when a range holds many buckets (min/max decimation
-- of the buckets). `extremes`: for each value column of the samples table in table order
-- (theta_1 .. compute_us), its minimum then its maximum as little-endian IEEE 754 doubles (NaN
-- when the bucket had no number), then one bit per column (LSB first): set when the minimum
-- came before the maximum. Sessions recorded before this version have none: they are read row
-- by row.
CREATE TABLE sample_overview (
  session_id INTEGER NOT NULL REFERENCES sessions (id) ON DELETE CASCADE,
  bucket INTEGER NOT NULL,
  t_first REAL NOT NULL,
  t_last REAL NOT NULL,
  rows INTEGER NOT NULL CHECK (rows > 0),
  mode_first TEXT NOT NULL,
  mode_last TEXT NOT NULL,
  extremes BLOB NOT NULL,
  PRIMARY KEY (session_id, bucket)
) WITHOUT ROWID;
