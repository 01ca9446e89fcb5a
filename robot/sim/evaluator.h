// The paper's evaluation (§IV) with IOM running as a service: for each task,
// instances with hidden states play `encounters` episodes each under three
// memory variants that differ only in the procedure the soft-bias policy
// receives:
//   Random – a random candidate every encounter (re-exploration)
//   GT     – the oracle procedure κ(s) from the true state
//   IOM    – what iomd recalls from the encounter's first camera frame; the
//            encounter is then posted back, exactly as a robot would
// Encounters run round by round (every instance's first, then every
// instance's second, ...), as a robot revisiting objects would.
//
// Thread-safety: one Evaluator per thread.
#ifndef IOM_ROBOT_SIM_EVALUATOR_H_
#define IOM_ROBOT_SIM_EVALUATOR_H_

#include <map>
#include <string>
#include <vector>

#include "iom/client.h"
#include "policy/sequencer.h"
#include "proto/task.h"
#include "robot/encounter_runner.h"
#include "robot/sim/world.h"

namespace iom::sim {

struct TaskPlan {
  std::string task;
  int instances = 20;
};

struct EvalConfig {
  std::vector<TaskPlan> tasks;
  int encounters = 5;
  uint64_t seed = 1;
  double slip_rate = 0.02;    // execution noise per op
  double difficulty = 0.5;    // view/lighting/clutter variation, 0..1
  double lookalike_share = 0.0;
  double wrong_rate = 0.0;    // IOM: replace a recalled K by a wrong one
  int max_ops = 12;           // an episode past this times out (fails)
  bool send_frames = true;    // post the final frame with the encounter
  bool cleanup = true;        // delete the instances the run created
  std::vector<std::string> variants = {"Random", "GT", "IOM"};
  std::string robot_id = "iom-sim";
};

struct RecognitionTally {
  int true_hits = 0;     // recalled this very instance
  int misses = 0;        // a known instance not recognised
  int false_hits = 0;    // recalled another instance (or an unknown one)
  int true_rejects = 0;  // an unknown instance correctly missed
};

struct VariantStats {
  int episodes = 0;
  int successes = 0;
  int repeat_episodes = 0;  // encounter index >= 1
  int repeat_successes = 0;
  double repeat_ops_sum = 0;  // over successful repeat episodes
  double all_ops_sum = 0;     // over all successful episodes
  std::vector<double> ops_by_index_sum;  // successful episodes
  std::vector<int> ops_by_index_n;
  int recalled = 0;  // IOM: encounters that got a stored procedure
  int wrong_injected = 0;
  int errors = 0;  // IOM: daemon calls that failed
  RecognitionTally recognition;
  std::vector<double> recall_ms;

  double RepeatOps() const;
  double RepeatSuccess() const;
  double AllOps() const;
  double AllSuccess() const;
};

struct TaskReport {
  std::string task;
  std::map<std::string, VariantStats> variants;
  // (Random − IOM) / (Random − GT), on repeat-encounter ops.
  std::optional<double> Recovery() const;
};

// Salts of the per-(instance, encounter) seeds: each purpose draws its own
// stream, so the offline variants, the IOM variant's episodes and its views
// do not share draws (the values are arbitrary; changing one reseeds).
inline constexpr uint64_t kOfflineSalt = 11;
inline constexpr uint64_t kIomSalt = 13;
inline constexpr uint64_t kViewSalt = 17;

class Evaluator {
 public:
  // `client` may be null when only Random and GT are run.
  Evaluator(EvalConfig config, client::Client* client);
  // `task` must be one of config.tasks.
  StatusOr<TaskReport> RunTask(const Task& task, int instances);

 private:
  struct EpisodeOutcome {
    std::vector<ExecutedOp> log;
    bool success = false;
    WorldState left;
  };
  EpisodeOutcome Play(const Task& task, const WorldState& start,
                      const Procedure& k, policy::ProcedureOrigin source,
                      Rng& rng) const;
  void Record(VariantStats& stats, int index, const EpisodeOutcome& e) const;
  Procedure ChooseRandom(const Task& task, Rng& rng) const;
  void RunOfflineVariant(const Task& task, const std::vector<SimInstance>& world,
                         const std::string& variant, VariantStats& stats);
  void RunIom(const Task& task, const std::vector<SimInstance>& world,
              VariantStats& stats);
  // The encounter loop's options for the IOM variant; its after_recall
  // hook counts recalls and injects wrong procedures from `rng`.
  robot::RunnerOptions RunnerOptionsFor(Rng& rng,
                                        VariantStats& stats) const;

  EvalConfig config_;
  client::Client* client_;
  uint64_t nonce_;
};

}  // namespace iom::sim

#endif  // IOM_ROBOT_SIM_EVALUATOR_H_
