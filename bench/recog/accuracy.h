// Open-set recognition accuracy on COIL, baseline and built-in key side by
// side, at the recognizer's shipped decision.
#ifndef IOM_BENCH_RECOG_ACCURACY_H_
#define IOM_BENCH_RECOG_ACCURACY_H_

#include <map>
#include <string>
#include <vector>

#include "bench/recog/calibrate.h"
#include "bench/recog/dataset.h"
#include "bench/recog/metrics.h"
#include "server/recog/recognizer.h"

namespace iom::recog::bench {

struct AccuracyOptions {
  std::vector<int> offsets = {5, 10, 20, 30, 45};
  std::vector<int> bases = {0};  // registered angles (one trial each)
  std::vector<Variant> variants = {Variant::kClean,   Variant::kLight,
                                   Variant::kClutter, Variant::kInPlace,
                                   Variant::kViews3};
  int holdout = 2;  // objects held out as unknown per fold
  RecognizerConfig config;
};

// Scores of one method for every query, per variant.
struct MethodResult {
  std::map<Variant, std::vector<QueryOutcome>> outcomes;
};

struct AccuracyResult {
  // "hsv-hist" (baseline) and "iom" (the recognizer as configured).
  std::map<std::string, MethodResult> methods;
  int queries = 0;
};

AccuracyResult RunAccuracy(const Coil& coil, const AccuracyOptions& options);

// Evidence of every query frame against every object's registered views
// (all objects registered), for calibration: any gallery of a subset of
// objects is then a subset of each query's candidates.
std::vector<QueryEvidence> CollectEvidence(const Coil& coil,
                                           const AccuracyOptions& options);

}  // namespace iom::recog::bench

#endif  // IOM_BENCH_RECOG_ACCURACY_H_
