// The client's JSON codec: request structs to wire JSON, answer bodies to
// result structs (the shapes of docs/api.md). Recall and encounter bodies
// are encoded by proto's codec (proto/encounter_codec.h), the one iomd's
// parser is the inverse of. With it, the only place the client library
// uses nlohmann::json (never in its public headers).
//
// Decoding is lenient about fields the daemon may add and strict about the
// ones a result needs: a missing or mistyped required field gives an
// "invalid_response" Error naming it.
//
// Thread-safety: pure functions.
#ifndef IOM_CLIENT_SRC_CODEC_H_
#define IOM_CLIENT_SRC_CODEC_H_

#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

#include "iom/status.h"
#include "iom/types.h"
#include "proto/base64.h"

namespace iom::client {

// The hooks of proto's codec (proto/encounter_codec.h) for the client's
// types, found by argument-dependent lookup.
nlohmann::json RegionJson(const Region& region);
nlohmann::json RecallFrameJson(const RecallFrame& frame);

}  // namespace iom::client

namespace iom::client::internal {

// Standard base64 with padding (RFC 4648 §4), what iomd decodes: proto's
// (compiled into the client library, client/CMakeLists.txt).
using ::iom::Base64Encode;
// Percent-encodes everything but RFC 3986 unreserved characters, for a
// path segment or query value.
std::string PercentEncode(std::string_view text);

// By proto's codec (proto/encounter_codec.h), as iomd parses them.
std::string EncodeRecallRequest(const RecallRequest& request);
// `idempotency_key` is the key to send (the request's or a generated one).
std::string EncodeEncounterRequest(const EncounterRequest& request,
                                   const std::string& idempotency_key);
std::string EncodeProcedureOverride(const Procedure& procedure);

Result<RecallResult> DecodeRecallResult(const std::string& body);
Result<EncounterResult> DecodeEncounterResult(const std::string& body);
Result<Encounter> DecodeEncounter(const std::string& body);
Result<InstancePage> DecodeInstancePage(const std::string& body);
Result<Instance> DecodeInstance(const std::string& body);
Result<History> DecodeHistory(const std::string& body);
Result<StoredProcedure> DecodeStoredProcedure(const std::string& body);
Result<TaskList> DecodeTaskList(const std::string& body);
Result<TaskDocument> DecodeTaskDocument(const std::string& body);
Result<ProbeStatus> DecodeProbeStatus(const std::string& body);
Result<VersionInfo> DecodeVersionInfo(const std::string& body);
Result<BackupResult> DecodeBackupResult(const std::string& body);

// Checks that `text` is one JSON object (PutTask sends it verbatim).
Result<void> CheckJsonObject(const std::string& text, const char* what);

}  // namespace iom::client::internal

#endif  // IOM_CLIENT_SRC_CODEC_H_
