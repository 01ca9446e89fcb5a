#include "server/recog/decision.h"

#include <algorithm>
#include <cmath>

#include "server/recog/features.h"

namespace iom::recog {
namespace {

double Sigmoid(double z) { return 1.0 / (1.0 + std::exp(-z)); }

// The global descriptor's layout (features.cc): hue-major 18 x 4 x 3.
constexpr int kHue = 18, kSat = 4, kVal = 3;
static_assert(kHue * kSat * kVal == kGlobalDims);
// Below 1/4 saturation hue is unreliable; the lowest value third is
// dark. Bins at or above these count as chromatic / lit.
constexpr int kMinSatBin = 1, kMinValBin = 1;
// Less chromatic-or-bright-grey mass than this: nothing to compare.
constexpr double kMinHueMass = 0.02;

std::vector<double> HueMarginal(const std::vector<float>& v) {
  std::vector<double> m(kHue + 1, 0.0);
  if (v.size() != static_cast<size_t>(kGlobalDims)) return m;
  double total = 0;
  for (int h = 0; h < kHue; ++h) {
    for (int s = 0; s < kSat; ++s) {
      for (int b = kMinValBin; b < kVal; ++b) {
        const double x = double{v[(h * kSat + s) * kVal + b]};
        m[s >= kMinSatBin ? h : kHue] += x * x;
        total += x * x;
      }
    }
  }
  if (total < kMinHueMass) return std::vector<double>(kHue + 1, 0.0);
  for (double& x : m) x /= total;
  return m;
}

}  // namespace

Rivals StrongestRivals(const std::vector<Candidate>& ranked) {
  Rivals r;
  for (size_t i = 1; i < ranked.size(); ++i) {
    const Candidate& c = ranked[i];
    r.global = std::max(r.global, c.global_similarity);
    r.hue = std::max(r.hue, c.hue_similarity);
    r.inliers = std::max(r.inliers, c.inliers);
    r.shape = std::max(r.shape, c.shape_similarity);
  }
  return r;
}

double HueSimilarity(const std::vector<float>& a, const std::vector<float>& b) {
  const std::vector<double> ma = HueMarginal(a), mb = HueMarginal(b);
  double s = 0;
  for (size_t i = 0; i < ma.size(); ++i) s += std::min(ma[i], mb[i]);
  return s;
}

double PairLogit(const ScoreModel& m, const Candidate& c) {
  return m.bias + m.w_global * c.global_similarity +
         m.w_hue * c.hue_similarity +
         m.w_inliers * std::log1p(c.distinct_inliers) +
         m.w_area * std::log(c.inlier_area + m.area_floor);
}

double DecideBest(const ScoreModel& m, std::vector<Candidate>* candidates) {
  if (candidates->empty()) return 0;
  std::vector<std::pair<double, Candidate>> ranked;
  ranked.reserve(candidates->size());
  for (Candidate& c : *candidates) {
    const double u = PairLogit(m, c);
    c.score = Sigmoid(u);
    ranked.emplace_back(u, c);
  }
  std::sort(ranked.begin(), ranked.end(), [](const auto& a, const auto& b) {
    return a.first != b.first ? a.first > b.first
                              : a.second.instance_id < b.second.instance_id;
  });
  for (size_t i = 0; i < ranked.size(); ++i) {
    (*candidates)[i] = ranked[i].second;
  }
  const Candidate& best = ranked[0].second;
  // The strongest rival on each kind of evidence stands for the gallery
  // around the query: a store with one instance still has the world's
  // other objects, whose colour similarity is about runner_up_floor.
  const Rivals r = StrongestRivals(*candidates);
  const double g2 = std::max(m.runner_up_floor, r.global);
  const double h2 = std::max(m.runner_up_floor, r.hue);
  const double z = m.accept_bias + m.accept_pair * ranked[0].first +
                   m.accept_margin * (best.global_similarity - g2) +
                   m.accept_hue_margin * (best.hue_similarity - h2) +
                   m.accept_rival * std::log1p(r.inliers);
  return Sigmoid(z);
}

bool Accept(const ScoreModel& m, const std::vector<Candidate>& ranked,
            double confidence, double threshold) {
  if (ranked.empty()) return false;
  const Candidate& best = ranked[0];
  // Judged against the strongest rival of the gallery on the same kind of
  // evidence, not only the instance ranked second: a look-alike that
  // verifies may rank below a colour-similar instance without inliers.
  const Rivals r = StrongestRivals(ranked);
  // The confidence accepts when the evidence agrees: the best instance is
  // also ahead of every other in colour, or it verifies. Ranked first on a
  // few inliers near what unrelated pairs reach while another instance
  // looks more alike is how unknown COIL objects reached confidence
  // 0.8-0.98. Hue agreement (which tolerates lighting) was tried too: it
  // let such unknowns through in the held-out folds (docs/recognition.md).
  const bool agrees =
      best.global_similarity > r.global ||
      (m.verified_inliers > 0 && best.distinct_inliers >= m.verified_inliers);
  if (confidence >= threshold && agrees) return true;
  if (m.verified_inliers > 0 && best.distinct_inliers >= m.verified_inliers &&
      2 * r.inliers < best.inliers) {
    return true;
  }
  const double g2 = std::max(m.runner_up_floor, r.global);
  if (best.global_similarity - g2 < m.colour_margin || r.inliers > 0) {
    return false;
  }
  if (best.global_similarity >= m.colour_min) return true;
  // Colour alone is ambiguous between look-alikes below colour_min; the
  // edge orientations must single out the same instance.
  return best.global_similarity >= m.shape_colour_min &&
         best.shape_similarity >= m.shape_min &&
         best.shape_similarity - r.shape > m.shape_margin;
}

Candidate FuseFrames(int64_t instance_id,
                     const std::vector<Candidate>& appearance_of_frame,
                     const std::vector<Candidate>& per_frame) {
  Candidate out;
  out.instance_id = instance_id;
  for (const Candidate& a : appearance_of_frame) {
    out.global_similarity += a.global_similarity;
    out.hue_similarity += a.hue_similarity;
    out.shape_similarity += a.shape_similarity;
  }
  if (!appearance_of_frame.empty()) {
    const double n = static_cast<double>(appearance_of_frame.size());
    out.global_similarity /= n;
    out.hue_similarity /= n;
    out.shape_similarity /= n;
  }
  for (const Candidate& c : per_frame) {
    out.weak_inliers = std::max(out.weak_inliers, c.weak_inliers);
    if (c.inliers > out.inliers ||
        (c.inliers == out.inliers && c.inlier_area > out.inlier_area)) {
      out.inliers = c.inliers;
      out.inlier_area = c.inlier_area;
      out.distinct_inliers = c.distinct_inliers;
      out.coverage = c.coverage;
    }
  }
  return out;
}

}  // namespace iom::recog
