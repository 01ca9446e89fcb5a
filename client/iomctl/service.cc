// iomctl recall, encounter show, backup, health, version.
#include <CLI/CLI.hpp>
#include <ostream>

#include "client/iomctl/output.h"

namespace iom::ctl {
namespace {

struct RecallArgs {
  std::string task;
  std::string image_file;
  std::string object_key;
  std::string robot_id;
};

int Recall(Context& ctx, const RecallArgs& args) {
  client::RecallRequest req;
  req.task = args.task;
  req.robot_id = args.robot_id;
  if (!args.object_key.empty()) req.object_key = args.object_key;
  if (!args.image_file.empty()) {
    std::optional<std::string> bytes = ReadFileBytes(args.image_file);
    if (!bytes) return UsageError(ctx, "cannot read " + args.image_file);
    req.image = std::move(*bytes);
  } else if (!req.object_key) {
    return UsageError(ctx, "recall needs IMAGE_FILE or --object-key");
  }
  auto r = ctx.client->Recall(req);
  if (!r.ok()) return Fail(ctx, r.error());
  if (ctx.json) {
    PrintJson(ctx, r->raw_json);
    return kOk;
  }
  std::ostream& out = *ctx.out;
  out << "recall      " << r->recall_id << "\n"
      << "result      " << (r->hit ? "hit" : "miss") << "\n"
      << "instance    " << OrDash(r->instance_id) << "\n"
      << "kind        " << r->kind << "\n"
      << "procedure   " << Join(r->procedure) << "\n"
      << "confidence  " << r->confidence << "\n"
      << "key source  " << r->key_source << "\n"
      << "ambiguous   " << (r->ambiguous ? "yes" : "no") << "\n"
      << "reason      " << r->reason << "\n";
  if (!r->candidates.empty()) {
    out << "\n";
    Table table({"CANDIDATE", "SCORE"});
    for (const auto& c : r->candidates) {
      table.Add({std::to_string(c.instance_id), std::to_string(c.score)});
    }
    table.Print(out);
  }
  return kOk;
}

std::string OpsText(const std::vector<client::ExecutedOp>& ops) {
  if (ops.empty()) return "-";
  std::string out;
  for (const auto& op : ops) {
    if (!out.empty()) out += ", ";
    out += op.op + " (" + std::string(client::OutcomeName(op.outcome)) + ")";
  }
  return out;
}

int ShowEncounter(Context& ctx, int64_t id) {
  auto e = ctx.client->GetEncounter(id);
  if (!e.ok()) return Fail(ctx, e.error());
  if (ctx.json) {
    PrintJson(ctx, e->raw_json);
    return kOk;
  }
  std::ostream& out = *ctx.out;
  out << "encounter     " << e->encounter_id << "\n"
      << "task          " << e->task << "\n"
      << "robot         " << (e->robot_id.empty() ? "-" : e->robot_id) << "\n"
      << "instance      " << OrDash(e->instance_id) << "\n"
      << "recall        " << OrDash(e->recall_id) << "\n"
      << "operations    " << OpsText(e->operations) << "\n"
      << "success       " << (e->success ? "yes" : "no") << "\n"
      << "conditioned   "
      << (e->conditioned_on ? Join(*e->conditioned_on) : "-") << "\n"
      << "frames        " << e->frame_count << "\n"
      << "distillation  " << e->distillation << "\n"
      << "procedure     " << (e->procedure ? Join(*e->procedure) : "-") << "\n"
      << "detail        " << e->detail << "\n"
      << "created       " << e->created_at << "\n";
  if (e->job) {
    out << "job           " << e->job->id << " " << e->job->state
        << " (attempts " << e->job->attempts << ")"
        << (e->job->last_error.empty() ? "" : ": " + e->job->last_error)
        << "\n";
  }
  return kOk;
}

int Backup(Context& ctx) {
  auto b = ctx.client->Backup();
  if (!b.ok()) return Fail(ctx, b.error());
  if (ctx.json) {
    PrintJson(ctx, b->raw_json);
  } else {
    *ctx.out << b->path << "\n";  // alone on its line, for scripts
  }
  return kOk;
}

int Health(Context& ctx) {
  auto h = ctx.client->Health();
  if (!h.ok()) return Fail(ctx, h.error());
  if (ctx.json) {
    PrintJson(ctx, h->raw_json);
  } else {
    *ctx.out << h->status << "\n";
  }
  return kOk;
}

int ShowVersion(Context& ctx) {
  auto v = ctx.client->Version();
  if (!v.ok()) return Fail(ctx, v.error());
  if (ctx.json) {
    PrintJson(ctx, v->raw_json);
    return kOk;
  }
  *ctx.out << "iomd " << v->iomd << " (api " << v->api << ", schema "
           << v->schema_version << ", " << v->tasks << " tasks, vlm "
           << (v->vlm.empty() ? "none" : v->vlm) << ")\n";
  return kOk;
}

}  // namespace

void AddServiceCommands(CLI::App& app, Action* action) {
  auto recall = std::make_shared<RecallArgs>();
  CLI::App* rc = app.add_subcommand("recall", "recall by image or key");
  rc->add_option("--task", recall->task, "task name")->required();
  rc->add_option("IMAGE_FILE", recall->image_file, "JPEG or PNG file");
  rc->add_option("--object-key", recall->object_key, "explicit object key");
  rc->add_option("--robot-id", recall->robot_id, "robot id to record");
  rc->callback(
      [=] { *action = [=](Context& c) { return Recall(c, *recall); }; });

  auto id = std::make_shared<int64_t>(0);
  CLI::App* enc = app.add_subcommand("encounter", "stored encounters");
  enc->require_subcommand(1);
  CLI::App* show = enc->add_subcommand("show", "one encounter");
  show->add_option("ID", *id, "encounter id")->required();
  show->callback(
      [=] { *action = [=](Context& c) { return ShowEncounter(c, *id); }; });

  app.add_subcommand("backup", "back up the database (admin); prints the path")
      ->callback([=] { *action = Backup; });
  app.add_subcommand("health", "is the daemon up")->callback([=] {
    *action = Health;
  });
  app.add_subcommand("version", "the daemon's versions")->callback([=] {
    *action = ShowVersion;
  });
}

}  // namespace iom::ctl
