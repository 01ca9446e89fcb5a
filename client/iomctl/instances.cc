// iomctl instances {list,show,delete,history,image} and procedure set.
#include <CLI/CLI.hpp>
#include <fstream>
#include <nlohmann/json.hpp>
#include <ostream>

#include "client/iomctl/output.h"

namespace iom::ctl {
namespace {

using json = nlohmann::json;

std::string Procedures(
    const std::map<std::string, client::Procedure>& by_task) {
  if (by_task.empty()) return "-";
  std::string out;
  for (const auto& [task, procedure] : by_task) {
    if (!out.empty()) out += "; ";
    out += task + ": " + Join(procedure);
  }
  return out;
}

struct ListArgs {
  std::string task;
  int limit = 0;
  bool all = false;
};

// With --all, follows next_cursor to the end; the JSON form is then one
// page holding every row.
int List(Context& ctx, const ListArgs& args) {
  std::vector<client::InstanceSummary> rows;
  json data = json::array();
  std::optional<std::string> cursor;
  do {
    auto page =
        ctx.client->ListInstances(args.task, args.limit, cursor.value_or(""));
    if (!page.ok()) return Fail(ctx, page.error());
    const json body = json::parse(page->raw_json, nullptr, false);
    for (const json& row : body.value("data", json::array())) {
      data.push_back(row);
    }
    rows.insert(rows.end(), page->data.begin(), page->data.end());
    cursor = page->next_cursor;
  } while (args.all && cursor);
  if (ctx.json) {
    const json page = {{"data", data},
                       {"next_cursor", cursor ? json(*cursor) : json(nullptr)}};
    PrintJson(ctx, page.dump());
    return kOk;
  }
  Table table({"INSTANCE", "LABEL", "CREATED", "UPDATED", "PROCEDURES"});
  for (const auto& r : rows) {
    table.Add({std::to_string(r.instance_id), OrDash(r.label), r.created_at,
               r.updated_at, Procedures(r.procedures)});
  }
  table.Print(*ctx.out);
  if (cursor)
    *ctx.out << "(more: --all, or the next page's cursor " << *cursor << ")\n";
  return kOk;
}

int Show(Context& ctx, int64_t id) {
  auto inst = ctx.client->GetInstance(id);
  if (!inst.ok()) return Fail(ctx, inst.error());
  if (ctx.json) {
    PrintJson(ctx, inst->raw_json);
    return kOk;
  }
  std::ostream& out = *ctx.out;
  out << "instance    " << inst->instance_id << "\n"
      << "label       " << OrDash(inst->label) << "\n"
      << "created     " << inst->created_at << "\n"
      << "updated     " << inst->updated_at << "\n"
      << "encounters  " << inst->encounters << "\n"
      << "key views   " << inst->key_views << "\n"
      << "ambiguous   " << (inst->ambiguous ? "yes" : "no") << "\n";
  for (const auto& key : inst->explicit_keys) {
    out << "key         " << key.kind << "=" << key.value << "\n";
  }
  out << "\n";
  Table table({"TASK", "PROCEDURE", "RECALLED", "SOURCE", "VERSION", "UPDATED",
               "AMBIGUOUS"});
  for (const auto& [task, p] : inst->procedures) {
    table.Add({task, Join(p.procedure), p.recalled ? Join(*p.recalled) : "-",
               p.source, std::to_string(p.version), p.updated_at,
               p.ambiguous ? "yes" : "no"});
  }
  table.Print(out);
  return kOk;
}

int Delete(Context& ctx, int64_t id) {
  auto deleted = ctx.client->DeleteInstance(id);
  if (!deleted.ok()) return Fail(ctx, deleted.error());
  if (ctx.json) {
    PrintJson(ctx, json{{"deleted", id}}.dump());
  } else {
    *ctx.out << "deleted instance " << id << "\n";
  }
  return kOk;
}

int ShowHistory(Context& ctx, int64_t id, const std::string& task) {
  auto history = ctx.client->GetHistory(id, task);
  if (!history.ok()) return Fail(ctx, history.error());
  if (ctx.json) {
    PrintJson(ctx, history->raw_json);
    return kOk;
  }
  Table table({"VERSION", "TASK", "SOURCE", "PROCEDURE", "PREVIOUS",
               "ENCOUNTER", "CREATED", "REASON"});
  for (const auto& h : history->data) {
    table.Add({std::to_string(h.version), h.task, h.source, Join(h.procedure),
               h.previous ? Join(*h.previous) : "-", OrDash(h.encounter_id),
               h.created_at, h.reason});
  }
  table.Print(*ctx.out);
  return kOk;
}

int SaveImage(Context& ctx, int64_t id, const std::string& path) {
  auto image = ctx.client->GetInstanceImage(id);
  if (!image.ok()) return Fail(ctx, image.error());
  std::ofstream file(path, std::ios::binary | std::ios::trunc);
  file << image->bytes;
  file.close();
  if (!file) {
    *ctx.err << "iomctl: cannot write " << path << "\n";
    return kServerError;
  }
  if (ctx.json) {
    PrintJson(ctx, json{{"path", path},
                        {"bytes", image->bytes.size()},
                        {"content_type", image->content_type}}
                       .dump());
  } else {
    *ctx.out << "wrote " << path << " (" << image->bytes.size() << " bytes, "
             << image->content_type << ")\n";
  }
  return kOk;
}

int SetProcedure(Context& ctx, int64_t id, const std::string& task,
                 const client::Procedure& ops) {
  auto stored = ctx.client->OverrideProcedure(id, task, ops);
  if (!stored.ok()) return Fail(ctx, stored.error());
  if (ctx.json) {
    PrintJson(ctx, stored->raw_json);
    return kOk;
  }
  *ctx.out << "instance " << id << " task " << task << ": "
           << Join(stored->procedure) << " (" << stored->source << ", version "
           << stored->version << ")\n";
  return kOk;
}

struct ProcedureArgs {
  int64_t id = 0;
  std::string task;
  std::vector<std::string> ops;
};

// procedure set ID TASK OP...
void AddProcedureCommands(CLI::App& app, Action* action) {
  auto args = std::make_shared<ProcedureArgs>();
  CLI::App* proc = app.add_subcommand("procedure", "stored procedures");
  proc->require_subcommand(1);
  CLI::App* set = proc->add_subcommand("set", "manual override");
  set->add_option("ID", args->id, "instance id")->required();
  set->add_option("TASK", args->task, "task name")->required();
  set->add_option("OPS", args->ops, "the operations, in order")->required();
  set->callback([=] {
    *action = [=](Context& c) {
      return SetProcedure(c, args->id, args->task, args->ops);
    };
  });
}

}  // namespace

void AddInstanceCommands(CLI::App& app, Action* action) {
  CLI::App* inst = app.add_subcommand("instances", "stored object instances");
  inst->require_subcommand(1);

  auto list_args = std::make_shared<ListArgs>();
  CLI::App* list = inst->add_subcommand("list", "list instances");
  list->add_option("--task", list_args->task, "only those with this task");
  list->add_option("--limit", list_args->limit, "rows per page (1..1000)")
      ->check(CLI::Range(1, 1000));
  list->add_flag("--all", list_args->all, "follow the cursor to the end");
  list->callback(
      [=] { *action = [=](Context& c) { return List(c, *list_args); }; });

  auto id = std::make_shared<int64_t>(0);
  auto text = std::make_shared<std::string>();
  CLI::App* show = inst->add_subcommand("show", "one instance");
  show->add_option("ID", *id, "instance id")->required();
  show->callback([=] { *action = [=](Context& c) { return Show(c, *id); }; });

  CLI::App* del = inst->add_subcommand("delete", "forget an instance");
  del->add_option("ID", *id, "instance id")->required();
  del->callback([=] { *action = [=](Context& c) { return Delete(c, *id); }; });

  CLI::App* hist = inst->add_subcommand("history", "procedure changes");
  hist->add_option("ID", *id, "instance id")->required();
  hist->add_option("--task", *text, "only this task");
  hist->callback([=] {
    *action = [=](Context& c) { return ShowHistory(c, *id, *text); };
  });

  CLI::App* image = inst->add_subcommand("image", "save the first key view");
  image->add_option("ID", *id, "instance id")->required();
  image->add_option("--out", *text, "file to write (JPEG)")->required();
  image->callback(
      [=] { *action = [=](Context& c) { return SaveImage(c, *id, *text); }; });

  AddProcedureCommands(app, action);
}

}  // namespace iom::ctl
