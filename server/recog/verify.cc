#include "server/recog/verify.h"

#include <algorithm>
#include <cstring>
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

struct Nearest2 {
  int best = -1;
  int d1 = 1 << 30, d2 = 1 << 30;
};

// ORB's descriptor: 256 binary tests, 32 bytes (DescriptorBytes(kOrb)).
constexpr size_t kOrbBytes = 32;

// Hamming distance of two 32-byte ORB descriptors. Built for the popcnt
// instruction and chosen at run time: OpenCV's generic matcher costs ~5 ms
// per 500×500 pair on this build, this loop a fraction of that.
__attribute__((target("popcnt"))) int Hamming32Popcnt(const uint8_t* a,
                                                      const uint8_t* b) {
  uint64_t x[4], y[4];
  static_assert(sizeof(x) == kOrbBytes);
  std::memcpy(x, a, kOrbBytes);
  std::memcpy(y, b, kOrbBytes);
  return __builtin_popcountll(x[0] ^ y[0]) + __builtin_popcountll(x[1] ^ y[1]) +
         __builtin_popcountll(x[2] ^ y[2]) + __builtin_popcountll(x[3] ^ y[3]);
}

template <typename Distance>
std::vector<Nearest2> Knn2(const KeyView& q, const KeyView& s, Distance dist) {
  const size_t nq = q.keypoints.size(), ns = s.keypoints.size();
  std::vector<Nearest2> out(nq);
  for (size_t i = 0; i < nq; ++i) {
    const uint8_t* a = q.descriptors.data() + i * kOrbBytes;
    Nearest2& n = out[i];
    for (size_t j = 0; j < ns; ++j) {
      const int d = dist(a, s.descriptors.data() + j * kOrbBytes);
      if (d < n.d1) {
        n.d2 = n.d1;
        n.d1 = d;
        n.best = static_cast<int>(j);
      } else if (d < n.d2) {
        n.d2 = d;
      }
    }
  }
  return out;
}

// 2-NN by brute force: the popcnt loop for ORB, cv::BFMatcher otherwise.
std::vector<Nearest2> TwoNearest(const KeyView& q, const KeyView& s) {
  if (q.local_kind == LocalFeatureKind::kOrb &&
      __builtin_cpu_supports("popcnt")) {
    return Knn2(q, s, Hamming32Popcnt);
  }
  const int norm =
      q.local_kind == LocalFeatureKind::kSift ? cv::NORM_L2 : cv::NORM_HAMMING;
  std::vector<std::vector<cv::DMatch>> knn;
  cv::BFMatcher(norm).knnMatch(DescriptorMat(q), DescriptorMat(s), knn, 2);
  std::vector<Nearest2> out(knn.size());
  for (size_t i = 0; i < knn.size(); ++i) {
    if (knn[i].empty()) continue;
    // Distances scaled to integers keep one code path (L2 for SIFT).
    out[i].best = knn[i][0].trainIdx;
    out[i].d1 = static_cast<int>(knn[i][0].distance * 16);
    if (knn[i].size() > 1)
      out[i].d2 = static_cast<int>(knn[i][1].distance * 16);
  }
  return out;
}

// Ratio test, then one match per stored keypoint (the closest), so a
// repeated texture cannot vote many times for one point.
std::vector<cv::DMatch> PutativeMatches(const KeyView& query,
                                        const KeyView& stored, double ratio,
                                        std::vector<int>* nearest) {
  const std::vector<Nearest2> nn = TwoNearest(query, stored);
  nearest->resize(nn.size());
  for (size_t i = 0; i < nn.size(); ++i) (*nearest)[i] = nn[i].d1;
  std::vector<int> best_for_train(stored.keypoints.size(), -1);
  std::vector<cv::DMatch> good;
  for (size_t i = 0; i < nn.size(); ++i) {
    const Nearest2& n = nn[i];
    if (n.best < 0 || n.d1 > ratio * n.d2) continue;
    const cv::DMatch m(static_cast<int>(i), n.best, static_cast<float>(n.d1));
    int& slot = best_for_train[n.best];
    if (slot >= 0 && good[slot].distance <= m.distance) continue;
    if (slot >= 0) {
      good[slot] = m;
    } else {
      slot = static_cast<int>(good.size());
      good.push_back(m);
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

// Area of the bounding box of the points (those set in `mask`, if any).
double BoxArea(const std::vector<cv::Point2f>& points,
               const std::vector<uchar>* mask) {
  float x0 = 1e9f, y0 = 1e9f, x1 = -1e9f, y1 = -1e9f;
  for (size_t i = 0; i < points.size(); ++i) {
    if (mask != nullptr && !(*mask)[i]) continue;
    x0 = std::min(x0, points[i].x);
    y0 = std::min(y0, points[i].y);
    x1 = std::max(x1, points[i].x);
    y1 = std::max(y1, points[i].y);
  }
  return x1 < x0 ? 0.0 : double{x1 - x0} * (y1 - y0);
}

// The share of the query frame spanned by the inliers' bounding box: a match
// confined to a small patch (a keypad, a logo, a stretch of floor that many
// objects share) is weaker evidence than one spread over the whole object.
double InlierArea(const std::vector<cv::Point2f>& points,
                  const std::vector<uchar>& mask, const KeyView& query) {
  const double frame = static_cast<double>(query.width) * query.height;
  if (frame <= 0) return 0;
  return std::min(1.0, BoxArea(points, &mask) / frame);
}

// Share of the stored view's keypoint extent that the inliers span there.
double Coverage(const std::vector<cv::Point2f>& dst,
                const std::vector<uchar>& mask, const KeyView& stored) {
  std::vector<cv::Point2f> all;
  all.reserve(stored.keypoints.size());
  for (const Keypoint& k : stored.keypoints) all.emplace_back(k.x, k.y);
  const double extent = BoxArea(all, nullptr);
  return extent <= 0 ? 0 : std::min(1.0, BoxArea(dst, &mask) / extent);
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
        PutativeMatches(query, stored, config.ratio, &result.nearest);
    result.matches = static_cast<int>(good.size());
    if (result.matches < std::min(config.min_inliers, config.min_weak_matches))
      return result;
    std::vector<cv::Point2f> src, dst;
    for (const cv::DMatch& m : good) {
      const Keypoint& a = query.keypoints[m.queryIdx];
      const Keypoint& b = stored.keypoints[m.trainIdx];
      src.emplace_back(a.x, a.y);
      dst.emplace_back(b.x, b.y);
    }
    std::vector<uchar> mask;
    const cv::Mat h =
        cv::findHomography(src, dst, cv::USAC_MAGSAC, config.reproj_threshold,
                           mask, config.max_iterations, config.confidence);
    const int inliers = cv::countNonZero(mask);
    if (!Plausible(h, src, mask)) return result;
    result.weak_inliers = inliers;
    if (inliers >= config.min_inliers) {
      result.inliers = inliers;
      result.inlier_area = InlierArea(src, mask, query);
      result.coverage = Coverage(dst, mask, stored);
      for (size_t i = 0; i < good.size(); ++i) {
        if (mask[i]) result.inlier_queries.push_back(good[i].queryIdx);
      }
    }
  } catch (const cv::Exception&) {
    // Degenerate point sets make the estimator throw; that is "no geometry".
    result.inliers = 0;
    result.weak_inliers = 0;
    result.inlier_queries.clear();
  }
  return result;
}

}  // namespace iom::recog
