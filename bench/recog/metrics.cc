#include "bench/recog/metrics.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <map>

namespace iom::recog::bench {
namespace {

OffsetStats Stats(int offset, const std::vector<const QueryOutcome*>& qs) {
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
    if (!q->accepted) continue;
    if (!q->known) {
      ++s.false_accept_count;
    } else if (q->accepted_id == q->truth) {
      s.accepted_right += 1;
    } else {
      ++s.wrong_instance_count;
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
    s.accepted_right /= s.known;
    s.wrong_instance = static_cast<double>(s.wrong_instance_count) / s.known;
  }
  if (s.unknown > 0) {
    s.false_accepts = static_cast<double>(s.false_accept_count) / s.unknown;
  }
  return s;
}

}  // namespace

std::vector<OffsetStats> Summarize(const std::vector<QueryOutcome>& outcomes) {
  std::map<int, std::vector<const QueryOutcome*>> by_offset;
  std::vector<const QueryOutcome*> all;
  for (const QueryOutcome& q : outcomes) {
    by_offset[q.offset].push_back(&q);
    all.push_back(&q);
  }
  std::vector<OffsetStats> out;
  for (const auto& [offset, qs] : by_offset) out.push_back(Stats(offset, qs));
  out.push_back(Stats(-1, all));
  return out;
}

std::vector<double> FitLogistic(const std::vector<std::vector<double>>& x,
                                const std::vector<bool>& y) {
  if (x.empty()) return {};
  const int d = static_cast<int>(x[0].size()) + 1;
  double pos = 0, neg = 0;
  for (bool b : y) (b ? pos : neg) += 1;
  if (pos == 0 || neg == 0) return std::vector<double>(d, 0.0);
  const double wpos = 0.5 / pos, wneg = 0.5 / neg;
  // A small ridge keeps separable folds finite.
  constexpr double kRidge = 1e-4;
  Eigen::VectorXd beta = Eigen::VectorXd::Zero(d);
  for (int iter = 0; iter < 100; ++iter) {
    Eigen::VectorXd grad = -kRidge * beta;
    Eigen::MatrixXd hess = -kRidge * Eigen::MatrixXd::Identity(d, d);
    for (size_t i = 0; i < x.size(); ++i) {
      Eigen::VectorXd xi(d);
      xi[0] = 1.0;
      for (int j = 1; j < d; ++j) xi[j] = x[i][j - 1];
      const double p = 1.0 / (1.0 + std::exp(-beta.dot(xi)));
      const double w = y[i] ? wpos : wneg;
      grad += w * ((y[i] ? 1.0 : 0.0) - p) * xi;
      hess -= w * p * (1 - p) * xi * xi.transpose();
    }
    const Eigen::VectorXd step = hess.ldlt().solve(grad);
    beta -= step;
    if (step.norm() < 1e-9) break;
  }
  return std::vector<double>(beta.data(), beta.data() + d);
}

double Percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const size_t rank =
      static_cast<size_t>(std::ceil(p / 100.0 * static_cast<double>(v.size())));
  return v[std::clamp<size_t>(rank, 1, v.size()) - 1];
}

}  // namespace iom::recog::bench
