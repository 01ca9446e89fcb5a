// ReadTxn and WriteTxn: the typed operations of the IOM store, valid inside
// one transaction opened by Store::Read or Store::Write.
//
// A ReadTxn sees one consistent snapshot of the database. A WriteTxn adds
// the writes; they become visible to others, and durable, only when the
// function given to Store::Write returns OK and the COMMIT succeeds; a
// failing operation does not roll back by itself, the caller returns its
// Status to abort the whole transaction.
//
// Lookups by id return kNotFound when the row is absent; Find* and
// GetProcedure return an empty optional instead. Timestamps written here
// come from the Store's Clock.
//
// Ownership: transactions are created by Store and borrow one of its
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

#include "proto/clock.h"
#include "proto/status.h"
#include "server/store/records.h"
#include "server/store/sqlite.h"

namespace iom::store {

// Called once per key view by ForEachKeyView. `descriptor` is only valid
// during the call. A non-OK return stops the iteration and is returned.
using KeyViewVisitor = std::function<Status(
    int64_t instance_id, int64_t key_view_id, std::string_view descriptor)>;

class ReadTxn {
 public:
  ReadTxn(const ReadTxn&) = delete;
  ReadTxn& operator=(const ReadTxn&) = delete;

  // Tasks.
  StatusOr<TaskRecord> GetTask(std::string_view name);
  StatusOr<std::vector<TaskRecord>> ListTasks();  // by name

  // Instances.
  StatusOr<InstanceRecord> GetInstance(int64_t id);
  StatusOr<InstancePage> ListInstances(const InstanceQuery& query);
  StatusOr<int64_t> CountEncounters(int64_t instance_id);

  // Keys.
  StatusOr<std::optional<int64_t>> FindInstanceByExplicitKey(
      std::string_view kind, std::string_view value);
  StatusOr<std::vector<ExplicitKeyRecord>> ListExplicitKeys(
      int64_t instance_id);
  StatusOr<std::vector<KeyViewRecord>> ListKeyViews(int64_t instance_id);
  // Every key view of every instance, oldest first; for rebuilding the
  // in-memory recognition index at start.
  Status ForEachKeyView(const KeyViewVisitor& visit);
  // The change sequence of instances and key views (migration 0004): grows
  // by one with every insert, delete or replace, never goes down. A saved
  // recognition index records it to tell whether it is behind the store.
  StatusOr<int64_t> KeyViewChangeSeq();
  // "" if the view was stored without an image.
  StatusOr<std::string> GetKeyViewJpeg(int64_t key_view_id);
  // The JPEG of the instance's oldest key view; kNotFound if it has none.
  StatusOr<std::string> GetFirstKeyViewJpeg(int64_t instance_id);

  // Procedures.
  StatusOr<std::optional<ProcedureRecord>> GetProcedure(int64_t instance_id,
                                                        std::string_view task);
  StatusOr<std::vector<ProcedureRecord>> ListProcedures(
      int64_t instance_id);  // by task
  // Oldest first; all tasks when `task` is absent.
  StatusOr<std::vector<HistoryRecord>> GetHistory(
      int64_t instance_id, const std::optional<std::string>& task);

  // Encounters.
  StatusOr<EncounterRecord> GetEncounter(int64_t id);
  StatusOr<std::optional<EncounterRecord>> FindEncounterByIdempotencyKey(
      std::string_view key);
  // The instance's most recent encounters, newest first.
  StatusOr<std::vector<EncounterRecord>> ListEncounters(int64_t instance_id,
                                                        int limit);
  // The frames in their posted order; empty if there are none.
  StatusOr<std::vector<std::string>> GetEncounterFrames(int64_t encounter_id);

  // Recalls and jobs.
  StatusOr<RecallRecord> GetRecall(int64_t id);
  // Recent recalls, newest first, with what followed them (read_recalls.cc).
  StatusOr<RecallPage> ListRecalls(const RecallQuery& query);
  StatusOr<RecallLogEntry> GetRecallLogEntry(int64_t id);
  StatusOr<JobRecord> GetJob(int64_t id);
  // The most recently enqueued job for the encounter (of `kind`, if given).
  StatusOr<std::optional<JobRecord>> FindJobForEncounter(
      int64_t encounter_id,
      std::optional<std::string_view> kind = std::nullopt);
  StatusOr<int64_t> CountJobs(JobState state);

