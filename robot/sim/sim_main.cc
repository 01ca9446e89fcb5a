// iom-sim: the simulator client. `iom-sim eval --server URL --out
// report.json --plot report.png` runs the paper's protocol against a running
// iomd (microwave 50 and door 40 instances, bottle and cabinet 20, five
// encounters each) with a fixed seed.
#include <CLI/CLI.hpp>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include <spdlog/spdlog.h>

#include "proto/catalog_lookup.h"
#include "robot/sim/evaluator.h"
#include "robot/sim/report.h"

namespace {

using iom::StatusOr;
using iom::Task;

StatusOr<std::vector<iom::sim::TaskPlan>> ParsePlans(const std::string& text) {
  std::vector<iom::sim::TaskPlan> plans;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    const size_t colon = item.find(':');
    iom::sim::TaskPlan plan{item.substr(0, colon), 20};
    if (colon != std::string::npos) {
      plan.instances = std::atoi(item.substr(colon + 1).c_str());
      if (plan.instances <= 0) {
        return iom::InvalidArgument("--tasks: bad count in '" + item + "'");
      }
    }
    plans.push_back(plan);
  }
  if (plans.empty()) return iom::InvalidArgument("--tasks: empty");
  return plans;
}

// The task as the daemon holds it (it may differ from the built-in one).
StatusOr<Task> LoadTask(iom::client::Client* client, const std::string& name) {
  if (!client) return iom::BuiltinTask(name);
  auto doc = client->GetTask(name);
  if (!doc.ok()) {
    return iom::NotFound("task " + name + ": " + doc.error().ToString());
  }
  nlohmann::json json = nlohmann::json::parse(doc->raw_json, nullptr, false);
  if (json.is_object()) json.erase("hidden_states");
  return Task::FromJsonText(json.dump());
}

int RunEval(iom::sim::EvalConfig config, const std::string& server,
            const std::string& token, const std::string& out_path,
            const std::string& plot_path) {
  std::unique_ptr<iom::client::Client> client;
  if (!server.empty()) {
    iom::client::ClientOptions options;
    options.base_url = server;
    options.token = token;
    client = std::make_unique<iom::client::Client>(options);
  } else {
    std::erase(config.variants, "IOM");
  }
  iom::sim::Evaluator evaluator(config, client.get());
  std::vector<iom::sim::TaskReport> reports;
  for (const iom::sim::TaskPlan& plan : config.tasks) {
    StatusOr<Task> task = LoadTask(client.get(), plan.task);
    if (!task.ok()) {
      std::cerr << "iom-sim: " << task.status().ToString() << "\n";
      return 1;
    }
    std::cerr << "sim: task=" << plan.task << " instances=" << plan.instances
              << " encounters=" << config.encounters << "\n";
    StatusOr<iom::sim::TaskReport> report =
        evaluator.RunTask(*task, plan.instances);
    if (!report.ok()) {
      std::cerr << "iom-sim: " << report.status().ToString() << "\n";
      return 1;
    }
    reports.push_back(std::move(report).value());
  }
  std::cout << iom::sim::ReportTable(reports);
  if (!out_path.empty()) {
    std::ofstream(out_path) << iom::sim::ReportJson(config, reports).dump(2)
                            << "\n";
  }
  if (!plot_path.empty()) {
    iom::Status plotted = iom::sim::WritePlot(reports, plot_path);
    if (!plotted.ok()) {
      std::cerr << "iom-sim: " << plotted.ToString() << "\n";
      return 1;
    }
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"iom-sim: simulated robot encounters against iomd"};
  app.require_subcommand(1);
  CLI::App* eval = app.add_subcommand("eval", "run the paper's evaluation");
  iom::sim::EvalConfig config;
  std::string server, token, out, plot, tasks =
      "microwave:50,door:40,bottle:20,cabinet:20";
  std::string variants = "Random,GT,IOM";
  bool no_cleanup = false;
  eval->add_option("--server", server, "iomd URL (omit: Random and GT only)")
      ->envname("IOM_SERVER");
  eval->add_option("--token", token, "bearer token")->envname("IOM_TOKEN");
  eval->add_option("--out", out, "write the JSON report here");
  eval->add_option("--plot", plot, "write the PNG plot here");
  eval->add_option("--tasks", tasks, "task:instances,...")->capture_default_str();
  eval->add_option("--variants", variants, "Random,GT,IOM")->capture_default_str();
  eval->add_option("--encounters", config.encounters)->capture_default_str();
  eval->add_option("--seed", config.seed)->capture_default_str();
  eval->add_option("--slip-rate", config.slip_rate,
                   "execution noise per op")->capture_default_str();
  eval->add_option("--difficulty", config.difficulty,
                   "view and lighting variation, 0..1")->capture_default_str();
  eval->add_option("--lookalike-share", config.lookalike_share,
                   "share of look-alike instances")->capture_default_str();
  eval->add_option("--wrong-rate", config.wrong_rate,
                   "IOM: replace recalled procedures by wrong ones")
      ->capture_default_str();
  eval->add_option("--max-ops", config.max_ops)->capture_default_str();
  eval->add_flag("--no-cleanup", no_cleanup,
                 "keep the instances the run created");
  // The encounter loop is iom-robot's, which logs every op at info: a run
  // of hundreds of encounters shows its warnings only, unless asked.
  std::string log_level = "warn";
  eval->add_option("--log-level", log_level, "trace|debug|info|warn|error")
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  spdlog::set_level(spdlog::level::from_str(log_level));
  StatusOr<std::vector<iom::sim::TaskPlan>> plans = ParsePlans(tasks);
  if (!plans.ok()) {
    std::cerr << "iom-sim: " << plans.status().ToString() << "\n";
    return 2;
  }
  config.tasks = *plans;
  config.cleanup = !no_cleanup;
  config.variants.clear();
  std::stringstream vs(variants);
  for (std::string v; std::getline(vs, v, ',');) config.variants.push_back(v);
  return RunEval(config, server, token, out, plot);
}
