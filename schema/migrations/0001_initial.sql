-- krhr session store, version 1: sessions, their samples, events and parameter changes.
-- Times: `started_at`/`ended_at` are ISO-8601 UTC text ("2024-05-01T12:00:00.000Z"); every `t`
-- is seconds since the session started. Values in SI units and radians. A NULL value column is a
-- value that was not a number (NaN) when it was logged.

CREATE TABLE sessions (
  id INTEGER PRIMARY KEY,
  started_at TEXT NOT NULL,
  ended_at TEXT,
  end_reason TEXT CHECK (end_reason IN ('stopped', 'fault_exit', 'crashed')),
  software_version TEXT NOT NULL,
  config_json TEXT NOT NULL DEFAULT '{}',
  notes TEXT NOT NULL DEFAULT '',
  sample_rate_hz REAL NOT NULL,
  log_hz REAL,                                -- decimation to disk; 0 = every cycle
  host TEXT NOT NULL DEFAULT '',
  sample_count INTEGER NOT NULL DEFAULT 0,    -- kept by the writer, in the same transactions
  last_t REAL,                                -- time of the last sample written
  CHECK ((end_reason IS NULL) = (ended_at IS NULL))
);

CREATE TABLE samples (
  session_id INTEGER NOT NULL REFERENCES sessions (id) ON DELETE CASCADE,
  t REAL NOT NULL,
  seq INTEGER NOT NULL,
  mode TEXT NOT NULL,
  theta_1 REAL, theta_2 REAL, theta_3 REAL, theta_4 REAL, theta_5 REAL,
  theta_6 REAL, theta_7 REAL, theta_8 REAL, theta_9 REAL,
  theta_dot_1 REAL, theta_dot_2 REAL, theta_dot_3 REAL, theta_dot_4 REAL, theta_dot_5 REAL,
  theta_dot_6 REAL, theta_dot_7 REAL, theta_dot_8 REAL, theta_dot_9 REAL,
  torque_1 REAL, torque_2 REAL, torque_3 REAL, torque_4 REAL, torque_5 REAL,
  torque_6 REAL, torque_7 REAL, torque_8 REAL, torque_9 REAL,
  p_x REAL, p_y REAL, p_z REAL,
  q_w REAL, q_x REAL, q_y REAL, q_z REAL,
  gripper_opening REAL, gripper_offset REAL,
  beta_1 REAL, beta_2 REAL, beta_3 REAL,
  platform_inv_cond REAL, platform_sigma_min REAL,
  leg1_I1 REAL, leg1_I2 REAL, leg1_I3 REAL, leg1_II REAL,
  leg2_I1 REAL, leg2_I2 REAL, leg2_I3 REAL, leg2_II REAL,
  leg3_I1 REAL, leg3_I2 REAL, leg3_I3 REAL, leg3_II REAL,
  latency_us REAL, compute_us REAL
);
-- A rowid table: rows of ~550 bytes are too wide for a WITHOUT ROWID b-tree to pay off
-- (measured: no smaller on disk, ~15 % slower to insert).
CREATE INDEX samples_session_t ON samples (session_id, t);

CREATE TABLE events (
  id INTEGER PRIMARY KEY,
  session_id INTEGER NOT NULL REFERENCES sessions (id) ON DELETE CASCADE,
  t REAL NOT NULL,
  kind TEXT NOT NULL,
  code INTEGER NOT NULL DEFAULT 0,
  detail INTEGER NOT NULL DEFAULT 0,
  name TEXT NOT NULL DEFAULT '',
  text TEXT NOT NULL DEFAULT '',
  role TEXT NOT NULL DEFAULT 'system' CHECK (role IN ('operator', 'viewer', 'system')),
  old_value REAL,
  new_value REAL
);
CREATE INDEX events_session_t ON events (session_id, t);

CREATE TABLE param_changes (
  id INTEGER PRIMARY KEY,
  session_id INTEGER NOT NULL REFERENCES sessions (id) ON DELETE CASCADE,
  t REAL NOT NULL,
  name TEXT NOT NULL,
  old_value REAL,
  new_value REAL,
  unit TEXT NOT NULL DEFAULT '',
  role TEXT NOT NULL CHECK (role IN ('operator', 'viewer', 'system'))
);
CREATE INDEX param_changes_session_t ON param_changes (session_id, t);
