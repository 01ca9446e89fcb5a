// The REST v1 request bodies as C++ values (docs/api.md), parsed and
// checked for shape. What needs the task (an op the task lacks: 422) is
// checked by the service that has the catalog.
#ifndef IOM_PROTO_API_H_
#define IOM_PROTO_API_H_

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "proto/frame.h"
#include "proto/status.h"
#include "proto/task.h"

namespace iom {

struct RequestLimits {
  size_t max_string = 256;           // task, robot_id, object_key, op names
  size_t max_image_bytes = 8 << 20;  // one decoded image
  size_t max_frames = 32;
  // Frames of one recall (image and images together): the approach's last
  // few frames; more only slows the answer down.
  size_t max_recall_frames = 3;
  size_t max_operations = 256;
  size_t max_actions = 20'000;
  size_t max_action_dims = 64;
};

// FrameRegion and QrMode: proto/frame.h.

// One posted image: decoded bytes (JPEG/PNG, checked later) and its region.
struct RegionImage {
  std::string bytes;
  std::optional<FrameRegion> region;
};

struct RecallRequest {
  std::string task;
  std::string image;  // decoded bytes (JPEG/PNG, checked later)
  std::string robot_id;
  std::optional<std::string> object_key;
  std::optional<FrameRegion> region;  // of `image`
  // More frames of the same approach; the evidence is fused across them.
  std::vector<RegionImage> images;
  std::optional<QrMode> qr;
};

struct EncounterRequest {
  std::string task;
  std::string robot_id;
  std::optional<int64_t> recall_id;
  std::optional<int64_t> instance_id;
  std::optional<std::string> object_key;
  std::optional<std::string> idempotency_key;
  std::string first_frame;  // decoded bytes; may be empty if an id is given
  std::optional<FrameRegion> first_frame_region;
  std::vector<std::string> frames;
  // Parallel to `frames` (same size once parsed); nullopt: the whole frame.
  std::vector<std::optional<FrameRegion>> frame_regions;
  std::optional<QrMode> qr;
  std::vector<ExecutedOp> operations;
  std::vector<std::vector<double>> actions;
  bool success = false;
  std::optional<Procedure> conditioned_on;
};

// Decodes an image field: {"data": "<base64>"} or a plain base64 string.
StatusOr<std::string> ParseImageField(const nlohmann::json& value,
                                      const std::string& field,
                                      const RequestLimits& limits);
// An image field that may carry its region:
// {"data": "<base64>", "region": {...}} or a plain base64 string.
StatusOr<RegionImage> ParseRegionImage(const nlohmann::json& value,
                                       const std::string& field,
                                       const RequestLimits& limits);
// {"box": {"x", "y", "width", "height"}} or {"mask": <image>}; errors name
// the field ("region.box.width").
StatusOr<FrameRegion> ParseRegion(const nlohmann::json& value,
                                  const std::string& field,
                                  const RequestLimits& limits);
// A region as sent and as stored with an encounter (the mask
// base64-encoded); ParseRegion's inverse.
nlohmann::json RegionJson(const FrameRegion& region);
// One frame of a recall's `images`, as sent; for codec::EncodeRecall
// (proto/encounter_codec.h).
nlohmann::json RecallFrameJson(const RegionImage& frame);

StatusOr<RecallRequest> ParseRecallRequest(const nlohmann::json& body,
                                           const RequestLimits& limits);
// A multipart/form-data recall: its form fields (task, robot_id,
// object_key, qr, and region as parsed JSON) and its file parts' bytes as
// they arrived. ParseRecallForm checks it as ParseRecallRequest checks a
// JSON body, without a base64 round trip of the images.
struct RecallForm {
  nlohmann::json fields = nlohmann::json::object();
  std::optional<std::string> image;  // the part "image"
  std::vector<std::string> images;   // the parts "images"
};
StatusOr<RecallRequest> ParseRecallForm(const RecallForm& form,
                                        const RequestLimits& limits);
StatusOr<EncounterRequest> ParseEncounterRequest(const nlohmann::json& body,
                                                 const RequestLimits& limits);
// The Idempotency-Key header as the request's key, unless the body already
// named one (the body wins); checked like the body field.
Status ApplyIdempotencyHeader(const std::string& value,
                              const RequestLimits& limits,
                              EncounterRequest& request);
// {"procedure": [op...]} of PUT /v1/instances/{id}/procedures/{task}.
StatusOr<Procedure> ParseProcedureOverride(const nlohmann::json& body,
                                           const RequestLimits& limits);

// The encounter without its images, as stored (and served back).
nlohmann::json EncounterBodyJson(const EncounterRequest& request);

// What the work after the answer (the VLM distill job) reads back from a
// stored body: EncounterBodyJson's inverse for these fields, lenient as to
// what an older daemon wrote (an unknown outcome reads as unknown).
struct StoredEncounter {
  std::vector<ExecutedOp> operations;
  std::vector<std::vector<double>> actions;
  std::optional<Procedure> conditioned_on;
};
// kFailedPrecondition when `stored` is not an encounter body at all.
StatusOr<StoredEncounter> ParseStoredEncounter(std::string_view stored);

}  // namespace iom

#endif  // IOM_PROTO_API_H_
