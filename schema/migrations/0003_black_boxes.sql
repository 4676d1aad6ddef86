-- krhr session store, version 3: fault black boxes, the last ~2 s before each fault at full rate.

CREATE TABLE black_boxes (
  id INTEGER PRIMARY KEY,
  session_id INTEGER NOT NULL REFERENCES sessions (id) ON DELETE CASCADE,
  t_fault REAL NOT NULL,
  fault_code INTEGER NOT NULL,
  fault_text TEXT NOT NULL DEFAULT ''
);
CREATE INDEX black_boxes_session ON black_boxes (session_id, t_fault);

-- The columns of `samples`, with the black box in place of the session.
CREATE TABLE black_box_samples (
  black_box_id INTEGER NOT NULL REFERENCES black_boxes (id) ON DELETE CASCADE,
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
CREATE INDEX black_box_samples_box_t ON black_box_samples (black_box_id, t);
