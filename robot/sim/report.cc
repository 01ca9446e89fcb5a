#include "robot/sim/report.h"

#include <algorithm>
#include <cstdio>

namespace iom::sim {

using json = nlohmann::json;

namespace {

json VariantJson(const VariantStats& s, const VariantStats* random) {
  json by_index = json::array();
  for (size_t i = 0; i < s.ops_by_index_sum.size(); ++i) {
    by_index.push_back(s.ops_by_index_n[i] > 0
                           ? json(s.ops_by_index_sum[i] / s.ops_by_index_n[i])
                           : json(nullptr));
  }
  json out = {{"ops", s.RepeatOps()},
              {"success", s.RepeatSuccess()},
              {"ops_all_encounters", s.AllOps()},
              {"success_all_encounters", s.AllSuccess()},
              {"episodes", s.episodes},
              {"ops_by_encounter", by_index}};
  if (random && random->RepeatOps() > 0) {
    out["delta_vs_random"] = s.RepeatOps() / random->RepeatOps() - 1.0;
  }
  if (s.recall_ms.empty()) return out;
  std::vector<double> ms = s.recall_ms;
  std::sort(ms.begin(), ms.end());
  out["recalled"] = s.recalled;
  out["wrong_injected"] = s.wrong_injected;
  out["errors"] = s.errors;
  out["recognition"] = {{"true_hits", s.recognition.true_hits},
                        {"misses", s.recognition.misses},
                        {"false_hits", s.recognition.false_hits},
                        {"true_rejects", s.recognition.true_rejects}};
  out["recall_ms"] = {{"p50", ms[ms.size() / 2]},
                      {"p99", ms[std::min(ms.size() - 1, ms.size() * 99 / 100)]}};
  return out;
}

}  // namespace

json PaperNumbers(const std::string& task) {
  static const json kPaper = json::parse(R"({
    "microwave": {"Random": {"ops": 1.96, "success": 1.000},
                  "GT": {"ops": 1.37, "success": 0.980},
                  "VLM": {"ops": 1.44, "success": 1.000}},
    "door": {"Random": {"ops": 2.54, "success": 0.975},
             "GT": {"ops": 2.13, "success": 0.975},
             "VLM": {"ops": 2.26, "success": 0.975}},
    "bottle": {"Random": {"ops": 2.12, "success": 0.80},
               "GT": {"ops": 1.56, "success": 0.90},
               "VLM": {"ops": 1.67, "success": 0.90}},
    "cabinet": {"Random": {"ops": 1.86, "success": 0.70},
                "GT": {"ops": 1.56, "success": 0.90},
                "VLM": {"ops": 1.62, "success": 0.80}}})");
  return kPaper.value(task, json(nullptr));
}

json ReportJson(const EvalConfig& config, const std::vector<TaskReport>& tasks) {
  json out = {{"config",
               {{"encounters", config.encounters},
                {"seed", config.seed},
                {"slip_rate", config.slip_rate},
                {"difficulty", config.difficulty},
                {"lookalike_share", config.lookalike_share},
                {"wrong_rate", config.wrong_rate},
                {"max_ops", config.max_ops}}},
              {"tasks", json::object()}};
  for (const TaskReport& t : tasks) {
    json task = json::object();
    const VariantStats* random =
        t.variants.count("Random") ? &t.variants.at("Random") : nullptr;
    for (const auto& [name, stats] : t.variants) {
      task[name] = VariantJson(stats, name == "Random" ? nullptr : random);
    }
    const std::optional<double> recovery = t.Recovery();
    task["recovery"] = recovery ? json(*recovery) : json(nullptr);
    task["paper"] = PaperNumbers(t.task);
    out["tasks"][t.task] = task;
  }
  return out;
}

std::string ReportTable(const std::vector<TaskReport>& tasks) {
  std::string out =
      "task             variant  ops(repeat)  delta    success  recovery\n";
  char line[160];
  for (const TaskReport& t : tasks) {
    const VariantStats* random =
        t.variants.count("Random") ? &t.variants.at("Random") : nullptr;
    for (const char* name : {"Random", "GT", "IOM"}) {
      auto it = t.variants.find(name);
      if (it == t.variants.end()) continue;
      const VariantStats& s = it->second;
      const double delta = random && random->RepeatOps() > 0 && s.RepeatOps() > 0
                               ? s.RepeatOps() / random->RepeatOps() - 1.0
                               : 0.0;
      const std::optional<double> rec = t.Recovery();
      std::snprintf(line, sizeof(line), "%-16s %-8s %11.3f  %+6.1f%%  %7.3f  %s\n",
                    t.task.c_str(), name, s.RepeatOps(), 100 * delta,
                    s.RepeatSuccess(),
                    std::string(name) == "IOM" && rec
                        ? (std::to_string(static_cast<int>(100 * *rec + 0.5)) + "%")
                              .c_str()
                        : "");
      out += line;
    }
  }
  return out;
}

}  // namespace iom::sim
