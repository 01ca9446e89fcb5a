// Request encoding: client structs to the JSON bodies of docs/api.md.
#include <cctype>
#include <nlohmann/json.hpp>

#include "client/src/codec.h"

namespace iom::client {

const char* QrModeName(QrMode mode) {
  switch (mode) {
    case QrMode::kNever:
      return "never";
    case QrMode::kAuto:
      return "auto";
    case QrMode::kAlways:
      return "always";
  }
  return "auto";
}

namespace internal {

using json = nlohmann::json;

std::string Base64Encode(std::string_view bytes) {
  static constexpr char kAlphabet[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  size_t i = 0;
  for (; i + 3 <= bytes.size(); i += 3) {
    const uint32_t n = static_cast<uint8_t>(bytes[i]) << 16 |
                       static_cast<uint8_t>(bytes[i + 1]) << 8 |
                       static_cast<uint8_t>(bytes[i + 2]);
    out += kAlphabet[n >> 18];
    out += kAlphabet[(n >> 12) & 63];
    out += kAlphabet[(n >> 6) & 63];
    out += kAlphabet[n & 63];
  }
  const size_t rest = bytes.size() - i;
  if (rest > 0) {
    uint32_t n = static_cast<uint8_t>(bytes[i]) << 16;
    if (rest == 2) n |= static_cast<uint8_t>(bytes[i + 1]) << 8;
    out += kAlphabet[n >> 18];
    out += kAlphabet[(n >> 12) & 63];
    out += rest == 2 ? kAlphabet[(n >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

std::string PercentEncode(std::string_view text) {
  static constexpr char kHex[] = "0123456789ABCDEF";
  std::string out;
  for (const char ch : text) {
    const auto c = static_cast<unsigned char>(ch);
    if (std::isalnum(c) || c == '-' || c == '.' || c == '_' || c == '~') {
      out += ch;
    } else {
      out += '%';
      out += kHex[c >> 4];
      out += kHex[c & 15];
    }
  }
  return out;
}

namespace {

// Invalid UTF-8 in a caller's string is replaced rather than thrown on.
std::string Dump(const json& body) {
  return body.dump(-1, ' ', false, json::error_handler_t::replace);
}

json RegionJson(const Region& region) {
  if (region.box) {
    return {{"box",
             {{"x", region.box->x},
              {"y", region.box->y},
              {"width", region.box->width},
              {"height", region.box->height}}}};
  }
  return {{"mask", {{"data", Base64Encode(region.mask_png)}}}};
}

json ImageJson(const std::string& bytes,
               const std::optional<Region>& region = std::nullopt) {
  json out = {{"data", Base64Encode(bytes)}};
  if (region) out["region"] = RegionJson(*region);
  return out;
}

}  // namespace

std::string EncodeRecallRequest(const RecallRequest& r) {
  json body = {{"task", r.task}};
  if (!r.image.empty()) body["image"] = ImageJson(r.image, r.region);
  if (!r.images.empty()) {
    json images = json::array();
    for (const RecallFrame& f : r.images) {
      images.push_back(ImageJson(f.image, f.region));
    }
    body["images"] = std::move(images);
  }
  if (!r.robot_id.empty()) body["robot_id"] = r.robot_id;
  if (r.object_key) body["object_key"] = *r.object_key;
  if (r.qr) body["qr"] = QrModeName(*r.qr);
  return Dump(body);
}

std::string EncodeEncounterRequest(const EncounterRequest& r,
                                   const std::string& idempotency_key) {
  json ops = json::array();
  for (const ExecutedOp& op : r.operations) {
    ops.push_back({{"op", op.op}, {"outcome", OutcomeName(op.outcome)}});
  }
  json body = {{"task", r.task},
               {"operations", ops},
               {"success", r.success},
               {"idempotency_key", idempotency_key}};
  if (!r.robot_id.empty()) body["robot_id"] = r.robot_id;
  if (r.recall_id) body["recall_id"] = *r.recall_id;
  if (r.instance_id) body["instance_id"] = *r.instance_id;
  if (r.object_key) body["object_key"] = *r.object_key;
  if (!r.first_frame.empty()) {
    body["first_frame"] = ImageJson(r.first_frame, r.first_frame_region);
  }
  if (!r.frames.empty()) {
    json frames = json::array();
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
  return Dump(body);
}

std::string EncodeProcedureOverride(const Procedure& procedure) {
  return Dump(json{{"procedure", procedure}});
}

Result<void> CheckJsonObject(const std::string& text, const char* what) {
  const json parsed = json::parse(text, nullptr, false);
  if (!parsed.is_object()) {
    Error e;
    e.code = "invalid_argument";
    e.message = std::string(what) + ": not a JSON object";
    return e;
  }
  return {};
}

}  // namespace internal
}  // namespace iom::client
