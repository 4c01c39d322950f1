-- simcov schema, version 3: the plan's resolution beside the one achieved
-- on the true surfaces, when the agents were done, time in contact and
-- drones too close to geometry; the 'incomplete_coverage' end.
--
-- Rows stored before keep what they had: planned_delta_px_per_m and
-- agents_done_at_s are null (not recorded then; their mean_delta_px_per_m
-- keeps the meaning it had, the mean over the mission's captured groups,
-- not the area-weighted truth), collision_s and object_distance_violations
-- 0. Constant defaults: no table rewrite.

ALTER TABLE missions
  ADD COLUMN planned_delta_px_per_m     double precision,  -- px/m; null: nothing captured
  ADD COLUMN agents_done_at_s           double precision   -- simulated s; null: ended otherwise
    CHECK (agents_done_at_s >= 0),
  ADD COLUMN collision_s                double precision NOT NULL DEFAULT 0
    CHECK (collision_s >= 0),                              -- seconds in contact, summed
  ADD COLUMN object_distance_violations bigint NOT NULL DEFAULT 0
    CHECK (object_distance_violations >= 0);               -- drone < 3 m of geometry

ALTER TABLE missions DROP CONSTRAINT missions_status_check;
ALTER TABLE missions ADD CONSTRAINT missions_status_check
  CHECK (status IN ('completed', 'time_limit', 'incomplete_coverage', 'failed',
                    'interrupted'));
