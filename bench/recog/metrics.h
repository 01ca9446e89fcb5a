// Benchmark metrics: open-set recognition accuracy and logistic fits.
#ifndef IOM_BENCH_RECOG_METRICS_H_
#define IOM_BENCH_RECOG_METRICS_H_

#include <cstdint>
#include <vector>

namespace iom::recog::bench {

// One query against the registered objects.
struct QueryOutcome {
  int offset = 0;        // degrees from the nearest registered angle
  bool known = false;    // the query's object is registered
  int64_t truth = 0;     // the query's object
  int64_t top = -1;      // best-ranked registered object (-1: none)
  double top_score = 0;  // its score (the recognizer's confidence)
  bool accepted = false;     // the method's own decision: a hit
  int64_t accepted_id = -1;  // the instance it named
};

struct OffsetStats {
  int offset = 0;
  int known = 0, unknown = 0;
  double top1 = 0;  // share of known queries whose best candidate is right
  // Share of known queries accepted (and right) at the lowest threshold
  // that accepts no unknown query and no wrong candidate (an oracle
  // threshold chosen after the fact: for the baseline only).
  double accepted_at_zero_fa = 0;
  // The method's own decision (shipped settings): known accepted and
  // right (share of known), unknown accepted (share of unknown), known
  // accepted as another instance (share of known).
  double accepted_right = 0;
  double false_accepts = 0;
  double wrong_instance = 0;
  int false_accept_count = 0, wrong_instance_count = 0;
};

// Groups by offset (plus offset -1 = all pooled).
std::vector<OffsetStats> Summarize(const std::vector<QueryOutcome>& outcomes);

// Maximum-likelihood logistic regression of y on the rows of x (a leading
// 1 is added), Newton's method with a small ridge term; each class weighs
// the same in total. Returns the intercept first.
std::vector<double> FitLogistic(const std::vector<std::vector<double>>& x,
                                const std::vector<bool>& y);

// Percentile (0..100) of `v` by nearest rank; 0 for empty.
double Percentile(std::vector<double> v, double p);

}  // namespace iom::recog::bench

#endif  // IOM_BENCH_RECOG_METRICS_H_
