// Request encoding: client structs to the JSON bodies of docs/api.md, by
// proto's one encounter/recall codec (proto/encounter_codec.h).
#include <cctype>
#include <nlohmann/json.hpp>

#include "client/src/codec.h"
#include "proto/encounter_codec.h"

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

// The codec's hooks for the client's types (found by ADL).
nlohmann::json RegionJson(const Region& region) {
  if (region.box) {
    return {{"box",
             {{"x", region.box->x},
              {"y", region.box->y},
              {"width", region.box->width},
              {"height", region.box->height}}}};
  }
  return {{"mask", {{"data", Base64Encode(region.mask_png)}}}};
}

nlohmann::json RecallFrameJson(const RecallFrame& frame) {
  return codec::ImageJson(frame.image, frame.region);
}

namespace internal {

using json = nlohmann::json;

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

std::string EncodeRecallRequest(const RecallRequest& r) {
  return codec::Dump(codec::EncodeRecall(r));
}

std::string EncodeEncounterRequest(const EncounterRequest& r,
                                   const std::string& idempotency_key) {
  return codec::Dump(codec::EncodeEncounter(r, idempotency_key));
}

std::string EncodeProcedureOverride(const Procedure& procedure) {
  return codec::Dump(json{{"procedure", procedure}});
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
