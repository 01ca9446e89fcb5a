#include "server/recog/shape_cue.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <opencv2/imgproc.hpp>

#include "server/recog/cv_image.h"

namespace iom::recog {
namespace {

// Edges do not need full resolution, and a small image keeps the cue
// well under a millisecond.
constexpr int kShapeMaxSide = 128;
// As the colour descriptor's centre weighting (features.cc).
constexpr float kCentreSigma = 0.22f;
// Boundary of the inner ring, in units of the centre sigma.
constexpr float kInnerRadius = 1.0f;
// Gradient magnitudes below this (of 255 per pixel) are sensor noise.
constexpr float kMinMagnitude = 8.0f;

}  // namespace

std::vector<uint8_t> ShapeCue(const cv::Mat& bgr, const cv::Mat& mask) {
  cv::Mat gray, gx, gy, weight;
  cv::cvtColor(ShrinkToFit(bgr, kShapeMaxSide), gray, cv::COLOR_BGR2GRAY);
  cv::Sobel(gray, gx, CV_32F, 1, 0, 3, 0.25);
  cv::Sobel(gray, gy, CV_32F, 0, 1, 3, 0.25);
  if (!mask.empty()) {
    cv::resize(mask, weight, gray.size(), 0, 0, cv::INTER_AREA);
  }
  std::vector<double> hist(kShapeCueBytes, 0.0);
  const float sx = kCentreSigma * gray.cols, sy = kCentreSigma * gray.rows;
  for (int y = 0; y < gray.rows; ++y) {
    const float dy = (y + 0.5f - gray.rows / 2.0f) / sy;
    const float* px = gx.ptr<float>(y);
    const float* py = gy.ptr<float>(y);
    const uint8_t* m = weight.empty() ? nullptr : weight.ptr<uint8_t>(y);
    for (int x = 0; x < gray.cols; ++x) {
      const float mag = std::hypot(px[x], py[x]);
      if (mag < kMinMagnitude) continue;
      const float dx = (x + 0.5f - gray.cols / 2.0f) / sx;
      const float r2 = dx * dx + dy * dy;
      const float w =
          mag * std::exp(-0.5f * r2) * (m == nullptr ? 1.0f : m[x] / 255.0f);
      if (w <= 0) continue;
      // Unsigned orientation in [0, kShapeOrientations), soft-assigned to
      // its two nearest bins: a hard boundary flips on a small turn.
      float a = std::atan2(py[x], px[x]);
      if (a < 0) a += std::numbers::pi_v<float>;
      const float f = a * (kShapeOrientations / std::numbers::pi_v<float>)-0.5f;
      const float fl = std::floor(f);
      const int b0 =
          (static_cast<int>(fl) + kShapeOrientations) % kShapeOrientations;
      const int b1 = (b0 + 1) % kShapeOrientations;
      const int ring = r2 < kInnerRadius * kInnerRadius ? 0 : 1;
      hist[ring * kShapeOrientations + b0] += w * (1.0f - (f - fl));
      hist[ring * kShapeOrientations + b1] += w * (f - fl);
    }
  }
  // Unit length, no Hellinger mapping: the square root flattened every
  // object's histogram towards the same broad spread (turned views of one
  // object and unrelated objects both scored 0.94-0.99 on COIL).
  double norm = 0;
  for (double h : hist) norm += h * h;
  if (norm <= 0) return {};
  std::vector<uint8_t> cue(kShapeCueBytes);
  for (int i = 0; i < kShapeCueBytes; ++i) {
    cue[i] =
        static_cast<uint8_t>(std::lround(255.0 * hist[i] / std::sqrt(norm)));
  }
  return cue;
}

double ShapeSimilarity(const std::vector<uint8_t>& a,
                       const std::vector<uint8_t>& b) {
  if (a.empty() || a.size() != b.size()) return 0;
  int64_t dot = 0, na = 0, nb = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    dot += int64_t{a[i]} * b[i];
    na += int64_t{a[i]} * a[i];
    nb += int64_t{b[i]} * b[i];
  }
  if (na == 0 || nb == 0) return 0;
  // Renormalised: rounding leaves the stored vectors a little off unit
  // length.
  return std::min(
      1.0, static_cast<double>(dot) / std::sqrt(static_cast<double>(na) * nb));
}

}  // namespace iom::recog
