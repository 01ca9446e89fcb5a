-- 0002_key_view_frames: key views from every frame of an encounter.
--
-- Every posted frame, not only the first, may become a key view of its
-- instance; the frames beyond what the answer needs are keyed after the
-- answer, by a "key_views" job on the durable queue.
--  * instance_keys.frame_index: which of the encounter's stored frames
--    (encounter_frames.idx) the view was computed from; NULL for views
--    stored before this migration (they came from the first frame) or not
--    taken from an encounter.
--  * jobs.progress: how far a job that works through an encounter's frames
--    has come, written in the same transaction as the work it counts, so a
--    job resumed after a crash neither repeats nor skips a frame.

ALTER TABLE instance_keys ADD COLUMN frame_index INTEGER;
ALTER TABLE jobs ADD COLUMN progress INTEGER NOT NULL DEFAULT 0;
