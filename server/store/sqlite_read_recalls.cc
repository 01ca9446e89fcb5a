// SqliteReadTxn: the recall log as the operator sees it (recent recalls, newest
// first, each with the encounter that followed it and what that encounter
// resolved to: a hit on A followed by an encounter on B is a false hit).
#include <algorithm>
#include <utility>

#include "server/store/codec.h"
#include "server/store/sqlite_txn.h"

namespace iom::store {
namespace {

using sqlite::Statement;

// The first encounter posted with the recall's id, and its instance.
#define IOM_RECALL_LOG_SELECT                                         \
  "SELECT r.id, r.task, r.robot_id, r.instance_id, r.hit, r.kind, "   \
  "r.procedure, r.confidence, r.candidates, r.detail, r.created_at, " \
  "r.evidence, e.id, e.instance_id FROM recalls r "                   \
  "LEFT JOIN encounters e ON e.id = (SELECT min(id) FROM encounters " \
  "                                  WHERE recall_id = r.id) "

StatusOr<RecallLogEntry> EntryFromRow(const Statement& st) {
  RecallLogEntry entry;
  RecallRecord& r = entry.recall;
  r.id = st.Int(0);
  r.task = st.Text(1);
  r.robot_id = st.Text(2);
  r.instance_id = st.OptInt(3);
  r.hit = st.Int(4) != 0;
  IOM_ASSIGN_OR_RETURN(r.kind, internal::StoredRecallKind(st.TextView(5)));
  IOM_ASSIGN_OR_RETURN(r.procedure, internal::DecodeProcedure(st.TextView(6)));
  r.confidence = st.Double(7);
  IOM_ASSIGN_OR_RETURN(r.candidates,
                       internal::DecodeCandidates(st.TextView(8)));
  r.detail = st.Text(9);
  r.created_at = st.Int(10);
  r.evidence = st.Text(11);
  entry.encounter_id = st.OptInt(12);
  entry.resolved_instance_id = st.OptInt(13);
  return entry;
}

}  // namespace

StatusOr<RecallLogEntry> SqliteReadTxn::GetRecallLogEntry(int64_t id) {
  IOM_ASSIGN_OR_RETURN(
      Statement st,
      db_.Prepare(IOM_RECALL_LOG_SELECT "WHERE r.id = ?1", "get recall"));
  st.BindInt(1, id);
  IOM_ASSIGN_OR_RETURN(bool row, st.Step());
  if (!row) {
    return NotFound("recall " + std::to_string(id) + " not found");
  }
  return EntryFromRow(st);
}

StatusOr<RecallPage> SqliteReadTxn::ListRecalls(const RecallQuery& query) {
  const int limit = std::clamp(query.limit, 1, 1000);
  IOM_ASSIGN_OR_RETURN(
      Statement st,
      db_.Prepare(IOM_RECALL_LOG_SELECT
                  "WHERE (?1 = 0 OR r.id < ?1) AND (?2 IS NULL OR r.hit = ?2) "
                  "AND (?3 IS NULL OR r.instance_id = ?3 "
                  "     OR e.instance_id = ?3) "
                  "ORDER BY r.id DESC LIMIT ?4",
                  "list recalls"));
  st.BindInt(1, query.before_id);
  if (query.hit) {
    st.BindInt(2, *query.hit ? 1 : 0);
  } else {
    st.BindNull(2);
  }
  st.BindOptInt(3, query.instance_id);
  // One row more than asked tells whether another page follows.
  st.BindInt(4, limit + 1);
  RecallPage page;
  for (;;) {
    IOM_ASSIGN_OR_RETURN(bool row, st.Step());
    if (!row) break;
    IOM_ASSIGN_OR_RETURN(RecallLogEntry entry, EntryFromRow(st));
    page.recalls.push_back(std::move(entry));
  }
  if (page.recalls.size() > static_cast<size_t>(limit)) {
    page.recalls.pop_back();
    page.next_cursor = page.recalls.back().recall.id;
  }
  return page;
}

}  // namespace iom::store
