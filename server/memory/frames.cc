#include "server/memory/frames.h"

namespace iom::memory {
namespace {

std::string Size(int width, int height) {
  return std::to_string(width) + "x" + std::to_string(height);
}

// One axis of a box: [start, start + extent) must lie in [0, limit).
Status CheckSpan(int start, int extent, int limit, const std::string& field,
                 const char* start_name, const char* extent_name,
                 const char* limit_name) {
  if (start >= limit) {
    return InvalidArgument(field + "." + start_name + ": " +
                           std::to_string(start) + " is outside the frame (" +
                           limit_name + " " + std::to_string(limit) + ")");
  }
  if (extent > limit - start) {
    return InvalidArgument(field + "." + extent_name + ": the box reaches " +
                           std::to_string(start + extent) +
                           ", outside the frame (" + limit_name + " " +
                           std::to_string(limit) + ")");
  }
  return Status::Ok();
}

}  // namespace

Status CheckRegion(const FrameRegion& region, const recog::ImageInfo& frame,
                   const recog::ImageLimits& limits, const std::string& field) {
  if (region.box) {
    const std::string at = field + ".box";
    IOM_RETURN_IF_ERROR(CheckSpan(region.box->x, region.box->width,
                                  frame.width, at, "x", "width", "width"));
    return CheckSpan(region.box->y, region.box->height, frame.height, at, "y",
                     "height", "height");
  }
  const std::string at = field + ".mask";
  StatusOr<recog::ImageInfo> mask = recog::InspectImage(region.mask_png, limits);
  if (!mask.ok()) {
    // Whatever the gate says of a frame, a bad mask is a bad field: 400.
    return InvalidArgument(at + ": " + std::string(mask.status().message()));
  }
  if (mask->format != recog::ImageFormat::kPng) {
    return InvalidArgument(at + ": expected a PNG");
  }
  if (mask->width != frame.width || mask->height != frame.height) {
    return InvalidArgument(at + ": " + Size(mask->width, mask->height) +
                           " pixels, the frame is " +
                           Size(frame.width, frame.height));
  }
  return Status::Ok();
}

StatusOr<recog::ImageInfo> InspectFrame(const FrameRef& frame,
                                        const recog::ImageLimits& limits) {
  StatusOr<recog::ImageInfo> info = recog::InspectImage(frame.bytes, limits);
  if (!info.ok()) return info.status().WithContext(frame.field);
  if (frame.region != nullptr && frame.region->has_value()) {
    IOM_RETURN_IF_ERROR(
        CheckRegion(**frame.region, *info, limits, frame.region_field));
  }
  return info;
}

recog::PrepareOptions PrepareOptionsFor(const std::optional<FrameRegion>& region,
                                        std::optional<QrMode> qr,
                                        bool key_view_jpeg) {
  recog::PrepareOptions options;
  options.key_view_jpeg = key_view_jpeg;
  options.qr = qr;
  options.region = region;
  return options;
}

StatusOr<recog::PreparedImage> PrepareFrame(const recog::Recognizer& recognizer,
                                            const FrameRef& frame,
                                            std::optional<QrMode> qr,
                                            bool key_view_jpeg) {
  static const std::optional<FrameRegion> kNone;
  const std::optional<FrameRegion>& region =
      frame.region != nullptr ? *frame.region : kNone;
  StatusOr<recog::PreparedImage> prepared = recognizer.Prepare(
      frame.bytes, PrepareOptionsFor(region, qr, key_view_jpeg));
  if (prepared.ok()) return prepared;
  // The recognizer names a bad region "region.box: ..." or "region.mask:
  // ..." (a mask with no object pixel); say whose region it was.
  const std::string_view message = prepared.status().message();
  if (region && message.rfind("region", 0) == 0) {
    return Status(prepared.status().code(),
                  frame.region_field + std::string(message.substr(6)));
  }
  return prepared.status().WithContext(frame.field);
}

}  // namespace iom::memory
