// ReadTxn and WriteTxn: the typed operations of the IOM store, valid inside
// one transaction opened by Store::Read or Store::Write. They are interfaces;
// each backend implements them (sqlite_txn.h, pg/).
//
// What every backend guarantees (the shared suite, test/backends.h, checks
// it on each of them):
// - A ReadTxn sees one consistent snapshot of the whole store for its
//   lifetime: writes committed meanwhile stay invisible to it.
// - A WriteTxn adds the writes; they become visible to others, and durable,
//   only when the function given to Store::Write returns OK and the commit
//   succeeds, all at once or not at all. A failing operation does not roll
//   back by itself: the caller returns its Status to abort the whole
//   transaction.
// - Unique keys (explicit keys, idempotency keys) are enforced by the
//   database, store-wide: a clash is kConflict, never a second row.
// - Ids are assigned by the store, grow, and are never reused.
//
// Lookups by id return kNotFound when the row is absent; Find* and
// GetProcedure return an empty optional instead. Timestamps written here
// come from the Store's Clock.
//
// Default arguments are declared here, on the interface, only: callers hold
// a ReadTxn& or WriteTxn&, and implementations do not repeat them.
//
// Ownership: transactions are created by a Store and borrow one of its
// connections; they must not outlive the callback they were passed to.
// Thread-safety: a transaction belongs to the thread running the callback.
// The callback must not call back into the Store.
#ifndef IOM_SERVER_STORE_TXN_H_
#define IOM_SERVER_STORE_TXN_H_

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "proto/status.h"
#include "server/store/records.h"
#include "server/store/rows.h"

namespace iom::store {

// Called once per key view by ForEachKeyView. `descriptor` is only valid
// during the call. A non-OK return stops the iteration and is returned.
using KeyViewVisitor = std::function<Status(
    int64_t instance_id, int64_t key_view_id, std::string_view descriptor)>;

// What changed in instances and key views after a given change seq
// (ReadTxn::KeyViewChangesSince), for a replica that follows the others.
// `written` is a view's state as of the snapshot (inserted or replaced at
// `seq`); `deleted` a view (key_view_id set) or a whole instance
// (key_view_id 0) removed at `seq`. Applying `written` and `deleted`
// merged in seq order, then remembering `reached`, brings an index that
// was at `after` to `reached`; applying one twice is harmless (a view is
// replaced by id).
struct WrittenKeyView {
  int64_t seq = 0;
  int64_t instance_id = 0;
  int64_t key_view_id = 0;
  std::string descriptor;
};
struct DeletedKeyView {
  int64_t seq = 0;
  int64_t instance_id = 0;
  int64_t key_view_id = 0;  // 0: the instance with all its views
};
struct KeyViewChanges {
  std::vector<WrittenKeyView> written;  // by seq
  std::vector<DeletedKeyView> deleted;  // by seq
  int64_t reached = 0;  // every change up to it is in here (or older)
  bool more = false;    // the limit cut the list: ask again from `reached`
};

class ReadTxn {
 public:
  ReadTxn(const ReadTxn&) = delete;
  ReadTxn& operator=(const ReadTxn&) = delete;

  // Tasks.
  virtual StatusOr<TaskRecord> GetTask(std::string_view name) = 0;
  virtual StatusOr<std::vector<TaskRecord>> ListTasks() = 0;  // by name

  // Instances.
  virtual StatusOr<InstanceRecord> GetInstance(int64_t id) = 0;
  virtual StatusOr<InstancePage> ListInstances(const InstanceQuery& query) = 0;
  virtual StatusOr<int64_t> CountEncounters(int64_t instance_id) = 0;

