#include "robot/sim/evaluator.h"

#include <algorithm>
#include <random>

namespace iom::sim {
namespace {

using policy::ProcedureOrigin;

double Ratio(double a, double b) { return b > 0 ? a / b : 0.0; }

}  // namespace

double VariantStats::RepeatOps() const {
  return Ratio(repeat_ops_sum, repeat_successes);
}
double VariantStats::RepeatSuccess() const {
  return Ratio(repeat_successes, repeat_episodes);
}
double VariantStats::AllOps() const { return Ratio(all_ops_sum, successes); }
double VariantStats::AllSuccess() const { return Ratio(successes, episodes); }

std::optional<double> TaskReport::Recovery() const {
  auto r = variants.find("Random"), g = variants.find("GT"),
       m = variants.find("IOM");
  if (r == variants.end() || g == variants.end() || m == variants.end()) {
    return std::nullopt;
  }
  const double saving = r->second.RepeatOps() - g->second.RepeatOps();
  if (saving <= 1e-9) return std::nullopt;
  return (r->second.RepeatOps() - m->second.RepeatOps()) / saving;
}

Evaluator::Evaluator(EvalConfig config, client::Client* client)
    : config_(std::move(config)), client_(client) {
  // Idempotency keys must not collide with an earlier run on the same
  // daemon; the nonce never enters the report.
  nonce_ = std::random_device{}();
}

Evaluator::EpisodeOutcome Evaluator::Play(const Task& task,
                                          const WorldState& start,
                                          const Procedure& k,
                                          ProcedureOrigin source,
                                          Rng& rng) const {
  policy::SoftBiasSequencer sequencer(
      task, k, source, policy::SequencerOptions{.max_ops = config_.max_ops});
  WorldState state = start;
  while (std::optional<std::string> op = sequencer.Next()) {
    const bool ok = ExecuteOp(task, *op, state, config_.slip_rate, rng);
    sequencer.Report(*op, ok ? Outcome::kSucceeded : Outcome::kFailed,
                     task.GoalHolds(state));
  }
  return {sequencer.log(), task.GoalHolds(state), state};
}

void Evaluator::Record(VariantStats& s, int index,
                       const EpisodeOutcome& e) const {
  const double ops = static_cast<double>(e.log.size());
  if (s.ops_by_index_sum.size() < static_cast<size_t>(config_.encounters)) {
    s.ops_by_index_sum.assign(config_.encounters, 0);
    s.ops_by_index_n.assign(config_.encounters, 0);
  }
  ++s.episodes;
  if (index > 0) ++s.repeat_episodes;
  if (!e.success) return;
  ++s.successes;
  s.all_ops_sum += ops;
  s.ops_by_index_sum[index] += ops;
  ++s.ops_by_index_n[index];
  if (index > 0) {
    ++s.repeat_successes;
    s.repeat_ops_sum += ops;
  }
}

Procedure Evaluator::ChooseRandom(const Task& task,
                                  Rng& rng) const {
  const auto& ks = task.procedures();
  return ks[static_cast<size_t>(rng.Int(0, static_cast<int>(ks.size()) - 1))];
}

void Evaluator::RunOfflineVariant(const Task& task,
                                  const std::vector<SimInstance>& world,
                                  const std::string& variant,
                                  VariantStats& stats) {
  std::vector<WorldState> starts;
  for (const SimInstance& inst : world) starts.push_back(inst.start);
  for (int e = 0; e < config_.encounters; ++e) {
    for (const SimInstance& inst : world) {
      Rng rng(MixSeed(config_.seed, inst.index, e, kOfflineSalt));
      const bool gt = variant == "GT";
      const Procedure k = gt ? task.optimal_for(starts[inst.index]).front()
                             : ChooseRandom(task, rng);
      const EpisodeOutcome out =
          Play(task, starts[inst.index], k,
               gt ? ProcedureOrigin::kOracle : ProcedureOrigin::kRandom, rng);
      Record(stats, e, out);
      starts[inst.index] = task.NextEncounterStart(inst.start, out.left);
    }
  }
}

StatusOr<TaskReport> Evaluator::RunTask(const Task& task, int instances) {
  WorldConfig wc;
  wc.instances = instances;
  wc.seed = config_.seed;
  wc.lookalike_share = config_.lookalike_share;
  const std::vector<SimInstance> world = MakeWorld(task, wc);
  TaskReport report;
  report.task = task.name();
  for (const std::string& variant : config_.variants) {
    VariantStats& stats = report.variants[variant];
    if (variant == "IOM") {
      if (!client_) return FailedPrecondition("IOM needs --server");
      RunIom(task, world, stats);
    } else if (variant == "Random" || variant == "GT") {
      RunOfflineVariant(task, world, variant, stats);
    } else {
      return InvalidArgument("variant: expected Random, GT or IOM");
    }
  }
  return report;
}

}  // namespace iom::sim
