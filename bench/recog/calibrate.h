// Calibration of the recognition decision on photographs, objects held
// out: the score model is fitted on some objects and its threshold chosen
// on others, and the estimate of what it does is scored on objects neither
// saw (nested cross-validation over objects).
#ifndef IOM_BENCH_RECOG_CALIBRATE_H_
#define IOM_BENCH_RECOG_CALIBRATE_H_

#include <map>
#include <string>
#include <vector>

#include "bench/recog/metrics.h"
#include "server/recog/recognizer.h"

namespace iom::recog::bench {

// One query frame's evidence against every object of the set (all
// registered): a gallery of fewer objects is a subset of the candidates.
struct QueryEvidence {
  int variant = 0;
  int base = 0;
  int object = 0;
  int offset = 0;
  std::vector<Candidate> candidates;  // one per object, any order
};

struct Calibration {
  ScoreModel model;
  double threshold = 0.9;
  // Outer folds: decisions on held-out objects by models that never saw
  // them, per variant (index as Variant).
  std::map<int, std::vector<QueryOutcome>> held_out;
};

struct CalibrateOptions {
  // Highest share of unknown queries accepted, and of known queries
  // accepted as another instance, on the inner held-out objects.
  double max_false_rate = 0.005;
  ScoreModel start;  // area_floor and runner_up_floor are kept from here
  // Whether the grid may choose the second-cue (shape) appearance rule
  // (evidence computed with RecognizerConfig::shape_cue).
  bool shape_rule = false;
};

// The shipped model (fitted on all objects, threshold by inner
// cross-validation) and the outer cross-validated outcomes.
Calibration Calibrate(const std::vector<QueryEvidence>& evidence,
                      const CalibrateOptions& options);

// The decision of `model` at `threshold` for one query against `gallery`.
QueryOutcome Decide(const QueryEvidence& q, const std::vector<int>& gallery,
                    const ScoreModel& model, double threshold);

}  // namespace iom::recog::bench

#endif  // IOM_BENCH_RECOG_CALIBRATE_H_
