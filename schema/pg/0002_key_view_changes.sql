-- 0002_key_view_changes (PostgreSQL): SQLite's 0005, per-row change
-- information so a replica follows the writes of the others
-- (docs/operations.md#fleet): instance_keys.change_seq is the seq of the
-- view's last insert or replace, key_view_tombstones holds a row per
-- deleted key view or instance (cascades included). Every change also
-- notifies channel 'iom_changes' with its seq (delivered at commit), which
-- replicas LISTEN on to apply it without waiting for a poll.
--
-- The counter row is locked by the first change of a transaction until it
-- commits, so seqs are handed out in commit order: a snapshot that reads
-- seq S sees every change numbered up to S.

ALTER TABLE instance_keys ADD COLUMN change_seq bigint NOT NULL DEFAULT 0;
CREATE INDEX instance_keys_by_change_seq ON instance_keys(change_seq);

CREATE TABLE key_view_tombstones (
  seq         bigint PRIMARY KEY,
  key_view_id bigint,           -- NULL: the instance itself was deleted
  instance_id bigint NOT NULL
);

DROP TRIGGER key_view_seq_key_insert ON instance_keys;
DROP TRIGGER key_view_seq_key_delete ON instance_keys;
DROP TRIGGER key_view_seq_key_update ON instance_keys;
DROP TRIGGER key_view_seq_instance_insert ON instances;
DROP TRIGGER key_view_seq_instance_delete ON instances;

CREATE FUNCTION iom_next_key_view_seq() RETURNS bigint
LANGUAGE plpgsql AS $$
DECLARE
  got bigint;
BEGIN
  UPDATE key_view_change_seq SET seq = seq + 1 WHERE id = 1
    RETURNING key_view_change_seq.seq INTO got;
  PERFORM pg_notify('iom_changes', got::text);
  RETURN got;
END;
$$;

-- An insert: AFTER, because BEFORE INSERT triggers also fire for the rows
-- an INSERT ... ON CONFLICT then leaves alone (a re-run copy must not move
-- the seq). Setting change_seq does not fire the UPDATE OF trigger below.
CREATE FUNCTION iom_key_view_inserted() RETURNS trigger
LANGUAGE plpgsql AS $$
BEGIN
  UPDATE instance_keys SET change_seq = iom_next_key_view_seq()
    WHERE id = NEW.id;
  RETURN NULL;
END;
$$;

-- A replace: BEFORE, the seq goes into the row being written.
CREATE FUNCTION iom_key_view_written() RETURNS trigger
LANGUAGE plpgsql AS $$
BEGIN
  NEW.change_seq := iom_next_key_view_seq();
  RETURN NEW;
END;
$$;

CREATE FUNCTION iom_key_view_deleted() RETURNS trigger
LANGUAGE plpgsql AS $$
BEGIN
  IF TG_TABLE_NAME = 'instances' THEN
    INSERT INTO key_view_tombstones (seq, key_view_id, instance_id)
      VALUES (iom_next_key_view_seq(), NULL, OLD.id);
  ELSE
    INSERT INTO key_view_tombstones (seq, key_view_id, instance_id)
      VALUES (iom_next_key_view_seq(), OLD.id, OLD.instance_id);
  END IF;
  RETURN NULL;
END;
$$;

CREATE FUNCTION iom_instance_inserted() RETURNS trigger
LANGUAGE plpgsql AS $$
BEGIN
  PERFORM iom_next_key_view_seq();
  RETURN NULL;
END;
$$;

CREATE TRIGGER key_view_seq_key_insert AFTER INSERT ON instance_keys
  FOR EACH ROW EXECUTE FUNCTION iom_key_view_inserted();
CREATE TRIGGER key_view_seq_key_update
  BEFORE UPDATE OF instance_id, descriptor ON instance_keys
  FOR EACH ROW EXECUTE FUNCTION iom_key_view_written();
CREATE TRIGGER key_view_seq_key_delete AFTER DELETE ON instance_keys
  FOR EACH ROW EXECUTE FUNCTION iom_key_view_deleted();
CREATE TRIGGER key_view_seq_instance_insert AFTER INSERT ON instances
  FOR EACH ROW EXECUTE FUNCTION iom_instance_inserted();
CREATE TRIGGER key_view_seq_instance_delete AFTER DELETE ON instances
  FOR EACH ROW EXECUTE FUNCTION iom_key_view_deleted();
