// Internal to server/store: how typed fields are encoded in TEXT columns
// (procedures and recall candidates as JSON), and decoding of stored values
// that reports damage as kDataLoss rather than kInvalidArgument, since the
// store wrote them itself.
//
// Thread-safety: pure functions.
#ifndef IOM_SERVER_STORE_CODEC_H_
#define IOM_SERVER_STORE_CODEC_H_

#include <string>
#include <string_view>
#include <vector>

#include "proto/status.h"
#include "server/store/records.h"

namespace iom::store::internal {

// A JSON array of strings. Invalid UTF-8 is replaced, never thrown on.
std::string EncodeProcedure(const Procedure& procedure);
StatusOr<Procedure> DecodeProcedure(std::string_view json);

// A JSON array of {"instance_id": n, "score": x}.
std::string EncodeCandidates(const std::vector<RecallCandidate>& candidates);
StatusOr<std::vector<RecallCandidate>> DecodeCandidates(std::string_view json);

// Parse* of records.h with kDataLoss for values found in the database.
StatusOr<ProcedureSource> StoredSource(std::string_view name);
StatusOr<DistillationState> StoredDistillation(std::string_view name);
StatusOr<RecallKind> StoredRecallKind(std::string_view name);
StatusOr<JobState> StoredJobState(std::string_view name);

}  // namespace iom::store::internal

#endif  // IOM_SERVER_STORE_CODEC_H_
