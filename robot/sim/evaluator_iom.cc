// The IOM variant: every encounter recalls from its first camera frame and
// posts what happened, over HTTP, as a robot would.
#include <chrono>
#include <map>
#include <set>

#include <spdlog/spdlog.h>

#include "robot/sim/evaluator.h"

namespace iom::sim {
namespace {

using policy::ProcedureOrigin;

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

void Evaluator::RunIom(const Task& task, const std::vector<SimInstance>& world,
                       VariantStats& stats) {
  IdentityBook book;
  std::vector<WorldState> starts;
  for (const SimInstance& inst : world) starts.push_back(inst.start);
  for (int e = 0; e < config_.encounters; ++e) {
    for (const SimInstance& inst : world) {
      std::mt19937_64 rng(MixSeed(config_.seed, inst.index, e, 13));
      const WorldState& start = starts[inst.index];
      const ViewConditions view =
          RandomView(MixSeed(config_.seed, inst.index, e, 17),
                     config_.difficulty);
      const std::string frame = EncodeJpeg(
          Render(inst.appearance, view, RenderStateOf(task, start)),
          view.jpeg_quality);
      const auto t0 = std::chrono::steady_clock::now();
      client::Result<client::RecallResult> recall =
          client_->Recall({task.name(), frame, config_.robot_id, {}});
      stats.recall_ms.push_back(std::chrono::duration<double, std::milli>(
                                    std::chrono::steady_clock::now() - t0)
                                    .count());
      Procedure k = task.probes().front();
      ProcedureOrigin source = ProcedureOrigin::kProbe;
      if (!recall.ok()) {
        ++stats.errors;  // the robot falls back to probing
      } else {
        book.Score(*recall, inst.index, stats.recognition);
        k = recall->procedure;
        if (recall->kind == "recalled") {
          source = ProcedureOrigin::kRecalled;
          ++stats.recalled;
          std::uniform_real_distribution<double> unit(0, 1);
          if (config_.wrong_rate > 0 && unit(rng) < config_.wrong_rate &&
              task.procedures().size() > 1) {
            Procedure wrong = k;
            while (wrong == k) wrong = ChooseRandom(task, rng);
            k = wrong;
            ++stats.wrong_injected;
          }
        }
      }
      const EpisodeOutcome out = Play(task, start, k, source, rng);
      Record(stats, e, out);
      starts[inst.index] = task.NextEncounterStart(inst.start, out.left);

      client::EncounterRequest post;
      post.task = task.name();
      post.robot_id = config_.robot_id;
      if (recall.ok()) post.recall_id = recall->recall_id;
      post.idempotency_key = "sim-" + std::to_string(nonce_) + "-" +
                             task.name() + "-" + std::to_string(inst.index) +
                             "-" + std::to_string(e);
      post.first_frame = frame;
      if (config_.send_frames) {
        post.frames.push_back(EncodeJpeg(
            Render(inst.appearance, view, RenderStateOf(task, out.left)),
            view.jpeg_quality));
      }
      post.operations = out.log;
      post.success = out.success;
      post.conditioned_on = k;
      client::Result<client::EncounterResult> posted =
          client_->PostEncounter(post);
      if (!posted.ok()) {
        ++stats.errors;
        spdlog::warn("sim: task={} instance={} encounter={} post_error=\"{}\"",
                     task.name(), inst.index, e, posted.error().ToString());
      } else if (posted->instance_id) {
        book.Learn(inst.index, *posted->instance_id);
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
