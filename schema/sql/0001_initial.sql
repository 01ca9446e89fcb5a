-- 0001_initial: the first IOM store schema.
--
-- Applied by server/store at open, in one transaction together with
-- `PRAGMA user_version = 1`. Conventions:
--  * Timestamps are INTEGER milliseconds since the Unix epoch, taken from
--    the daemon's injected Clock.
--  * Procedures are TEXT holding a JSON array of op names.
--  * Enumerated columns (source, distillation, kind, state) are TEXT; the
--    typed API in server/store is the only writer and validates them, so a
--    new value needs no table rebuild.
--  * `task` columns are plain names, not foreign keys to `tasks`: the catalog
--    shipped in schema/tasks/ is loaded at start and need not be stored here.
--  * Log tables (encounters, recalls) outlive the instances they mention:
--    deleting an instance sets encounters.instance_id to NULL and leaves
--    recalls.instance_id as a historical value, so the audit trail and the
--    job queue stay intact while the instance, its keys, procedures and
--    history are forgotten.

PRAGMA application_id = 1229933873;  -- 'IOM1'

CREATE TABLE tasks (
  name       TEXT PRIMARY KEY NOT NULL,
  json       TEXT NOT NULL,
  updated_at INTEGER NOT NULL
);

CREATE TABLE instances (
  id         INTEGER PRIMARY KEY AUTOINCREMENT,
  label      TEXT,
  created_at INTEGER NOT NULL,
  updated_at INTEGER NOT NULL
);

-- Appearance key views: a descriptor (format owned by server/recog) per
-- view of an instance.
CREATE TABLE instance_keys (
  id           INTEGER PRIMARY KEY AUTOINCREMENT,
  instance_id  INTEGER NOT NULL REFERENCES instances(id) ON DELETE CASCADE,
  descriptor   BLOB NOT NULL,
  encounter_id INTEGER,
  created_at   INTEGER NOT NULL
);
CREATE INDEX instance_keys_by_instance ON instance_keys(instance_id, id);

-- The JPEG a key view was computed from (to show it, and to recompute
-- descriptors when the descriptor changes). A table of its own so that the
-- start-up scan of all descriptors does not page through images; no row
-- when a view was stored without one.
CREATE TABLE instance_key_images (
  key_id INTEGER PRIMARY KEY REFERENCES instance_keys(id) ON DELETE CASCADE,
  jpeg   BLOB NOT NULL
);

-- Explicit keys: a client object_key, a QR/fiducial payload. One key names
-- at most one instance.
CREATE TABLE explicit_keys (
  kind        TEXT NOT NULL,
  value       TEXT NOT NULL,
  instance_id INTEGER NOT NULL REFERENCES instances(id) ON DELETE CASCADE,
  created_at  INTEGER NOT NULL,
  PRIMARY KEY (kind, value)
) WITHOUT ROWID;
CREATE INDEX explicit_keys_by_instance ON explicit_keys(instance_id);

-- The current procedure per instance and task. `state` is the persisted
-- world state (JSON) for tasks whose variables persist between encounters,
-- or ''.
CREATE TABLE procedures (
  instance_id    INTEGER NOT NULL REFERENCES instances(id) ON DELETE CASCADE,
  task           TEXT NOT NULL,
  procedure      TEXT NOT NULL,
  source         TEXT NOT NULL,
  model          TEXT NOT NULL DEFAULT '',
  version        INTEGER NOT NULL,
  contradictions INTEGER NOT NULL DEFAULT 0,
  ambiguous      INTEGER NOT NULL DEFAULT 0,
  state          TEXT NOT NULL DEFAULT '',
  updated_at     INTEGER NOT NULL,
  PRIMARY KEY (instance_id, task)
) WITHOUT ROWID;
CREATE INDEX procedures_by_task ON procedures(task, instance_id);

-- Every change of a procedure, one row per version.
CREATE TABLE procedure_history (
  id           INTEGER PRIMARY KEY AUTOINCREMENT,
  instance_id  INTEGER NOT NULL REFERENCES instances(id) ON DELETE CASCADE,
  task         TEXT NOT NULL,
  version      INTEGER NOT NULL,
  procedure    TEXT NOT NULL,
  previous     TEXT,
  source       TEXT NOT NULL,
  model        TEXT NOT NULL DEFAULT '',
  reason       TEXT NOT NULL DEFAULT '',
  encounter_id INTEGER,
  created_at   INTEGER NOT NULL,
  UNIQUE (instance_id, task, version)
);

-- `body` is the posted encounter JSON without its images; the images are in
-- encounter_frames.
CREATE TABLE encounters (
  id              INTEGER PRIMARY KEY AUTOINCREMENT,
  idempotency_key TEXT UNIQUE,
  task            TEXT NOT NULL,
  robot_id        TEXT NOT NULL DEFAULT '',
  recall_id       INTEGER,
  instance_id     INTEGER REFERENCES instances(id) ON DELETE SET NULL,
  body            TEXT NOT NULL,
  distillation    TEXT NOT NULL,
  procedure       TEXT,
  detail          TEXT NOT NULL DEFAULT '',
  frame_count     INTEGER NOT NULL DEFAULT 0,
  created_at      INTEGER NOT NULL,
  updated_at      INTEGER NOT NULL
);
CREATE INDEX encounters_by_instance ON encounters(instance_id, task);

CREATE TABLE encounter_frames (
  encounter_id INTEGER NOT NULL REFERENCES encounters(id) ON DELETE CASCADE,
  idx          INTEGER NOT NULL,
  image        BLOB NOT NULL,
  PRIMARY KEY (encounter_id, idx)
);

CREATE TABLE recalls (
  id          INTEGER PRIMARY KEY AUTOINCREMENT,
  task        TEXT NOT NULL,
  robot_id    TEXT NOT NULL DEFAULT '',
  instance_id INTEGER,
  hit         INTEGER NOT NULL,
  kind        TEXT NOT NULL,
  procedure   TEXT NOT NULL,
  confidence  REAL NOT NULL,
  candidates  TEXT NOT NULL DEFAULT '[]',
  detail      TEXT NOT NULL DEFAULT '',
  created_at  INTEGER NOT NULL
);

-- The durable distillation queue.
CREATE TABLE jobs (
  id           INTEGER PRIMARY KEY AUTOINCREMENT,
  kind         TEXT NOT NULL,
  encounter_id INTEGER NOT NULL REFERENCES encounters(id) ON DELETE CASCADE,
  state        TEXT NOT NULL,
  attempts     INTEGER NOT NULL DEFAULT 0,
  next_run_at  INTEGER NOT NULL,
  last_error   TEXT NOT NULL DEFAULT '',
  created_at   INTEGER NOT NULL,
  updated_at   INTEGER NOT NULL
);
CREATE INDEX jobs_ready ON jobs(state, next_run_at, id);
CREATE INDEX jobs_by_encounter ON jobs(encounter_id, id);
