// SqliteReadTxn and SqliteWriteTxn: the SQLite implementation of ReadTxn
// and WriteTxn (txn.h), made by SqliteStore on one of its connections.
// Reads are in sqlite_read_txn.cc, sqlite_read_log.cc and
// sqlite_read_recalls.cc; writes in sqlite_write_txn.cc and
// sqlite_write_log.cc.
//
// Ownership: a transaction borrows its connection and the Store's clock;
// SqliteStore creates it on the stack around one callback. Thread-safety:
// used by the one thread running that callback.
#ifndef IOM_SERVER_STORE_SQLITE_TXN_H_
#define IOM_SERVER_STORE_SQLITE_TXN_H_

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "proto/clock.h"
#include "proto/status.h"
#include "server/store/records.h"
#include "server/store/sqlite.h"
#include "server/store/txn.h"

namespace iom::store {

class SqliteReadTxn : public virtual ReadTxn {
 public:
  SqliteReadTxn(sqlite::Db& db, const Clock& clock) : db_(db), clock_(clock) {}
  ~SqliteReadTxn() = default;

  StatusOr<TaskRecord> GetTask(std::string_view name) override;
  StatusOr<std::vector<TaskRecord>> ListTasks() override;  // by name
  StatusOr<InstanceRecord> GetInstance(int64_t id) override;
  StatusOr<InstancePage> ListInstances(const InstanceQuery& query) override;
  StatusOr<int64_t> CountEncounters(int64_t instance_id) override;
  StatusOr<std::optional<int64_t>> FindInstanceByExplicitKey(
      std::string_view kind, std::string_view value) override;
  StatusOr<std::vector<ExplicitKeyRecord>> ListExplicitKeys(
      int64_t instance_id) override;
  StatusOr<std::vector<KeyViewRecord>> ListKeyViews(
      int64_t instance_id) override;
  Status ForEachKeyView(const KeyViewVisitor& visit) override;
  StatusOr<int64_t> KeyViewChangeSeq() override;
  StatusOr<KeyViewChanges> KeyViewChangesSince(int64_t after,
                                               int limit) override;
  StatusOr<std::string> GetKeyViewJpeg(int64_t key_view_id) override;
  StatusOr<std::string> GetFirstKeyViewJpeg(int64_t instance_id) override;
  StatusOr<std::optional<ProcedureRecord>> GetProcedure(
      int64_t instance_id, std::string_view task) override;
  StatusOr<std::vector<ProcedureRecord>> ListProcedures(
      int64_t instance_id) override;
  StatusOr<std::vector<HistoryRecord>> GetHistory(
      int64_t instance_id, const std::optional<std::string>& task) override;
  StatusOr<EncounterRecord> GetEncounter(int64_t id) override;
  StatusOr<std::optional<EncounterRecord>> FindEncounterByIdempotencyKey(
      std::string_view key) override;
  StatusOr<std::vector<EncounterRecord>> ListEncounters(int64_t instance_id,
                                                        int limit) override;
  StatusOr<std::vector<std::string>> GetEncounterFrames(
      int64_t encounter_id) override;
  StatusOr<RecallRecord> GetRecall(int64_t id) override;
  StatusOr<RecallPage> ListRecalls(const RecallQuery& query) override;
  StatusOr<RecallLogEntry> GetRecallLogEntry(int64_t id) override;
  StatusOr<JobRecord> GetJob(int64_t id) override;
  StatusOr<std::optional<JobRecord>> FindJobForEncounter(
      int64_t encounter_id, std::optional<std::string_view> kind) override;
  StatusOr<int64_t> CountJobs(JobState state) override;
  // sqlite_copy.cc.
  Status ExportRows(const TableSpec& table, const RowVisitor& visit) override;

 protected:
  sqlite::Db& db_;
  const Clock& clock_;
};

// The reads come from SqliteReadTxn on the same connection, so they see
// the transaction's own writes.
class SqliteWriteTxn final : public WriteTxn, public SqliteReadTxn {
 public:
  SqliteWriteTxn(sqlite::Db& db, const Clock& clock)
      : SqliteReadTxn(db, clock) {}

  Status UpsertTask(std::string_view name, std::string_view json) override;
  StatusOr<int64_t> CreateInstance(
      const std::optional<std::string>& label) override;
  Status DeleteInstance(int64_t id) override;
  Status SetInstanceLabel(int64_t id,
                          const std::optional<std::string>& label) override;
  StatusOr<int64_t> AddKeyView(int64_t instance_id, std::string_view descriptor,
                               std::string_view view_jpeg,
                               std::optional<int64_t> encounter_id,
                               std::optional<int64_t> frame_index) override;
  Status ReplaceKeyView(int64_t id, std::string_view descriptor,
                        std::string_view view_jpeg,
                        std::optional<int64_t> encounter_id,
                        std::optional<int64_t> frame_index) override;
  Status DeleteKeyView(int64_t id) override;
  Status AddExplicitKey(std::string_view kind, std::string_view value,
                        int64_t instance_id) override;
  StatusOr<ProcedureRecord> SetProcedure(
      int64_t instance_id, const ProcedureChange& change) override;
  Status UpdateProcedureFlags(int64_t instance_id, std::string_view task,
                              const ProcedureFlags& flags) override;
  StatusOr<int64_t> InsertEncounter(
      const EncounterRecord& encounter,
      const std::vector<std::string>& frames) override;
  Status UpdateEncounterDistillation(int64_t id, DistillationState state,
                                     const std::optional<Procedure>& procedure,
                                     std::string_view detail) override;
  Status SetEncounterInstance(int64_t id,
                              std::optional<int64_t> instance_id) override;
  StatusOr<int64_t> InsertRecall(const RecallRecord& recall) override;
  StatusOr<int64_t> EnqueueJob(std::string_view kind, int64_t encounter_id,
                               int64_t run_at) override;
  StatusOr<std::optional<JobRecord>> ClaimNextJob(
      int64_t now, const std::vector<std::string>& kinds) override;
  Status FinishJob(int64_t id, JobState state, std::string_view error) override;
  Status RescheduleJob(int64_t id, int64_t next_run_at,
                       std::string_view error) override;
  Status SetJobProgress(int64_t id, int64_t progress) override;
  StatusOr<int64_t> RequeueRunningJobs(
      const std::vector<std::string>& kinds) override;
  StatusOr<int64_t> ImportRows(const TableSpec& table,
                               const std::vector<Row>& rows) override;

 private:
  // Bumps updated_at; kNotFound if the instance does not exist.
  Status TouchInstance(int64_t id);
  // Stores the image of key view `id` (nothing when empty); returns `id`.
  StatusOr<int64_t> PutKeyViewImage(int64_t id, std::string_view view_jpeg);
  Status ExpectOneChange(std::string_view what, int64_t id);
  // One row of "id_sequences" into sqlite_sequence; 1 if it changed it.
  StatusOr<int64_t> ImportIdSequence(const Row& row);
};

}  // namespace iom::store

#endif  // IOM_SERVER_STORE_SQLITE_TXN_H_
