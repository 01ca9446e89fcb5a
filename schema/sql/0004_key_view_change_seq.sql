-- 0004_key_view_change_seq: a change sequence for the recognition index.
--
-- iomd saves its in-memory recognition index beside the store
-- (docs/recognition.md#scale) and, at start, must know whether the saved
-- file still describes the store. `seq` grows by one with every change to
-- instances or key views (insert, delete, replace), including the rows a
-- cascading instance delete removes, so a saved index records the seq it
-- was taken at. Triggers keep it, so no writer can forget to bump it. One
-- row; it never goes down.

CREATE TABLE key_view_change_seq (
  id  INTEGER PRIMARY KEY CHECK (id = 1),
  seq INTEGER NOT NULL
);
INSERT INTO key_view_change_seq (id, seq)
  SELECT 1, (SELECT count(*) FROM instance_keys);

CREATE TRIGGER key_view_seq_key_insert AFTER INSERT ON instance_keys
BEGIN
  UPDATE key_view_change_seq SET seq = seq + 1 WHERE id = 1;
END;
CREATE TRIGGER key_view_seq_key_delete AFTER DELETE ON instance_keys
BEGIN
  UPDATE key_view_change_seq SET seq = seq + 1 WHERE id = 1;
END;
CREATE TRIGGER key_view_seq_key_update
AFTER UPDATE OF instance_id, descriptor ON instance_keys
BEGIN
  UPDATE key_view_change_seq SET seq = seq + 1 WHERE id = 1;
END;
CREATE TRIGGER key_view_seq_instance_insert AFTER INSERT ON instances
BEGIN
  UPDATE key_view_change_seq SET seq = seq + 1 WHERE id = 1;
END;
CREATE TRIGGER key_view_seq_instance_delete AFTER DELETE ON instances
BEGIN
  UPDATE key_view_change_seq SET seq = seq + 1 WHERE id = 1;
END;
