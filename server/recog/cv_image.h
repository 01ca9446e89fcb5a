// Internal: the OpenCV codec adapter. Only server/recog includes this.
//
// Every OpenCV call that can throw is wrapped here and in the other .cc
// files of this folder; a cv::Exception never crosses the library boundary.
#ifndef IOM_SERVER_RECOG_CV_IMAGE_H_
#define IOM_SERVER_RECOG_CV_IMAGE_H_

#include <opencv2/core.hpp>
#include <string>
#include <string_view>

#include "proto/status.h"
#include "server/recog/image.h"

namespace iom::recog {

// Gates `bytes` with InspectImage, then decodes to 8-bit BGR. A decode that
// fails or yields other dimensions than the header declared is
// kInvalidArgument. `scale` 2, 4 or 8 decodes at that reduction (a JPEG's
// DCT scaling: much cheaper than decoding in full and shrinking); the size
// is then the header's divided by `scale`, rounded up.
StatusOr<cv::Mat> DecodeImage(std::string_view bytes, const ImageLimits& limits,
                              ImageInfo* info, int scale = 1);

// Shrinks `image` so that its longest side is at most `max_side` (INTER_AREA,
// never enlarges). Returns `image` itself when already small enough.
cv::Mat ShrinkToFit(const cv::Mat& image, int max_side);

// Baseline JPEG of `image` at `quality` (1..100).
StatusOr<std::string> EncodeJpeg(const cv::Mat& image, int quality);

}  // namespace iom::recog

#endif  // IOM_SERVER_RECOG_CV_IMAGE_H_
