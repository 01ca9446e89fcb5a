#include "server/recog/features.h"

#include <algorithm>
#include <cmath>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include "server/recog/cv_image.h"

namespace iom::recog {
namespace {

// Colour descriptor layout: a joint hue × saturation × value histogram of
// every pixel, 18 × 4 × 3 bins, hue soft-assigned to its two nearest bins
// (hue is circular, and hard boundaries flip under small lighting changes).
// Measured against a chroma-only layout that left out dark and grey pixels
// (docs/recognition.md): keeping value bins was better both in clutter and
// under lighting changes.
constexpr int kHueBins = 18, kSatBins = 4, kValBins = 3;
// Colour does not need full resolution.
constexpr int kGlobalMaxSide = 256;
// Width of the centre weighting, as a fraction of each image side.
constexpr float kCentreSigma = 0.22f;
// The same for the keypoint budget (wider: object outlines matter).
constexpr float kKeypointSigma = 0.3f;
// Detected before the grid spread keeps max_features: the spread needs
// candidates in every cell, and clutter takes most of the strongest.
constexpr int kOverDetect = 4;
// ORB's pyramid (OpenCV's defaults: 8 levels 1.2 apart, 1.2^7 = 3.6x of
// scale) and its 31-px patch; the border left out equals the patch.
constexpr float kOrbScaleFactor = 1.2f;
constexpr int kOrbLevels = 8, kOrbPatchSize = 31, kOrbEdgeThreshold = 31;
// A lower FAST threshold than the default 20: object faces under indoor
// light are low-contrast.
constexpr int kOrbFastThreshold = 12;

void AddPixel(const cv::Vec3b& hsv, float weight, float* hist) {
  const int sb = hsv[1] * kSatBins / 256, vb = hsv[2] * kValBins / 256;
  const float hf = hsv[0] * (kHueBins / 180.0f) - 0.5f;
  const float fl = std::floor(hf);
  const float w1 = hf - fl;
  const int h0 = (static_cast<int>(fl) + kHueBins) % kHueBins;
  const int h1 = (h0 + 1) % kHueBins;
  const int sv = sb * kValBins + vb;
  hist[h0 * kSatBins * kValBins + sv] += weight * (1.0f - w1);
  hist[h1 * kSatBins * kValBins + sv] += weight * w1;
}

// Hellinger mapping (square root) then unit length: the dot product of two
// descriptors is then the Bhattacharyya coefficient of the histograms.
void HellingerNormalize(std::vector<float>* v) {
  double norm = 0;
  for (float& x : *v) {
    x = std::sqrt(x);
    norm += double{x} * x;
  }
  if (norm <= 0) return;
  const float inv = static_cast<float>(1.0 / std::sqrt(norm));
  for (float& x : *v) x *= inv;
}

cv::Ptr<cv::Feature2D> MakeDetector(const KeyConfig& c) {
  switch (c.local_kind) {
    case LocalFeatureKind::kOrb:
      // Over-detect; SpreadKeypoints trims to max_features.
      return cv::ORB::create(c.max_features * kOverDetect, kOrbScaleFactor,
                             kOrbLevels, kOrbEdgeThreshold, 0, 2,
                             cv::ORB::HARRIS_SCORE, kOrbPatchSize,
                             kOrbFastThreshold);
    case LocalFeatureKind::kAkaze:
      return cv::AKAZE::create(cv::AKAZE::DESCRIPTOR_MLDB, 0, 3, 0.0008f);
    case LocalFeatureKind::kSift:
      return cv::SIFT::create(c.max_features * kOverDetect, 3, 0.03, 10, 1.6,
                              CV_8U);
    case LocalFeatureKind::kNone:
      break;
  }
  return nullptr;
}

void StoreLocal(const std::vector<cv::KeyPoint>& kps, const cv::Mat& desc,
                KeyView* key) {
  const int bytes = DescriptorBytes(key->local_kind);
  key->keypoints.clear();
  key->descriptors.clear();
  if (desc.empty() || desc.cols != bytes || desc.type() != CV_8U) return;
  key->keypoints.reserve(kps.size());
  key->descriptors.resize(kps.size() * bytes);
  for (size_t i = 0; i < kps.size(); ++i) {
    const cv::KeyPoint& k = kps[i];
    // class_id: the keypoint's row in `desc` (ComputeBuiltinKey).
    if (k.class_id < 0 || k.class_id >= desc.rows) continue;
    key->keypoints.push_back({k.pt.x, k.pt.y, k.size, k.angle});
    std::copy_n(desc.ptr<uint8_t>(k.class_id), bytes,
                key->descriptors.begin() + (key->keypoints.size() - 1) * bytes);
  }
  key->descriptors.resize(key->keypoints.size() * bytes);
}

// Weight of a point by its distance from the image centre (see the colour
// descriptor: the object sits near the middle of a robot's view).
float CentreWeight(cv::Point2f p, cv::Size size, float sigma) {
  const float dx = (p.x - size.width / 2.0f) / (sigma * size.width);
  const float dy = (p.y - size.height / 2.0f) / (sigma * size.height);
  return std::exp(-0.5f * (dx * dx + dy * dy));
}

// Keeps at most max_features keypoints spread over the image: each cell of
// a grid first keeps its strongest share, then the strongest of the rest
// fill the budget. Without this, high-contrast clutter (text, checkered
// cloth) takes the whole budget and the object gets no features. Cells near
// the centre get larger shares and the rest is ranked by centre-weighted
// response, so the budget goes to the object rather than the background.
void SpreadKeypoints(int max_features, cv::Size size,
                     std::vector<cv::KeyPoint>* kps) {
  if (max_features <= 0 || kps->size() <= static_cast<size_t>(max_features)) {
    return;
  }
  constexpr int kCols = 8, kRows = 6;
  const float base = std::max(1.0f, max_features / (kCols * kRows) / 2.0f);
  for (cv::KeyPoint& k : *kps) {
    k.response *= CentreWeight(k.pt, size, kKeypointSigma);
  }
  std::sort(kps->begin(), kps->end(),
            [](const cv::KeyPoint& a, const cv::KeyPoint& b) {
              return a.response > b.response;
            });
  std::vector<size_t> per_cell(kCols * kRows, 0);
  std::vector<cv::KeyPoint> kept, rest;
  for (const cv::KeyPoint& k : *kps) {
    const int cx =
        std::clamp(static_cast<int>(k.pt.x * kCols / size.width), 0, kCols - 1);
    const int cy = std::clamp(static_cast<int>(k.pt.y * kRows / size.height), 0,
                              kRows - 1);
    const cv::Point2f centre((cx + 0.5f) * size.width / kCols,
                             (cy + 0.5f) * size.height / kRows);
    const size_t quota = static_cast<size_t>(
        std::lround(2.0f * base * CentreWeight(centre, size, kKeypointSigma)));
    size_t& n = per_cell[cy * kCols + cx];
    (n++ < quota ? kept : rest).push_back(k);
  }
  for (const cv::KeyPoint& k : rest) {
    if (kept.size() >= static_cast<size_t>(max_features)) break;
    kept.push_back(k);
  }
  if (kept.size() > static_cast<size_t>(max_features)) {
    kept.resize(max_features);
  }
  *kps = std::move(kept);
}

}  // namespace

StatusOr<cv::Mat> ToWorkingImage(const cv::Mat& bgr, const KeyConfig& config) {
  try {
    cv::Mat work = ShrinkToFit(bgr, config.work_max_side);
    const int shortest = std::min(work.cols, work.rows);
    if (shortest < config.work_min_side) {
      const double f = static_cast<double>(config.work_min_side) / shortest;
      cv::resize(work, work, cv::Size(), f, f, cv::INTER_LINEAR);
    }
    return work;
  } catch (const cv::Exception& e) {
    return Internal(std::string("resize: ") + e.what());
  }
}

std::vector<float> GlobalDescriptor(const cv::Mat& bgr, const cv::Mat& mask) {
  std::vector<float> hist(kGlobalDims, 0.0f);
  cv::Mat hsv, weight;
  cv::cvtColor(ShrinkToFit(bgr, kGlobalMaxSide), hsv, cv::COLOR_BGR2HSV);
  if (!mask.empty()) {
    // INTER_AREA: a pixel on the mask's edge counts by its covered share.
    cv::resize(mask, weight, hsv.size(), 0, 0, cv::INTER_AREA);
  }
  // The object a robot is about to handle sits near the middle of its
  // view: weight pixels by a centred Gaussian so the background, which
  // changes with every approach, counts for less.
  const float sx = kCentreSigma * hsv.cols, sy = kCentreSigma * hsv.rows;
  std::vector<float> wx(hsv.cols);
  for (int x = 0; x < hsv.cols; ++x) {
    const float d = (x + 0.5f - hsv.cols / 2.0f) / sx;
    wx[x] = std::exp(-0.5f * d * d);
  }
  for (int y = 0; y < hsv.rows; ++y) {
    const float dy = (y + 0.5f - hsv.rows / 2.0f) / sy;
    const float wy = std::exp(-0.5f * dy * dy);
    const cv::Vec3b* row = hsv.ptr<cv::Vec3b>(y);
    const uint8_t* m = weight.empty() ? nullptr : weight.ptr<uint8_t>(y);
    for (int x = 0; x < hsv.cols; ++x) {
      const float w = m == nullptr ? 1.0f : m[x] / 255.0f;
      if (w > 0) AddPixel(row[x], w * wx[x] * wy, hist.data());
    }
  }
  HellingerNormalize(&hist);
  return hist;
}

Status ComputeBuiltinKey(const cv::Mat& bgr, const KeyConfig& config,
                         KeyView* key, const cv::Mat& mask) {
  try {
    key->width = bgr.cols;
    key->height = bgr.rows;
    key->global = GlobalDescriptor(bgr, mask);
    key->local_kind = config.local_kind;
    cv::Ptr<cv::Feature2D> detector = MakeDetector(config);
    if (detector == nullptr) return Status::Ok();
    cv::Mat gray, desc;
    cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
    std::vector<cv::KeyPoint> kps;
    // One pass: detect() then compute() would build the scale pyramid
    // twice; describing the over-detected keypoints costs less than that.
    detector->detectAndCompute(gray, mask, kps, desc);
    for (size_t i = 0; i < kps.size(); ++i) {
      kps[i].class_id = static_cast<int>(i);  // its descriptor row
    }
    SpreadKeypoints(config.max_features, gray.size(), &kps);
    StoreLocal(kps, desc, key);
  } catch (const cv::Exception& e) {
    return Internal(std::string("feature extraction: ") + e.what());
  }
  return Status::Ok();
}

}  // namespace iom::recog
