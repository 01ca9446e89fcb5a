// Internal: the region of a frame the key is computed on (a detector's box
// or a segmentation mask, PrepareOptions::region), and the decode scale the
// key needs.
#ifndef IOM_SERVER_RECOG_REGION_H_
#define IOM_SERVER_RECOG_REGION_H_

#include <opencv2/core.hpp>
#include <optional>

#include "proto/status.h"
#include "server/recog/image.h"
#include "server/recog/recognizer.h"

namespace iom::recog {

// A checked region in pixels of the frame as sent.
struct RegionPlan {
  cv::Rect box;  // the object's bounding box; the whole frame without one
  cv::Mat mask;  // CV_8U of the frame's size, 255 on the object; or empty
  bool whole_frame = true;
};

// Checks `region` against the frame (header only). kInvalidArgument naming
// "region.box" (empty, outside the frame), "region.mask" (not a PNG, not
// the frame's size, no object pixel) or "region" (neither or both given).
StatusOr<RegionPlan> PlanRegion(const std::optional<Region>& region,
                                const ImageInfo& frame,
                                const ImageLimits& limits);

// The largest JPEG decode reduction (1, 2, 4 or 8) that keeps the longest
// side of `box` at or above `needed_side` pixels.
int DecodeScale(const cv::Rect& box, int needed_side);

// What the key is computed on, cut from the frame decoded at 1/scale.
struct RegionCrop {
  cv::Mat image;   // the object's box plus some context
  cv::Mat mask;    // CV_8U like image, 255 where the key may look; or empty
  cv::Rect object; // the object's box within `image`
};
// Throws cv::Exception (callers catch).
RegionCrop CropRegion(const cv::Mat& decoded, int scale,
                      const RegionPlan& plan);

}  // namespace iom::recog

#endif  // IOM_SERVER_RECOG_REGION_H_
