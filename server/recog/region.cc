#include "server/recog/region.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "server/recog/cv_image.h"

namespace iom::recog {
namespace {

// Context kept around the object's box, as a share of its sides: the local
// features' patches (31 px) near the object's outline need pixels beyond
// it, but the colour histogram and keypoint detection stay inside.
constexpr double kContextShare = 0.1;

std::string FrameSize(const ImageInfo& f) {
  return std::to_string(f.width) + "x" + std::to_string(f.height);
}

StatusOr<RegionPlan> PlanBox(const RegionBox& b, const ImageInfo& frame) {
  if (b.width <= 0 || b.height <= 0) {
    return InvalidArgument("region.box: empty (width " +
                           std::to_string(b.width) + ", height " +
                           std::to_string(b.height) + ")");
  }
  const int64_t right = int64_t{b.x} + b.width;
  const int64_t bottom = int64_t{b.y} + b.height;
  if (b.x < 0 || b.y < 0 || right > frame.width || bottom > frame.height) {
    return InvalidArgument(
        "region.box: (" + std::to_string(b.x) + ", " + std::to_string(b.y) +
        ") " + std::to_string(b.width) + "x" + std::to_string(b.height) +
        " is outside the " + FrameSize(frame) + " frame");
  }
  RegionPlan plan;
  plan.box = cv::Rect(b.x, b.y, b.width, b.height);
  plan.whole_frame = false;
  return plan;
}

StatusOr<cv::Mat> DecodeMask(const std::string& png) {
  cv::Mat raw;
  try {
    const cv::Mat buf(1, static_cast<int>(png.size()), CV_8U,
                      const_cast<char*>(png.data()));
    raw = cv::imdecode(buf, cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception& e) {
    return InvalidArgument(std::string("region.mask: decoder error: ") +
                           e.what());
  }
  if (raw.empty()) return InvalidArgument("region.mask: corrupt PNG data");
  // Nonzero in any colour channel (an alpha channel is ignored).
  std::vector<cv::Mat> channels;
  cv::split(raw, channels);
  if (channels.size() == 4) channels.pop_back();
  cv::Mat mask = cv::Mat::zeros(raw.size(), CV_8U);
  for (const cv::Mat& c : channels) {
    cv::Mat nz;
    cv::compare(c, 0, nz, cv::CMP_NE);
    mask |= nz;
  }
  return mask;
}

StatusOr<RegionPlan> PlanMask(const std::string& png, const ImageInfo& frame,
                              const ImageLimits& limits) {
  StatusOr<ImageInfo> info = InspectImage(png, limits);
  if (!info.ok()) {
    return InvalidArgument("region.mask: " + info.status().message());
  }
  if (info->format != ImageFormat::kPng) {
    return InvalidArgument("region.mask: not a PNG");
  }
  if (info->width != frame.width || info->height != frame.height) {
    return InvalidArgument("region.mask: " + FrameSize(*info) +
                           ", the frame is " + FrameSize(frame));
  }
  RegionPlan plan;
  IOM_ASSIGN_OR_RETURN(plan.mask, DecodeMask(png));
  if (plan.mask.cols != frame.width || plan.mask.rows != frame.height) {
    return InvalidArgument("region.mask: decoded size differs from header");
  }
  plan.box = cv::boundingRect(plan.mask);
  if (plan.box.empty()) return InvalidArgument("region.mask: no object pixel");
  plan.whole_frame = false;
  return plan;
}

// A rectangle at 1/scale, widened to whole pixels and kept inside `size`.
cv::Rect Scaled(const cv::Rect& r, int scale, cv::Size size) {
  const int x0 = r.x / scale, y0 = r.y / scale;
  const int x1 = (r.x + r.width + scale - 1) / scale;
  const int y1 = (r.y + r.height + scale - 1) / scale;
  return cv::Rect(x0, y0, std::max(1, x1 - x0), std::max(1, y1 - y0)) &
         cv::Rect(cv::Point(0, 0), size);
}

}  // namespace

StatusOr<RegionPlan> PlanRegion(const std::optional<Region>& region,
                                const ImageInfo& frame,
                                const ImageLimits& limits) {
  if (!region.has_value()) {
    RegionPlan plan;
    plan.box = cv::Rect(0, 0, frame.width, frame.height);
    return plan;
  }
  const bool has_mask = !region->mask_png.empty();
  if (region->box.has_value() == has_mask) {
    return InvalidArgument("region: give either a box or a mask");
  }
  try {
    if (region->box.has_value()) return PlanBox(*region->box, frame);
    return PlanMask(region->mask_png, frame, limits);
  } catch (const cv::Exception& e) {
    return InvalidArgument(std::string("region.mask: ") + e.what());
  }
}

int DecodeScale(const cv::Rect& box, int needed_side) {
  const int longest = std::max(box.width, box.height);
  for (int scale : {8, 4, 2}) {
    if (longest / scale >= needed_side) return scale;
  }
  return 1;
}

RegionCrop CropRegion(const cv::Mat& decoded, int scale,
                      const RegionPlan& plan) {
  RegionCrop crop;
  if (plan.whole_frame) {
    crop.image = decoded;
    crop.object = cv::Rect(0, 0, decoded.cols, decoded.rows);
    return crop;
  }
  const cv::Rect object = Scaled(plan.box, scale, decoded.size());
  const int mx = static_cast<int>(std::lround(object.width * kContextShare));
  const int my = static_cast<int>(std::lround(object.height * kContextShare));
  const cv::Rect outer =
      cv::Rect(object.x - mx, object.y - my, object.width + 2 * mx,
               object.height + 2 * my) &
      cv::Rect(0, 0, decoded.cols, decoded.rows);
  crop.image = decoded(outer);
  crop.object = object - outer.tl();
  crop.mask = cv::Mat::zeros(crop.image.size(), CV_8U);
  if (plan.mask.empty()) {
    crop.mask(crop.object).setTo(255);
    return crop;
  }
  cv::Mat small;
  if (scale == 1) {
    small = plan.mask;
  } else {
    cv::resize(plan.mask, small, decoded.size(), 0, 0, cv::INTER_NEAREST);
  }
  small(outer).copyTo(crop.mask);
  return crop;
}

}  // namespace iom::recog