  // Keys.
  virtual StatusOr<std::optional<int64_t>> FindInstanceByExplicitKey(
      std::string_view kind, std::string_view value) = 0;
  virtual StatusOr<std::vector<ExplicitKeyRecord>> ListExplicitKeys(
      int64_t instance_id) = 0;
  virtual StatusOr<std::vector<KeyViewRecord>> ListKeyViews(
      int64_t instance_id) = 0;
  // Every key view of every instance, oldest first; for rebuilding the
  // in-memory recognition index at start.
  virtual Status ForEachKeyView(const KeyViewVisitor& visit) = 0;
  // The change sequence of instances and key views (migration 0004): grows
  // by one with every insert, delete or replace, never goes down. A saved
  // recognition index records it to tell whether it is behind the store.
  virtual StatusOr<int64_t> KeyViewChangeSeq() = 0;
  // The changes with a seq above `after`, at most `limit` (> 0) of them,
  // oldest first (migration 0005 / pg 0002). A view written several times
  // shows once, as it is now.
  virtual StatusOr<KeyViewChanges> KeyViewChangesSince(int64_t after,
                                                       int limit) = 0;
  // "" if the view was stored without an image.
  virtual StatusOr<std::string> GetKeyViewJpeg(int64_t key_view_id) = 0;
  // The JPEG of the instance's oldest key view; kNotFound if it has none.
  virtual StatusOr<std::string> GetFirstKeyViewJpeg(int64_t instance_id) = 0;

  // Procedures.
  virtual StatusOr<std::optional<ProcedureRecord>> GetProcedure(
      int64_t instance_id, std::string_view task) = 0;
  // By task.
  virtual StatusOr<std::vector<ProcedureRecord>> ListProcedures(
      int64_t instance_id) = 0;
  // Oldest first; all tasks when `task` is absent.
  virtual StatusOr<std::vector<HistoryRecord>> GetHistory(
      int64_t instance_id, const std::optional<std::string>& task) = 0;

  // Encounters.
  virtual StatusOr<EncounterRecord> GetEncounter(int64_t id) = 0;
  virtual StatusOr<std::optional<EncounterRecord>>
  FindEncounterByIdempotencyKey(std::string_view key) = 0;
  // The instance's most recent encounters, newest first.
  virtual StatusOr<std::vector<EncounterRecord>> ListEncounters(
      int64_t instance_id, int limit) = 0;
  // The frames in their posted order; empty if there are none.
  virtual StatusOr<std::vector<std::string>> GetEncounterFrames(
      int64_t encounter_id) = 0;

  // Recalls and jobs.
  virtual StatusOr<RecallRecord> GetRecall(int64_t id) = 0;
  // Recent recalls, newest first, each with the first encounter posted with
  // its id and what that encounter resolved to.
  virtual StatusOr<RecallPage> ListRecalls(const RecallQuery& query) = 0;
  virtual StatusOr<RecallLogEntry> GetRecallLogEntry(int64_t id) = 0;
  virtual StatusOr<JobRecord> GetJob(int64_t id) = 0;
  // The most recently enqueued job for the encounter (of `kind`, if given).
  virtual StatusOr<std::optional<JobRecord>> FindJobForEncounter(
      int64_t encounter_id,
      std::optional<std::string_view> kind = std::nullopt) = 0;
  virtual StatusOr<int64_t> CountJobs(JobState state) = 0;

  // Table-level copy (rows.h, copy.h): every row of `table`, one of
  // CopyTables(), with each cell as its column's type. Any order (the copy
  // sorts by primary key itself). kInvalidArgument for a table not in the
  // catalog.
  virtual Status ExportRows(const TableSpec& table,
                            const RowVisitor& visit) = 0;

 protected:
  ReadTxn() = default;
  // Transactions are destroyed by the Store that made them, never through
  // this interface.
  ~ReadTxn() = default;
};

// Backends derive their WriteTxn from their ReadTxn too, hence the virtual
// base: one ReadTxn subobject, whose reads see the transaction's writes.
class WriteTxn : public virtual ReadTxn {
 public:
  // Tasks.
  virtual Status UpsertTask(std::string_view name, std::string_view json) = 0;

  // Instances.
  virtual StatusOr<int64_t> CreateInstance(
      const std::optional<std::string>& label) = 0;
  // Forgets the instance with its key views, explicit keys, procedures and
  // history. Its encounters stay, with instance_id set to NULL.
  virtual Status DeleteInstance(int64_t id) = 0;
  // Sets (or, with nullopt, clears) the label; kNotFound if absent.
  virtual Status SetInstanceLabel(int64_t id,
                                  const std::optional<std::string>& label) = 0;