 protected:
  friend class Store;
  ReadTxn(sqlite::Db& db, const Clock& clock) : db_(db), clock_(clock) {}
  ~ReadTxn() = default;

  sqlite::Db& db_;
  const Clock& clock_;
};

class WriteTxn : public ReadTxn {
 public:
  // Tasks.
  Status UpsertTask(std::string_view name, std::string_view json);

  // Instances.
  StatusOr<int64_t> CreateInstance(const std::optional<std::string>& label);
  // Forgets the instance with its key views, explicit keys, procedures and
  // history. Its encounters stay, with instance_id set to NULL.
  Status DeleteInstance(int64_t id);
  // Sets (or, with nullopt, clears) the label; kNotFound if absent.
  Status SetInstanceLabel(int64_t id, const std::optional<std::string>& label);

  // Keys. An empty `view_jpeg` stores the view without an image.
  StatusOr<int64_t> AddKeyView(
      int64_t instance_id, std::string_view descriptor,
      std::string_view view_jpeg, std::optional<int64_t> encounter_id,
      std::optional<int64_t> frame_index = std::nullopt);
  // Replaces view `id` (descriptor, image, origin) keeping its id and its
  // instance: the recognizer's index replaces a view by id too. kNotFound if
  // there is no such view.
  Status ReplaceKeyView(int64_t id, std::string_view descriptor,
                        std::string_view view_jpeg,
                        std::optional<int64_t> encounter_id,
                        std::optional<int64_t> frame_index);
  Status DeleteKeyView(int64_t id);
  // OK if the key already names this instance; kConflict if another.
  Status AddExplicitKey(std::string_view kind, std::string_view value,
                        int64_t instance_id);

  // Procedures.
  // Stores `change` as the next version (1 if none), records it in the
  // history with the procedure it replaces, and returns the new current
  // record. Contradictions and ambiguity carry over unchanged.
  StatusOr<ProcedureRecord> SetProcedure(int64_t instance_id,
                                         const ProcedureChange& change);
  // kNotFound if the instance has no procedure for `task`.
  Status UpdateProcedureFlags(int64_t instance_id, std::string_view task,
                              const ProcedureFlags& flags);

  // Encounters and recalls. `encounter.id`, `frame_count` and the
  // timestamps are ignored: they are assigned here.
  // kConflict if encounter.idempotency_key is already used.
  StatusOr<int64_t> InsertEncounter(const EncounterRecord& encounter,
                                    const std::vector<std::string>& frames);
  Status UpdateEncounterDistillation(int64_t id, DistillationState state,
                                     const std::optional<Procedure>& procedure,
                                     std::string_view detail);
  Status SetEncounterInstance(int64_t id, std::optional<int64_t> instance_id);
  // `recall.id` and `created_at` are assigned here.
  StatusOr<int64_t> InsertRecall(const RecallRecord& recall);

  // Jobs.
  StatusOr<int64_t> EnqueueJob(std::string_view kind, int64_t encounter_id,
                               int64_t run_at);
  // The queued job that has been due longest (next_run_at <= now), of one
  // of `kinds` (any kind when empty), marked running with one more attempt;
  // empty if none is due.
  StatusOr<std::optional<JobRecord>> ClaimNextJob(
      int64_t now, const std::vector<std::string>& kinds = {});
  // `state` must be kDone or kFailed.
  Status FinishJob(int64_t id, JobState state, std::string_view error);
  // Back to queued, due at `next_run_at`.
  Status RescheduleJob(int64_t id, int64_t next_run_at, std::string_view error);
  // Records how far a running job has come (JobRecord::progress).
  Status SetJobProgress(int64_t id, int64_t progress);
  // Puts jobs left running by a crash back in the queue (of `kinds`, or all
  // when empty); returns how many.
  StatusOr<int64_t> RequeueRunningJobs(
      const std::vector<std::string>& kinds = {});

 private:
  friend class Store;
  using ReadTxn::ReadTxn;
  // Bumps updated_at; kNotFound if the instance does not exist.
  Status TouchInstance(int64_t id);
  // Stores the image of key view `id` (nothing when empty); returns `id`.
  StatusOr<int64_t> PutKeyViewImage(int64_t id, std::string_view view_jpeg);
  Status ExpectOneChange(std::string_view what, int64_t id);
};

}  // namespace iom::store

#endif  // IOM_SERVER_STORE_TXN_H_
