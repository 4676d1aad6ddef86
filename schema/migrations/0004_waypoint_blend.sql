-- krhr session store, version 4: a blend radius per waypoint. Playback passes by a waypoint
-- within this radius instead of stopping at it; NULL = stop at it.

ALTER TABLE waypoints ADD COLUMN blend_m REAL CHECK (blend_m >= 0);
