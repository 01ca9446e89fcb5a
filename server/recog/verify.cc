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

// A homography that mirrors or collapses the object is not a view change.
// The local area scale at point p is det(H) / w(p)^3 (w the projective
// denominator); it is checked at the centroid of the inliers, where the
// object is, not at the image origin.
bool Plausible(const cv::Mat& h, const std::vector<cv::Point2f>& src,
               const std::vector<uchar>& mask) {
  if (h.empty()) return false;
  cv::Point2d c(0, 0);
  int n = 0;
  for (size_t i = 0; i < src.size(); ++i) {
    if (!mask[i]) continue;
    c += cv::Point2d(src[i]);
    ++n;
  }
  if (n == 0) return false;
  c /= n;
  const double w =
      h.at<double>(2, 0) * c.x + h.at<double>(2, 1) * c.y + h.at<double>(2, 2);
  if (w <= 0) return false;
  const double scale = cv::determinant(h) / (w * w * w);
  return scale > 1.0 / 16 && scale < 16;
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
    const int inliers = cv::countNonZero(mask);
    if (inliers >= config.min_inliers && Plausible(h, src, mask)) {
      result.inliers = inliers;
    }
  } catch (const cv::Exception&) {
    // Degenerate point sets make the estimator throw; that is "no geometry".
    result.inliers = 0;
  }
  return result;
}

}  // namespace iom::recog
