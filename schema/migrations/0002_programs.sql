-- krhr session store, version 2: taught programs (named waypoint lists).

CREATE TABLE programs (
  id INTEGER PRIMARY KEY,
  name TEXT NOT NULL UNIQUE CHECK (length(name) > 0),
  created_at TEXT NOT NULL,
  updated_at TEXT NOT NULL
);

CREATE TABLE waypoints (
  program_id INTEGER NOT NULL REFERENCES programs (id) ON DELETE CASCADE,
  idx INTEGER NOT NULL CHECK (idx >= 0),
  p_x REAL NOT NULL, p_y REAL NOT NULL, p_z REAL NOT NULL,
  q_w REAL NOT NULL, q_x REAL NOT NULL, q_y REAL NOT NULL, q_z REAL NOT NULL,
  gripper_opening REAL NOT NULL,
  dwell_s REAL NOT NULL DEFAULT 0 CHECK (dwell_s >= 0),
  speed_m_s REAL CHECK (speed_m_s > 0),       -- NULL = the program's default speed
  PRIMARY KEY (program_id, idx)
) WITHOUT ROWID;
