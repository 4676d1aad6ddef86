-- krhr session store, version 5: reserved for a change made on another branch (issue 13);
-- this file only keeps the numbering without gaps and is replaced by that change when the
-- branches are merged. It changes nothing.
SELECT 1;
