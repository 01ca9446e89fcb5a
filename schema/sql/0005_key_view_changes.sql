-- 0005_key_view_changes: per-row change information, so a replica can
-- follow the writes of the others (docs/operations.md#fleet).
--
-- 0004's single counter says THAT instances or key views changed; this
-- says WHICH: every insert or replace of a key view records the seq it got
-- in instance_keys.change_seq, and every delete of a key view or an
-- instance (cascades included) leaves a tombstone with its seq. A reader
-- asks for the changes after the seq it last applied
-- (ReadTxn::KeyViewChangesSince). The 0004 triggers on instance_keys are
-- replaced by ones that bump the counter AND record the seq, so the order
-- of the two never depends on the trigger order. Tombstones are not
-- pruned; each is three integers.

ALTER TABLE instance_keys ADD COLUMN change_seq INTEGER NOT NULL DEFAULT 0;
CREATE INDEX instance_keys_by_change_seq ON instance_keys(change_seq);

CREATE TABLE key_view_tombstones (
  seq         INTEGER PRIMARY KEY,
  key_view_id INTEGER,           -- NULL: the instance itself was deleted
  instance_id INTEGER NOT NULL
);

DROP TRIGGER key_view_seq_key_insert;
DROP TRIGGER key_view_seq_key_delete;
DROP TRIGGER key_view_seq_key_update;
DROP TRIGGER key_view_seq_instance_delete;

CREATE TRIGGER key_view_seq_key_insert AFTER INSERT ON instance_keys
BEGIN
  UPDATE key_view_change_seq SET seq = seq + 1 WHERE id = 1;
  UPDATE instance_keys
    SET change_seq = (SELECT seq FROM key_view_change_seq WHERE id = 1)
    WHERE id = NEW.id;
END;
CREATE TRIGGER key_view_seq_key_update
AFTER UPDATE OF instance_id, descriptor ON instance_keys
BEGIN
  UPDATE key_view_change_seq SET seq = seq + 1 WHERE id = 1;
  UPDATE instance_keys
    SET change_seq = (SELECT seq FROM key_view_change_seq WHERE id = 1)
    WHERE id = NEW.id;
END;
CREATE TRIGGER key_view_seq_key_delete AFTER DELETE ON instance_keys
BEGIN
  UPDATE key_view_change_seq SET seq = seq + 1 WHERE id = 1;
  INSERT INTO key_view_tombstones (seq, key_view_id, instance_id)
    SELECT seq, OLD.id, OLD.instance_id FROM key_view_change_seq WHERE id = 1;
END;
CREATE TRIGGER key_view_seq_instance_delete AFTER DELETE ON instances
BEGIN
  UPDATE key_view_change_seq SET seq = seq + 1 WHERE id = 1;
  INSERT INTO key_view_tombstones (seq, key_view_id, instance_id)
    SELECT seq, NULL, OLD.id FROM key_view_change_seq WHERE id = 1;
END;
