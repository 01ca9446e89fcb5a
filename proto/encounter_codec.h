// The one codec of the encounter and recall bodies of docs/api.md (POST
// /v1/encounters, POST /v1/recall).
//
// Encoding is written once, here, for every struct family that carries the
// wire's fields under the wire's names: the client library's requests
// (iom::client::EncounterRequest, what the robot's spool also stores) and
// proto's parsed requests (iom::EncounterRequest). The two differ only in
// how a region's box is held (the client keeps a detector's fractional
// pixels, proto the whole pixels covering them) and in the name of a recall
// frame's bytes; each family supplies, next to its types (found by ADL):
//   nlohmann::json RegionJson(const Region&);       // {"box"|"mask": ...}
//   nlohmann::json RecallFrameJson(const Frame&);   // one of `images`
//   QrModeName(QrMode) -> "never" | "auto" | "always"
// Decoding is ParseEncounterRequest / ParseRecallRequest (proto/api.h),
// the daemon's checked parser; EncodeEncounter(ParseEncounterRequest(x))
// gives back x's fields (codec round-trip test in proto/test/api_test.cc).
//
// Images are base64 (proto/base64.h) in {"data": ...} objects, a region
// inside its image's object. Optional fields are left out when unset, as
// are an empty robot_id, first_frame and actions.
//
// Thread-safety: pure functions.
#ifndef IOM_PROTO_ENCOUNTER_CODEC_H_
#define IOM_PROTO_ENCOUNTER_CODEC_H_

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "proto/base64.h"
#include "proto/procedure.h"

namespace iom::codec {

// Invalid UTF-8 in a caller's string is replaced rather than thrown on.
inline std::string Dump(const nlohmann::json& body) {
  return body.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

// {"data": "<base64>"} with the frame's region, if any.
template <typename Region>
nlohmann::json ImageJson(std::string_view bytes,
                         const std::optional<Region>& region) {
  nlohmann::json out = {{"data", Base64Encode(bytes)}};
  if (region) out["region"] = RegionJson(*region);
  return out;
}

inline nlohmann::json OperationsJson(const std::vector<ExecutedOp>& ops) {
  nlohmann::json out = nlohmann::json::array();
  for (const ExecutedOp& op : ops) {
    out.push_back({{"op", op.op}, {"outcome", OutcomeName(op.outcome)}});
  }
  return out;
}

// `operations` as the daemon writes them back (a stored encounter body,
// GET /v1/encounters/{id}), read by the distill job and the client: an
// outcome absent, null or unknown to this reader reads as unknown. Throws
// nlohmann::json::exception on an entry without a string "op" or with a
// mistyped outcome; null reads as no operations.
inline std::vector<ExecutedOp> DecodeOperations(const nlohmann::json& ops) {
  std::vector<ExecutedOp> out;
  for (const nlohmann::json& step : ops) {
    ExecutedOp op;
    op.op = step.at("op").get<std::string>();
    if (auto it = step.find("outcome"); it != step.end() && !it->is_null()) {
      op.outcome = ParseOutcome(it->get<std::string>()).value_or(op.outcome);
    }
    out.push_back(std::move(op));
  }
  return out;
}

// The body of POST /v1/encounters. `idempotency_key` is the key to send
// (the request's own, or one the sender generated); nullopt: none.
template <typename Request>
nlohmann::json EncodeEncounter(
    const Request& r, const std::optional<std::string>& idempotency_key) {
  nlohmann::json body = {{"task", r.task},
                         {"operations", OperationsJson(r.operations)},
                         {"success", r.success}};
  if (idempotency_key) body["idempotency_key"] = *idempotency_key;
  if (!r.robot_id.empty()) body["robot_id"] = r.robot_id;
  if (r.recall_id) body["recall_id"] = *r.recall_id;
  if (r.instance_id) body["instance_id"] = *r.instance_id;
  if (r.object_key) body["object_key"] = *r.object_key;
  if (!r.first_frame.empty()) {
    body["first_frame"] = ImageJson(r.first_frame, r.first_frame_region);
  }
  if (!r.frames.empty()) {
    nlohmann::json frames = nlohmann::json::array();
    for (size_t i = 0; i < r.frames.size(); ++i) {
      frames.push_back(ImageJson(r.frames[i], i < r.frame_regions.size()
                                                  ? r.frame_regions[i]
                                                  : std::nullopt));
    }
    body["frames"] = std::move(frames);
  }
  if (r.qr) body["qr"] = QrModeName(*r.qr);
  if (!r.actions.empty()) body["actions"] = r.actions;
  if (r.conditioned_on) body["conditioned_on"] = *r.conditioned_on;
  return body;
}

// The body of POST /v1/recall (JSON form).
template <typename Request>
nlohmann::json EncodeRecall(const Request& r) {
  nlohmann::json body = {{"task", r.task}};
  if (!r.image.empty()) body["image"] = ImageJson(r.image, r.region);
  if (!r.images.empty()) {
    nlohmann::json images = nlohmann::json::array();
    for (const auto& frame : r.images) images.push_back(RecallFrameJson(frame));
    body["images"] = std::move(images);
  }
  if (!r.robot_id.empty()) body["robot_id"] = r.robot_id;
  if (r.object_key) body["object_key"] = *r.object_key;
  if (r.qr) body["qr"] = QrModeName(*r.qr);
  return body;
}

}  // namespace iom::codec

#endif  // IOM_PROTO_ENCOUNTER_CODEC_H_
