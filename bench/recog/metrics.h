// Benchmark metrics: open-set recognition accuracy and score calibration.
#ifndef IOM_BENCH_RECOG_METRICS_H_
#define IOM_BENCH_RECOG_METRICS_H_

#include <cstdint>
#include <vector>

namespace iom::recog::bench {

// One query against the registered objects.
struct QueryOutcome {
  int offset = 0;        // |query angle - registered angle|, degrees
  bool known = false;    // the query's object is registered
  int64_t truth = 0;     // the query's object
  int64_t top = -1;      // best-scoring registered object (-1: none)
  double top_score = 0;  // its score
};

struct OffsetStats {
  int offset = 0;
  int known = 0, unknown = 0;
  double top1 = 0;  // share of known queries whose best candidate is right
  // Share of known queries accepted (and right) at the lowest threshold
  // that accepts no unknown query and no wrong candidate.
  double accepted_at_zero_fa = 0;
  // At the configured threshold: share of known accepted and right, and
  // false accepts (unknown accepted, or known accepted as another object).
  double accepted_at_threshold = 0;
  int false_accepts_at_threshold = 0;
};

// Groups by offset (plus offset -1 = all pooled).
std::vector<OffsetStats> Summarize(const std::vector<QueryOutcome>& outcomes,
                                   double threshold);

// A (query, stored view) pair for calibrating the fused score.
struct PairSample {
  double global = 0;
  int inliers = 0;
  bool same = false;
  int query = 0;       // which query the pair belongs to
  bool known = false;  // that query's object is registered
};

struct Logistic {
  double bias = 0, w_global = 0, w_inliers = 0;
};

// Maximum-likelihood logistic regression of `same` on (global,
// ln(1+inliers)), Newton's method with a small ridge term; negatives are
// reweighted so both classes weigh the same.
Logistic FitLogistic(const std::vector<PairSample>& samples);

// Percentile (0..100) of `v` by nearest rank; 0 for empty.
double Percentile(std::vector<double> v, double p);

}  // namespace iom::recog::bench

#endif  // IOM_BENCH_RECOG_METRICS_H_
