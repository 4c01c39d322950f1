-- simcov schema, version 2: indexes for listing missions page by page.
-- Query side only; no table changes.

-- A study's missions in id order (the dashboard's and `missions list`'s
-- newest-first pages of one study, and their count), index-only.
CREATE INDEX missions_study_id_idx ON missions (study_id, id);