  // Keys. An empty `view_jpeg` stores the view without an image.
  virtual StatusOr<int64_t> AddKeyView(
      int64_t instance_id, std::string_view descriptor,
      std::string_view view_jpeg, std::optional<int64_t> encounter_id,
      std::optional<int64_t> frame_index = std::nullopt) = 0;
  // Replaces view `id` (descriptor, image, origin) keeping its id and its
  // instance: the recognizer's index replaces a view by id too. kNotFound if
  // there is no such view.
  virtual Status ReplaceKeyView(int64_t id, std::string_view descriptor,
                                std::string_view view_jpeg,
                                std::optional<int64_t> encounter_id,
                                std::optional<int64_t> frame_index) = 0;
  virtual Status DeleteKeyView(int64_t id) = 0;
  // OK if the key already names this instance; kConflict if another.
  virtual Status AddExplicitKey(std::string_view kind, std::string_view value,
                                int64_t instance_id) = 0;

  // Procedures.
  // Stores `change` as the next version (1 if none), records it in the
  // history with the procedure it replaces, and returns the new current
  // record. Contradictions and ambiguity carry over unchanged.
  virtual StatusOr<ProcedureRecord> SetProcedure(
      int64_t instance_id, const ProcedureChange& change) = 0;
  // kNotFound if the instance has no procedure for `task`.
  virtual Status UpdateProcedureFlags(int64_t instance_id,
                                      std::string_view task,
                                      const ProcedureFlags& flags) = 0;

  // Encounters and recalls. `encounter.id`, `frame_count` and the
  // timestamps are ignored: they are assigned here.
  // kConflict if encounter.idempotency_key is already used.
  virtual StatusOr<int64_t> InsertEncounter(
      const EncounterRecord& encounter,
      const std::vector<std::string>& frames) = 0;
  virtual Status UpdateEncounterDistillation(
      int64_t id, DistillationState state,
      const std::optional<Procedure>& procedure, std::string_view detail) = 0;
  virtual Status SetEncounterInstance(int64_t id,
                                      std::optional<int64_t> instance_id) = 0;
  // `recall.id` and `created_at` are assigned here.
  virtual StatusOr<int64_t> InsertRecall(const RecallRecord& recall) = 0;

  // Jobs.
  virtual StatusOr<int64_t> EnqueueJob(std::string_view kind,
                                       int64_t encounter_id,
                                       int64_t run_at) = 0;
  // The queued job that has been due longest (next_run_at <= now), of one
  // of `kinds` (any kind when empty), marked running with one more attempt;
  // empty if none is due. Two transactions never claim the same job.
  virtual StatusOr<std::optional<JobRecord>> ClaimNextJob(
      int64_t now, const std::vector<std::string>& kinds = {}) = 0;
  // `state` must be kDone or kFailed.
  virtual Status FinishJob(int64_t id, JobState state,
                           std::string_view error) = 0;
  // Back to queued, due at `next_run_at`.
  virtual Status RescheduleJob(int64_t id, int64_t next_run_at,
                               std::string_view error) = 0;
  // Records how far a running job has come (JobRecord::progress).
  virtual Status SetJobProgress(int64_t id, int64_t progress) = 0;
  // Puts jobs left running by a crash back in the queue (of `kinds`, or all
  // when empty); returns how many.
  virtual StatusOr<int64_t> RequeueRunningJobs(
      const std::vector<std::string>& kinds = {}) = 0;

  // Table-level copy: upserts `rows` of `table` (as ExportRows gives them)
  // by primary key, keeping their ids, and returns how many rows it
  // inserted or changed; a row equal to the stored one is left untouched
  // (0 changes, no trigger, no change-sequence bump), so re-running a copy
  // is a no-op. Rows of "id_sequences" set the table's id generator to the
  // given last id; "key_view_change_seq" sets the change sequence. A clash
  // on another unique key (an idempotency key held by another row) is
  // kConflict.
  virtual StatusOr<int64_t> ImportRows(const TableSpec& table,
                                       const std::vector<Row>& rows) = 0;

 protected:
  WriteTxn() = default;
  ~WriteTxn() = default;
};

}  // namespace iom::store

#endif  // IOM_SERVER_STORE_TXN_H_
