// The IOM variant: every encounter is robot::EncounterRunner's loop (the
// one iom-robot runs) with a simulated camera and executor: recall from
// the first frame, the soft-bias sequencer, the post.
#include <spdlog/spdlog.h>

#include <map>
#include <set>

#include "robot/encounter_runner.h"
#include "robot/sim/evaluator.h"
#include "robot/sim/sim_robot.h"

namespace iom::sim {
namespace {

// Which daemon instances each simulated instance became (a missed
// recognition creates another), to score recognition.
class IdentityBook {
 public:
  void Learn(int sim, int64_t daemon) {
    owner_[daemon] = sim;
    known_.insert(sim);
  }
  void Score(const client::RecallResult& r, int sim,
             RecognitionTally& out) const {
    const bool known = known_.count(sim) > 0;
    if (!r.hit) {
      ++(known ? out.misses : out.true_rejects);
      return;
    }
    auto it = owner_.find(*r.instance_id);
    ++(it != owner_.end() && it->second == sim ? out.true_hits
                                               : out.false_hits);
  }
  std::vector<int64_t> DaemonIds() const {
    std::vector<int64_t> ids;
    for (const auto& [id, sim] : owner_) ids.push_back(id);
    return ids;
  }

 private:
  std::map<int64_t, int> owner_;
  std::set<int> known_;
};

}  // namespace

robot::RunnerOptions Evaluator::RunnerOptionsFor(Rng& rng,
                                                 VariantStats& stats) const {
  robot::RunnerOptions options;
  options.robot_id = config_.robot_id;
  options.sequencer.max_ops = config_.max_ops;
  // The frame of the state the episode leaves, for the daemon's key views.
  options.max_frames = config_.send_frames ? 1 : 0;
  options.frame_timing = robot::FrameTiming::kAtEnd;
  options.after_recall = [this, &rng, &stats](const Task& t,
                                              robot::EncounterReport& r) {
    if (!r.recall || r.recall->kind != "recalled") return;
    ++stats.recalled;
    // The evaluation's wrong memory: a recalled K replaced by another
    // candidate with probability wrong_rate (docs/evaluation.md).
    if (config_.wrong_rate > 0 && rng.Chance(config_.wrong_rate) &&
        t.procedures().size() > 1) {
      Procedure wrong = r.procedure;
      while (wrong == r.procedure) wrong = ChooseRandom(t, rng);
      r.procedure = wrong;
      ++stats.wrong_injected;
    }
  };
  return options;
}

void Evaluator::RunIom(const Task& task, const std::vector<SimInstance>& world,
                       VariantStats& stats) {
  IdentityBook book;
  std::vector<WorldState> starts;
  for (const SimInstance& inst : world) starts.push_back(inst.start);
  for (int e = 0; e < config_.encounters; ++e) {
    for (const SimInstance& inst : world) {
      Rng rng(MixSeed(config_.seed, inst.index, e, kIomSalt));
      SimulatedObject object{
          &task, &inst.appearance,
          RandomView(MixSeed(config_.seed, inst.index, e, kViewSalt),
                     config_.difficulty),
          starts[inst.index], config_.slip_rate, &rng};
      SimCamera camera(&object);
      SimExecutor executor(&object);
      robot::EncounterRunner runner(RunnerOptionsFor(rng, stats),
                                    client_, &executor, &camera);
      StatusOr<robot::EncounterReport> ran = runner.RunEncounter(task);
      if (!ran.ok()) {  // the simulated camera always delivers
        ++stats.errors;
        continue;
      }
      const robot::EncounterReport& report = *ran;
      stats.recall_ms.push_back(report.recall_ms);
      if (!report.recall) {
        ++stats.errors;  // the robot probed instead
      } else {
        book.Score(*report.recall, inst.index, stats.recognition);
      }
      Record(stats, e,
             {report.operations, task.GoalHolds(object.state), object.state});
      starts[inst.index] = task.NextEncounterStart(inst.start, object.state);
      if (report.delivery != robot::Delivery::kDelivered) {
        ++stats.errors;
        spdlog::warn("sim: task={} instance={} encounter={} post_error=\"{}\"",
                     task.name(), inst.index, e, report.post_error);
      } else if (report.posted->instance_id) {
        book.Learn(inst.index, *report.posted->instance_id);
      }
    }
  }
  if (!config_.cleanup) return;
  for (int64_t id : book.DaemonIds()) {
    client::Result<void> deleted = client_->DeleteInstance(id);
    if (!deleted.ok()) {
      spdlog::warn("sim: cleanup instance={} error=\"{}\"", id,
                   deleted.error().ToString());
    }
  }
}

}  // namespace iom::sim
