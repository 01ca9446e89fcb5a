#include "bench/recog/metrics.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <map>

namespace iom::recog::bench {
namespace {

OffsetStats Stats(int offset, const std::vector<const QueryOutcome*>& qs,
                  double threshold) {
  OffsetStats s;
  s.offset = offset;
  double worst_false = -1;  // highest score that would be a false accept
  for (const QueryOutcome* q : qs) {
    const bool right = q->known && q->top == q->truth;
    if (q->known) ++s.known;
    if (!q->known) ++s.unknown;
    if (right) s.top1 += 1;
    if (!right && q->top >= 0)
      worst_false = std::max(worst_false, q->top_score);
    if (q->top_score >= threshold) {
      if (right) s.accepted_at_threshold += 1;
      if (!right && q->top >= 0) ++s.false_accepts_at_threshold;
    }
  }
  for (const QueryOutcome* q : qs) {
    if (q->known && q->top == q->truth && q->top_score > worst_false) {
      s.accepted_at_zero_fa += 1;
    }
  }
  if (s.known > 0) {
    s.top1 /= s.known;
    s.accepted_at_zero_fa /= s.known;
    s.accepted_at_threshold /= s.known;
  }
  return s;
}

}  // namespace

std::vector<OffsetStats> Summarize(const std::vector<QueryOutcome>& outcomes,
                                   double threshold) {
  std::map<int, std::vector<const QueryOutcome*>> by_offset;
  std::vector<const QueryOutcome*> all;
  for (const QueryOutcome& q : outcomes) {
    by_offset[q.offset].push_back(&q);
    all.push_back(&q);
  }
  std::vector<OffsetStats> out;
  for (const auto& [offset, qs] : by_offset) {
    out.push_back(Stats(offset, qs, threshold));
  }
  out.push_back(Stats(-1, all, threshold));
  return out;
}

Logistic FitLogistic(const std::vector<PairSample>& samples) {
  double pos = 0, neg = 0;
  for (const PairSample& s : samples) (s.same ? pos : neg) += 1;
  if (pos == 0 || neg == 0) return {};
  const double wneg = pos / neg;
  Eigen::Vector3d beta = Eigen::Vector3d::Zero();
  for (int iter = 0; iter < 50; ++iter) {
    Eigen::Vector3d grad = -1e-3 * beta;
    Eigen::Matrix3d hess = -1e-3 * Eigen::Matrix3d::Identity();
    for (const PairSample& s : samples) {
      const Eigen::Vector3d x(1.0, s.global, std::log1p(s.inliers));
      const double p = 1.0 / (1.0 + std::exp(-beta.dot(x)));
      const double w = s.same ? 1.0 : wneg;
      grad += w * ((s.same ? 1.0 : 0.0) - p) * x;
      hess -= w * p * (1 - p) * x * x.transpose();
    }
    const Eigen::Vector3d step = hess.ldlt().solve(grad);
    beta -= step;
    if (step.norm() < 1e-8) break;
  }
  return {beta[0], beta[1], beta[2]};
}

double Percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const size_t rank =
      static_cast<size_t>(std::ceil(p / 100.0 * static_cast<double>(v.size())));
  return v[std::clamp<size_t>(rank, 1, v.size()) - 1];
}

}  // namespace iom::recog::bench
