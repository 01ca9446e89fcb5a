// iomctl tasks {list,show,put}.
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <ostream>

#include "client/iomctl/output.h"

namespace iom::ctl {
namespace {

using json = nlohmann::json;

std::string JoinAll(const std::vector<client::Procedure>& procedures) {
  std::string out;
  for (const auto& p : procedures) {
    if (!out.empty()) out += " | ";
    out += Join(p);
  }
  return out.empty() ? "-" : out;
}

int List(Context& ctx) {
  auto tasks = ctx.client->ListTasks();
  if (!tasks.ok()) return Fail(ctx, tasks.error());
  if (ctx.json) {
    PrintJson(ctx, tasks->raw_json);
    return kOk;
  }
  Table table(
      {"NAME", "ORIGIN", "STATES", "PROCEDURES", "PROBES", "INSTRUCTION"});
  for (const auto& t : tasks->data) {
    table.Add({t.name, t.origin, std::to_string(t.hidden_states),
               JoinAll(t.procedures), JoinAll(t.probes), t.instruction});
  }
  table.Print(*ctx.out);
  return kOk;
}

// The task model, then κ(s) for each hidden state the daemon derived.
void PrintTask(Context& ctx, const client::TaskDocument& task) {
  std::ostream& out = *ctx.out;
  out << "task         " << task.name << "\n"
      << "instruction  " << task.instruction << "\n"
      << "procedures   " << JoinAll(task.procedures) << "\n"
      << "probes       " << JoinAll(task.probes) << "\n";
  const json doc = json::parse(task.raw_json, nullptr, false);
  if (doc.is_object() && doc.contains("hints") && doc["hints"].is_string()) {
    out << "hints        " << doc["hints"].get<std::string>() << "\n";
  }
  if (!doc.is_object() || !doc.contains("hidden_states")) return;
  out << "\n";
  Table table({"HIDDEN STATE", "OPTIMAL"});
  for (const json& s : doc["hidden_states"]) {
    std::vector<client::Procedure> optimal;
    if (s.contains("optimal") && s["optimal"].is_array()) {
      for (const json& p : s["optimal"]) {
        if (p.is_array()) optimal.push_back(p.get<client::Procedure>());
      }
    }
    table.Add({s.value("state", json::object()).dump(), JoinAll(optimal)});
  }
  table.Print(out);
}

int Show(Context& ctx, const std::string& name) {
  auto task = ctx.client->GetTask(name);
  if (!task.ok()) return Fail(ctx, task.error());
  if (ctx.json) {
    PrintJson(ctx, task->raw_json);
  } else {
    PrintTask(ctx, *task);
  }
  return kOk;
}

// The task's name comes from --name, else from the file's "name".
int Put(Context& ctx, const std::string& path, std::string name) {
  std::optional<std::string> text = ReadFileBytes(path);
  if (!text) return UsageError(ctx, "cannot read " + path);
  const json doc = json::parse(*text, nullptr, false);
  if (!doc.is_object()) return UsageError(ctx, path + ": not a JSON object");
  if (name.empty()) {
    if (!doc.contains("name") || !doc["name"].is_string()) {
      return UsageError(ctx, path + ": no \"name\"; give --name");
    }
    name = doc["name"].get<std::string>();
  }
  auto task = ctx.client->PutTask(name, *text);
  if (!task.ok()) return Fail(ctx, task.error());
  if (ctx.json) {
    PrintJson(ctx, task->raw_json);
  } else {
    *ctx.out << "registered task " << task->name << "\n";
  }
  return kOk;
}

struct PutArgs {
  std::string file;
  std::string name;
};

}  // namespace

void AddTaskCommands(CLI::App& app, Action* action) {
  CLI::App* tasks = app.add_subcommand("tasks", "the task catalog");
  tasks->require_subcommand(1);
  CLI::App* list = tasks->add_subcommand("list", "list tasks");
  list->callback([=] { *action = List; });

  auto name = std::make_shared<std::string>();
  CLI::App* show = tasks->add_subcommand("show", "one task model");
  show->add_option("NAME", *name, "task name")->required();
  show->callback([=] { *action = [=](Context& c) { return Show(c, *name); }; });

  auto put = std::make_shared<PutArgs>();
  CLI::App* put_cmd =
      tasks->add_subcommand("put", "register or replace a task (admin)");
  put_cmd->add_option("FILE", put->file, "task JSON file")->required();
  put_cmd->add_option("--name", put->name, "task name (default: the file's)");
  put_cmd->callback([=] {
    *action = [=](Context& c) { return Put(c, put->file, put->name); };
  });
}

}  // namespace iom::ctl
