// PgReadTxn and PgWriteTxn: the PostgreSQL implementation of ReadTxn and
// WriteTxn (server/store/txn.h), made by PgStore around one callback on one
// pooled connection inside an open transaction (REPEATABLE READ READ ONLY
// for reads, SERIALIZABLE for writes; see pg_store.h). Reads are in
// read_txn.cc and read_log.cc, writes in write_txn.cc and write_log.cc.
//
// Jobs carry a lease on this backend: ClaimNextJob records the claiming
// replica (claimed_by) and lease_until = now + job_lease_ms, and
// SetJobProgress renews it. RequeueRunningJobs puts back only the running
// jobs this replica itself left (same replica id: its previous process
// died) and those whose lease expired (their replica died or hangs), never
// a job another live replica is running.
//
// Ownership: a transaction borrows its connection, the clock and the lease
// settings from PgStore. Thread-safety: used by the one thread running the
// callback.
#ifndef IOM_SERVER_STORE_PG_TXN_H_
#define IOM_SERVER_STORE_PG_TXN_H_

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "proto/clock.h"
#include "proto/status.h"
#include "server/store/pg/conn.h"
#include "server/store/records.h"
#include "server/store/rows.h"
#include "server/store/txn.h"

namespace iom::store::pg {

// Who claims jobs, and for how long a claim holds without renewal.
struct JobLease {
  std::string replica_id;
  int64_t lease_ms = 15 * 60 * 1000;
};

class PgReadTxn : public virtual ReadTxn {
 public:
  PgReadTxn(Conn& conn, const Clock& clock) : conn_(conn), clock_(clock) {}
  ~PgReadTxn() = default;

  StatusOr<TaskRecord> GetTask(std::string_view name) override;
  StatusOr<std::vector<TaskRecord>> ListTasks() override;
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
  // copy.cc: the table-level copy of rows.h.
  Status ExportRows(const TableSpec& table, const RowVisitor& visit) override;

 protected:
  StatusOr<Result> Query(std::string_view sql, const std::vector<Param>& params,
                         std::string_view what) {
    return conn_.Exec(sql, params, what);
  }

  Conn& conn_;
  const Clock& clock_;
};

// The reads come from PgReadTxn on the same connection and transaction, so
// they see the transaction's own writes.
class PgWriteTxn final : public WriteTxn, public PgReadTxn {
 public:
  PgWriteTxn(Conn& conn, const Clock& clock, const JobLease& lease)
      : PgReadTxn(conn, clock), lease_(lease) {}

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
  // setval of one table's id sequence (copy.cc); 1 if it changed.
  StatusOr<int64_t> ImportIdSequence(const Row& row);
  // Bumps updated_at; kNotFound if the instance does not exist.
  Status TouchInstance(int64_t id);
  // Runs an UPDATE/DELETE of one row by id; kNotFound if none changed.
  Status ChangeOne(std::string_view sql, const std::vector<Param>& params,
                   std::string_view what, std::string_view noun, int64_t id);

  const JobLease& lease_;
};

namespace internal {
// The columns JobFromRow decodes, in its order.
#define IOM_PG_JOB_COLUMNS                                             \
  "id, kind, encounter_id, state, attempts, next_run_at, last_error, " \
  "created_at, updated_at, progress"
StatusOr<JobRecord> JobFromRow(const Result& r, int row);
// `kinds` as a text[] literal for "kind = ANY($n::text[])", or NULL (any
// kind) when empty.
Param KindsParam(const std::vector<std::string>& kinds);
}  // namespace internal

}  // namespace iom::store::pg

#endif  // IOM_SERVER_STORE_PG_TXN_H_
