// The K°(p) labeller (the paper's §III-E): reads recorded episodes and writes
// the training conditions to sample K from when training a learned
// procedure-conditioned policy.
//
// An episode is one JSON object per line:
//   {"id": "...", "task": "microwave",
//    "operations": [{"op": "open-door", "outcome": "failed"}, ...]}
// and its label line is
//   {"id": ..., "task": ..., "sequence": [...], "pre_retry_prefix": [...],
//    "training_conditions": [[...], ...], "encodings": [{"text": ...,
//    "one_hot": [...]}, ...]}
#ifndef IOM_POLICY_LABELLER_H_
#define IOM_POLICY_LABELLER_H_

#include <istream>
#include <map>
#include <nlohmann/json.hpp>
#include <ostream>
#include <string>

#include "proto/task.h"

namespace iom::policy {

// Labels one episode; kInvalidArgument for a malformed line, kNotFound for
// a task missing from `tasks`, kUnprocessable for ops the task lacks.
StatusOr<nlohmann::json> LabelEpisode(const std::map<std::string, Task>& tasks,
                                      const nlohmann::json& episode);

struct LabelStats {
  size_t labelled = 0;
  size_t rejected = 0;
};

// Labels every line of `in` into `out`; a bad line is reported on `errors`
// with its line number and skipped (one broken record must not lose a
// dataset).
LabelStats LabelStream(const std::map<std::string, Task>& tasks,
                       std::istream& in, std::ostream& out,
                       std::ostream& errors);

}  // namespace iom::policy

#endif  // IOM_POLICY_LABELLER_H_
