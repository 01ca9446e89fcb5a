// The spool's file format: the encounter as the body the client posts
// (proto's one codec, proto/encounter_codec.h), its idempotency key in it.
//   {"format": "iom-robot-spool/2", "request": {task, first_frame, ...}}
// iom-robot-spool/1 (written before the codec was shared: images as plain
// base64 strings, an empty first_frame as "", no regions and no qr) still
// loads: proto's parser takes both image spellings.
#include <limits>
#include <nlohmann/json.hpp>

#include "client/src/codec.h"  // the codec's hooks for client types
#include "proto/api.h"
#include "proto/encounter_codec.h"
#include "robot/spool.h"

namespace iom::robot {
namespace {

constexpr char kFormat[] = "iom-robot-spool/2";
constexpr char kFormatV1[] = "iom-robot-spool/1";

// A spooled encounter was accepted by this robot's own code; the daemon's
// limits are applied when it is posted, not when it is read back.
RequestLimits NoLimits() {
  constexpr size_t kMax = std::numeric_limits<size_t>::max() / 4;
  RequestLimits limits;
  limits.max_string = kMax;
  limits.max_image_bytes = kMax;
  limits.max_frames = kMax;
  limits.max_recall_frames = kMax;
  limits.max_operations = kMax;
  limits.max_actions = kMax;
  limits.max_action_dims = kMax;
  return limits;
}

std::optional<client::Region> ClientRegion(
    const std::optional<FrameRegion>& region) {
  if (!region) return std::nullopt;
  client::Region out;
  if (region->box) {
    out.box = client::Region::Box{static_cast<double>(region->box->x),
                                  static_cast<double>(region->box->y),
                                  static_cast<double>(region->box->width),
                                  static_cast<double>(region->box->height)};
  }
  out.mask_png = region->mask_png;
  return out;
}

client::QrMode ClientQrMode(QrMode mode) {
  switch (mode) {
    case QrMode::kNever:
      return client::QrMode::kNever;
    case QrMode::kAlways:
      return client::QrMode::kAlways;
    case QrMode::kAuto:
      break;
  }
  return client::QrMode::kAuto;
}

// The parsed request as the client's. A fractional box comes back as the
// whole pixels covering it, which the daemon reads as the same region.
client::EncounterRequest ClientRequest(EncounterRequest&& r) {
  client::EncounterRequest out;
  out.task = std::move(r.task);
  out.robot_id = std::move(r.robot_id);
  out.recall_id = r.recall_id;
  out.instance_id = r.instance_id;
  out.object_key = std::move(r.object_key);
  out.idempotency_key = std::move(r.idempotency_key);
  out.first_frame = std::move(r.first_frame);
  out.first_frame_region = ClientRegion(r.first_frame_region);
  out.frames = std::move(r.frames);
  bool any_region = false;
  for (const auto& region : r.frame_regions) {
    any_region = any_region || region.has_value();
  }
  if (any_region) {
    for (const auto& region : r.frame_regions) {
      out.frame_regions.push_back(ClientRegion(region));
    }
  }
  out.operations = std::move(r.operations);
  out.actions = std::move(r.actions);
  out.success = r.success;
  out.conditioned_on = std::move(r.conditioned_on);
  if (r.qr) out.qr = ClientQrMode(*r.qr);
  return out;
}

}  // namespace

std::string Spool::Encode(const client::EncounterRequest& request) {
  return codec::Dump(
      {{"format", kFormat},
       {"request", codec::EncodeEncounter(request, request.idempotency_key)}});
}

StatusOr<client::EncounterRequest> Spool::Decode(const std::string& text) {
  nlohmann::json doc = nlohmann::json::parse(text, nullptr, false);
  const std::string format =
      doc.is_object() ? doc.value("format", "") : std::string();
  if ((format != kFormat && format != kFormatV1) || !doc.contains("request") ||
      !doc["request"].is_object()) {
    return InvalidArgument("spool: not an " + std::string(kFormat) + " file");
  }
  nlohmann::json& r = doc["request"];
  // Version 1 wrote a missing first frame as "".
  if (auto it = r.find("first_frame");
      format == kFormatV1 && it != r.end() && *it == "") {
    r.erase(it);
  }
  StatusOr<EncounterRequest> parsed = ParseEncounterRequest(r, NoLimits());
  if (!parsed.ok()) {
    return InvalidArgument("spool: malformed request: " +
                           parsed.status().message());
  }
  return ClientRequest(std::move(parsed).value());
}

}  // namespace iom::robot
