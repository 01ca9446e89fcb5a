// Internal: computing the built-in key of one image (global descriptor and
// local features) with OpenCV.
#ifndef IOM_SERVER_RECOG_FEATURES_H_
#define IOM_SERVER_RECOG_FEATURES_H_

#include <opencv2/core.hpp>

#include "proto/status.h"
#include "server/recog/key_view.h"

namespace iom::recog {

// Resizes a decoded BGR frame to the working size of `config`.
StatusOr<cv::Mat> ToWorkingImage(const cv::Mat& bgr, const KeyConfig& config);

// Global colour descriptor of a BGR working image (see features.cc for the
// layout), L2-normalised. With a mask (CV_8U, the image's size), pixels
// count in proportion to it (0: not at all).
std::vector<float> GlobalDescriptor(const cv::Mat& bgr,
                                    const cv::Mat& mask = cv::Mat());
inline constexpr int kGlobalDims = 18 * 4 * 3;

// Fills width, height, global and the local features of `key` from a BGR
// working image. With a mask (CV_8U, the image's size, nonzero: the
// object), colour comes from the mask and keypoints are detected in it
// (their patches may reach past it). Catches cv::Exception.
Status ComputeBuiltinKey(const cv::Mat& bgr, const KeyConfig& config,
                         KeyView* key, const cv::Mat& mask = cv::Mat());

}  // namespace iom::recog

#endif  // IOM_SERVER_RECOG_FEATURES_H_
