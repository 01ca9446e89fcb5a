// The image fields of the REST v1 bodies: base64 images, the optional
// region of a frame (a box or a PNG mask) and the per-request QR mode.
#include <cmath>

#include "proto/api.h"
#include "proto/base64.h"
#include "proto/encounter_codec.h"
#include "proto/json_util.h"

namespace iom {
namespace {

using json = nlohmann::json;

// Larger than any frame the image gate lets through; keeps int arithmetic
// on box edges far from overflow.
constexpr double kMaxBoxCoordinate = 1 << 20;

StatusOr<double> BoxNumber(const json& box, const char* name,
                           const std::string& field) {
  const std::string at = field + "." + name;
  auto it = box.find(name);
  if (it == box.end()) return InvalidArgument(at + ": required");
  if (!it->is_number() || !std::isfinite(it->get<double>())) {
    return InvalidArgument(at + ": expected a number of pixels");
  }
  const double v = it->get<double>();
  const bool extent = name[0] == 'w' || name[0] == 'h';
  if (extent && v <= 0) return InvalidArgument(at + ": empty box");
  if (v < 0) return InvalidArgument(at + ": outside the frame (negative)");
  if (v > kMaxBoxCoordinate) return InvalidArgument(at + ": outside the frame");
  return v;
}

StatusOr<FrameRegion::Box> ParseBox(const json& value,
                                    const std::string& field) {
  if (!value.is_object()) {
    return InvalidArgument(field +
                           ": expected {\"x\", \"y\", \"width\", \"height\"}");
  }
  IOM_RETURN_IF_ERROR(CheckFields(value, {"x", "y", "width", "height"}, field));
  IOM_ASSIGN_OR_RETURN(double x, BoxNumber(value, "x", field));
  IOM_ASSIGN_OR_RETURN(double y, BoxNumber(value, "y", field));
  IOM_ASSIGN_OR_RETURN(double w, BoxNumber(value, "width", field));
  IOM_ASSIGN_OR_RETURN(double h, BoxNumber(value, "height", field));
  // Whole pixels covering the box: a detector's fractional box loses nothing.
  FrameRegion::Box box;
  box.x = static_cast<int>(std::floor(x));
  box.y = static_cast<int>(std::floor(y));
  box.width = static_cast<int>(std::ceil(x + w)) - box.x;
  box.height = static_cast<int>(std::ceil(y + h)) - box.y;
  return box;
}

bool IsPng(std::string_view bytes) {
  static constexpr std::string_view kMagic("\x89PNG\r\n\x1a\n", 8);
  return bytes.substr(0, kMagic.size()) == kMagic;
}

StatusOr<RegionImage> ParseImage(const json& value, const std::string& field,
                                 const RequestLimits& limits,
                                 bool allow_region) {
  RegionImage out;
  const json* text = &value;
  if (value.is_object()) {
    if (allow_region) {
      IOM_RETURN_IF_ERROR(
          CheckFields(value, {"data", "content_type", "region"}, field));
    } else {
      IOM_RETURN_IF_ERROR(CheckFields(value, {"data", "content_type"}, field));
    }
    auto it = value.find("data");
    if (it == value.end()) return InvalidArgument(field + ".data: required");
    text = &*it;
    if (auto r = value.find("region"); r != value.end() && !r->is_null()) {
      IOM_ASSIGN_OR_RETURN(out.region,
                           ParseRegion(*r, field + ".region", limits));
    }
  }
  if (!text->is_string()) {
    return InvalidArgument(field +
                           ": expected {\"data\": \"<base64>\"} or a "
                           "base64 string");
  }
  const std::string& encoded = text->get_ref<const std::string&>();
  if (encoded.size() / 4 * 3 > limits.max_image_bytes + 3) {
    return Status(StatusCode::kPayloadTooLarge,
                  field + ": image larger than " +
                      std::to_string(limits.max_image_bytes) + " bytes");
  }
  StatusOr<std::string> bytes = Base64Decode(encoded);
  if (!bytes.ok()) return bytes.status().WithContext(field);
  if (bytes->empty()) return InvalidArgument(field + ": empty image");
  out.bytes = std::move(bytes).value();
  return out;
}

}  // namespace

StatusOr<std::string> ParseImageField(const json& value,
                                      const std::string& field,
                                      const RequestLimits& limits) {
  IOM_ASSIGN_OR_RETURN(RegionImage image,
                       ParseImage(value, field, limits, false));
  return std::move(image.bytes);
}

StatusOr<RegionImage> ParseRegionImage(const json& value,
                                       const std::string& field,
                                       const RequestLimits& limits) {
  return ParseImage(value, field, limits, true);
}

StatusOr<FrameRegion> ParseRegion(const json& value, const std::string& field,
                                  const RequestLimits& limits) {
  if (!value.is_object()) {
    return InvalidArgument(field +
                           ": expected {\"box\": {...}} or {\"mask\": ...}");
  }
  IOM_RETURN_IF_ERROR(CheckFields(value, {"box", "mask"}, field));
  const bool has_box = value.contains("box") && !value["box"].is_null();
  const bool has_mask = value.contains("mask") && !value["mask"].is_null();
  if (has_box == has_mask) {
    return InvalidArgument(field + ": give exactly one of box and mask");
  }
  FrameRegion region;
  if (has_box) {
    IOM_ASSIGN_OR_RETURN(region.box, ParseBox(value["box"], field + ".box"));
    return region;
  }
  IOM_ASSIGN_OR_RETURN(region.mask_png,
                       ParseImageField(value["mask"], field + ".mask", limits));
  if (!IsPng(region.mask_png)) {
    return InvalidArgument(field + ".mask: expected a PNG");
  }
  return region;
}

json RegionJson(const FrameRegion& region) {
  if (region.box) {
    return {{"box",
             {{"x", region.box->x},
              {"y", region.box->y},
              {"width", region.box->width},
              {"height", region.box->height}}}};
  }
  return {{"mask", {{"data", Base64Encode(region.mask_png)}}}};
}

json RecallFrameJson(const RegionImage& frame) {
  return codec::ImageJson(frame.bytes, frame.region);
}

}  // namespace iom
