-- krhr session store, version 5: how the logging of a session went. A station that lost
-- samples (a full disk, a full ring, failed commits) says so in the session it closes.

ALTER TABLE sessions ADD COLUMN samples_lost INTEGER NOT NULL DEFAULT 0;  -- never stored
ALTER TABLE sessions ADD COLUMN end_detail TEXT NOT NULL DEFAULT '';      -- e.g. why logging stopped
