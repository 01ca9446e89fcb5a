#include "server/recog/verify.h"

#include <opencv2/calib3d.hpp>
#include <opencv2/features2d.hpp>
#include <vector>

namespace iom::recog {
namespace {

cv::Mat DescriptorMat(const KeyView& key) {
  const int bytes = DescriptorBytes(key.local_kind);
  return cv::Mat(static_cast<int>(key.keypoints.size()), bytes, CV_8U,
                 const_cast<uint8_t*>(key.descriptors.data()));
}

// Ratio test, then one match per stored keypoint (the closest), so a
// repeated texture cannot vote many times for one point.
std::vector<cv::DMatch> PutativeMatches(const KeyView& query,
                                        const KeyView& stored, double ratio) {
  const int norm = query.local_kind == LocalFeatureKind::kSift
                       ? cv::NORM_L2
                       : cv::NORM_HAMMING;
  cv::BFMatcher matcher(norm);
  std::vector<std::vector<cv::DMatch>> knn;
  matcher.knnMatch(DescriptorMat(query), DescriptorMat(stored), knn, 2);
  std::vector<int> best_for_train(stored.keypoints.size(), -1);
  std::vector<cv::DMatch> good;
  for (const auto& m : knn) {
    if (m.empty()) continue;
    if (m.size() == 2 && m[0].distance > ratio * m[1].distance) continue;
    int& slot = best_for_train[m[0].trainIdx];
    if (slot >= 0 && good[slot].distance <= m[0].distance) continue;
    if (slot >= 0) {
      good[slot] = m[0];
    } else {
      slot = static_cast<int>(good.size());
      good.push_back(m[0]);
    }
  }
  return good;
}

// A homography that mirrors or collapses the view is not a camera motion.
bool Plausible(const cv::Mat& h) {
  if (h.empty()) return false;
  const double det = h.at<double>(0, 0) * h.at<double>(1, 1) -
                     h.at<double>(0, 1) * h.at<double>(1, 0);
  return det > 1.0 / 25 && det < 25;
}

}  // namespace

LocalMatch VerifyLocal(const KeyView& query, const KeyView& stored,
                       const VerifyConfig& config) {
  LocalMatch result;
  if (query.local_kind != stored.local_kind ||
      query.local_kind == LocalFeatureKind::kNone ||
      query.keypoints.size() < 2 || stored.keypoints.size() < 2) {
    return result;
  }
  try {
    const std::vector<cv::DMatch> good =
        PutativeMatches(query, stored, config.ratio);
    result.matches = static_cast<int>(good.size());
    if (result.matches < config.min_matches) return result;
    std::vector<cv::Point2f> src, dst;
    for (const cv::DMatch& m : good) {
      const Keypoint& a = query.keypoints[m.queryIdx];
      const Keypoint& b = stored.keypoints[m.trainIdx];
      src.emplace_back(a.x, a.y);
      dst.emplace_back(b.x, b.y);
    }
    std::vector<uchar> mask;
    const cv::Mat h = cv::findHomography(
        src, dst, cv::USAC_MAGSAC, config.reproj_threshold, mask, 2000, 0.995);
    if (Plausible(h)) result.inliers = cv::countNonZero(mask);
  } catch (const cv::Exception&) {
    // Degenerate point sets make the estimator throw; that is "no geometry".
    result.inliers = 0;
  }
  return result;
}

}  // namespace iom::recog
