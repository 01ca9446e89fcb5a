#include "robot/cli.h"

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <iostream>
#include <nlohmann/json.hpp>

#include "robot/camera.h"
#include "robot/durable_file.h"
#include "robot/encounter_runner.h"
#include "robot/executor.h"
#include "robot/spool_flusher.h"
#include "robot/task_source.h"

namespace iom::robot::cli {
namespace {

// A loopback or LAN daemon accepts in milliseconds: past 3 s a connect is
// failing, and the robot should fall back (probe, spool) rather than wait
// out a long --timeout-ms meant for slow responses.
constexpr int kMaxConnectTimeoutMs = 3000;

constexpr char kUserAgent[] = "iom-robot/0.1.0";

int Fail(int code, const std::string& message) {
  std::cerr << "iom-robot: " << message << "\n";
  return code;
}

// The token from --token-file wins over --token/IOM_TOKEN.
StatusOr<std::string> Token(const ServerArgs& args) {
  if (args.token_file.empty()) return args.token;
  StatusOr<std::string> text = ReadWholeFile(args.token_file);
  if (!text.ok()) return text.status().WithContext("--token-file");
  std::string token = *text;
  while (!token.empty() &&
         std::isspace(static_cast<unsigned char>(token.back()))) {
    token.pop_back();
  }
  return token;
}

client::ClientOptions ClientOptionsFor(const ServerArgs& args,
                                       const std::string& token) {
  client::ClientOptions o;
  o.base_url = args.server;
  o.token = token;
  o.read_timeout = o.write_timeout = std::chrono::milliseconds(args.timeout_ms);
  o.connect_timeout = std::chrono::milliseconds(
      std::min(args.timeout_ms, kMaxConnectTimeoutMs));
  o.max_retries = args.retries;
  o.user_agent = kUserAgent;
  return o;
}

std::string HostName() {
  char name[256] = {};
  if (::gethostname(name, sizeof(name) - 1) != 0 || name[0] == '\0') {
    return "robot";
  }
  return name;
}

Status CheckDryRun(const RunArgs& args) {
  if (!args.dry_run) return Status::Ok();
  if (ClassifyCameraSource(args.camera) != CameraKind::kFile) {
    return InvalidArgument("--dry-run needs --camera to be a video file");
  }
  if (args.executor.rfind("script:", 0) != 0) {
    return InvalidArgument("--dry-run needs --executor script:FILE");
  }
  return Status::Ok();
}

int ExitCodeFor(const EncounterReport& report) {
  switch (report.delivery) {
    case Delivery::kDelivered:
      return report.goal_reached ? kOk : kGoalNotReached;
    case Delivery::kSpooled:
      return kSpooled;
    case Delivery::kRejected:
      return kRejected;
    case Delivery::kLost:
      return kLost;
    case Delivery::kNotPosted:
      break;
  }
  return kUsage;  // the executor could not run anything
}

// Everything `run` needs before the first frame, or a setup error.
struct Setup {
  std::unique_ptr<client::Client> client;
  std::unique_ptr<client::Client> recall_client;
  std::unique_ptr<Spool> spool;
  std::unique_ptr<VideoCamera> camera;
  std::unique_ptr<SkillExecutor> executor;
  std::optional<LoadedTask> task;
};

Status Prepare(const RunArgs& args, Setup& s) {
  IOM_RETURN_IF_ERROR(CheckDryRun(args));
  IOM_ASSIGN_OR_RETURN(std::string token, Token(args.server));
  s.client =
      std::make_unique<client::Client>(ClientOptionsFor(args.server, token));
  ServerArgs quick = args.server;
  quick.timeout_ms = args.recall_timeout_ms;
  quick.retries = 1;
  s.recall_client =
      std::make_unique<client::Client>(ClientOptionsFor(quick, token));
  IOM_ASSIGN_OR_RETURN(s.spool, Spool::Open(args.spool));
  ExecutorOptions exec;
  exec.op_timeout = std::chrono::milliseconds(args.op_timeout_ms);
  for (const std::string& spec : args.op_timeouts) {
    IOM_RETURN_IF_ERROR(AddOpTimeout(spec, exec));
  }
  IOM_ASSIGN_OR_RETURN(s.executor, MakeExecutor(args.executor, exec));
  IOM_ASSIGN_OR_RETURN(s.camera, VideoCamera::Open(args.camera));
  const std::string cache =
      args.task_cache.empty() ? args.spool + "/tasks" : args.task_cache;
  IOM_ASSIGN_OR_RETURN(LoadedTask task,
                       LoadTask(s.recall_client.get(), args.task, cache));
  s.task = std::move(task);
  return Status::Ok();
}

}  // namespace

int Run(const RunArgs& args) {
  Setup s;
  const Status ready = Prepare(args, s);
  if (!ready.ok()) return Fail(kUsage, ready.ToString());
  RunnerOptions options;
  options.robot_id = args.robot_id.empty() ? HostName() : args.robot_id;
  if (!args.object_key.empty()) options.object_key = args.object_key;
  options.sequencer.max_ops = args.max_ops;
  options.max_frames = args.max_frames;
  options.first_frame.max_side = args.first_frame_side;
  options.frame.max_side = args.frame_side;
  options.recall_client = s.recall_client.get();
  // Leftovers of earlier runs go out while this encounter runs.
  SpoolFlusher flusher(s.spool.get(), s.client.get(),
                       std::chrono::milliseconds(args.flush_interval_ms));
  flusher.Start();
  EncounterRunner runner(options, s.client.get(), s.executor.get(),
                         s.camera.get(), s.spool.get());
  StatusOr<EncounterReport> report = runner.RunEncounter(s.task->task);
  flusher.Stop();
  if (!report.ok()) return Fail(kUsage, report.status().ToString());
  report->task_origin = s.task->origin;
  nlohmann::json out = ReportJson(*report);
  StatusOr<std::vector<std::string>> pending = s.spool->Pending();
  out["spool_pending"] = pending.ok() ? static_cast<int>(pending->size()) : -1;
  std::cout << out.dump(2, ' ', false, nlohmann::json::error_handler_t::replace)
            << std::endl;
  return ExitCodeFor(*report);
}

int Flush(const FlushArgs& args) {
  StatusOr<std::string> token = Token(args.server);
  if (!token.ok()) return Fail(kUsage, token.status().ToString());
  StatusOr<std::unique_ptr<Spool>> spool = Spool::Open(args.spool);
  if (!spool.ok()) return Fail(kUsage, spool.status().ToString());
  client::Client client(ClientOptionsFor(args.server, *token));
  const FlushStats stats = (*spool)->Flush(client);
  nlohmann::json out = {{"delivered", stats.delivered},
                        {"kept", stats.kept},
                        {"rejected", stats.rejected},
                        {"last_error", stats.last_error},
                        {"auth_failed", stats.auth_failed}};
  std::cout << out.dump(2, ' ', false, nlohmann::json::error_handler_t::replace)
            << std::endl;
  if (stats.rejected > 0) return kRejected;
  if (stats.kept > 0 || !stats.last_error.empty()) return kSpooled;
  return kOk;
}

}  // namespace iom::robot::cli
