// iom-robot: the reference robot client (docs/robot.md, "iom-robot").
//
//   iom-robot run --server URL --task microwave --camera 0|FILE|URL
//                 --executor exec:CMD|http:URL|script:FILE [options]
//   iom-robot flush --spool DIR
//
// `run` plays one encounter: first frame → recall → soft-bias sequencer over
// the skill executor → post, through the durable spool. It prints a JSON
// report on stdout; logs go to stderr. Exit codes are in robot/cli.h.
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <iostream>

#include "robot/cli.h"

namespace {

using iom::robot::cli::FlushArgs;
using iom::robot::cli::RunArgs;
using iom::robot::cli::ServerArgs;

void AddServer(CLI::App& cmd, ServerArgs& s) {
  cmd.add_option("--server", s.server, "iomd base URL")
      ->envname("IOM_SERVER")
      ->capture_default_str();
  // No default shown: a token must not end up in a terminal scrollback.
  cmd.add_option("--token", s.token, "bearer token (or set IOM_TOKEN)")
      ->envname("IOM_TOKEN");
  cmd.add_option("--token-file", s.token_file,
                 "read the bearer token from this file (wins over --token)");
  cmd.add_option("--timeout-ms", s.timeout_ms,
                 "per-request timeout for posts and task fetches")
      ->check(CLI::Range(100, 600000))
      ->capture_default_str();
  cmd.add_option("--retries", s.retries,
                 "client retries on 429/503 and lost connections")
      ->check(CLI::Range(0, 10))
      ->capture_default_str();
}

void AddRunLimits(CLI::App& run, RunArgs& a);

void AddRun(CLI::App& app, RunArgs& a) {
  CLI::App* run = app.add_subcommand(
      "run", "play one encounter: capture, recall, act, post");
  AddServer(*run, a.server);
  run->add_option("--task", a.task, "task name, e.g. microwave")->required();
  run->add_option("--camera", a.camera,
                  "device index (0), video/image file, or stream URL")
      ->required();
  run->add_option("--executor", a.executor,
                  "exec:CMD (e.g. 'exec:./skills/{op}.sh'), http:URL, or "
                  "script:FILE")
      ->required();
  run->add_option("--spool", a.spool, "durable outbox directory")
      ->envname("IOM_ROBOT_SPOOL")
      ->capture_default_str();
  run->add_option("--task-cache", a.task_cache,
                  "task model cache directory (default: SPOOL/tasks)");
  run->add_option("--robot-id", a.robot_id, "robot id (default: host name)")
      ->envname("IOM_ROBOT_ID");
  run->add_option("--object-key", a.object_key,
                  "explicit object key (asset tag); wins over appearance");
  run->add_flag("--dry-run", a.dry_run,
                "no robot: requires a video file camera and script:FILE");
  AddRunLimits(*run, a);
}

// Timeouts, budgets and frame sizes of `run`.
void AddRunLimits(CLI::App& run, RunArgs& a) {
  run.add_option("--op-timeout-ms", a.op_timeout_ms,
                 "per-op skill timeout; past it the op is stopped, outcome "
                 "unknown")
      ->check(CLI::Range(1, 3600000))
      ->capture_default_str();
  run.add_option("--op-timeout", a.op_timeouts,
                 "OP=MS: a timeout for one op, over --op-timeout-ms "
                 "(repeatable)")
      ->allow_extra_args(false);
  run.add_option("--max-frames", a.max_frames,
                 "frames recorded during the encounter (0..32)")
      ->check(CLI::Range(0, 32))
      ->capture_default_str();
  run.add_option("--max-ops", a.max_ops, "op budget of the episode")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  run.add_option("--recall-timeout-ms", a.recall_timeout_ms,
                 "wait this long for a recall, then probe locally")
      ->check(CLI::Range(100, 600000))
      ->capture_default_str();
  run.add_option("--first-frame-side", a.first_frame_side,
                 "longest side of the recalled frame, pixels")
      ->check(CLI::Range(64, 4096))
      ->capture_default_str();
  run.add_option("--frame-side", a.frame_side,
                 "longest side of recorded frames, pixels")
      ->check(CLI::Range(32, 4096))
      ->capture_default_str();
  run.add_option("--flush-interval-ms", a.flush_interval_ms,
                 "background re-send period for spooled encounters")
      ->check(CLI::Range(100, 3600000))
      ->capture_default_str();
}

void AddFlush(CLI::App& app, FlushArgs& a) {
  CLI::App* flush = app.add_subcommand(
      "flush", "send the spooled encounters (same idempotency keys)");
  AddServer(*flush, a.server);
  flush->add_option("--spool", a.spool, "durable outbox directory")
      ->envname("IOM_ROBOT_SPOOL")
      ->capture_default_str();
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"iom-robot: a robot client of the iomd procedure memory"};
  app.require_subcommand(1);
  app.set_config(
      "--config", "",
      "read options from a TOML/INI file ([run] / [flush] sections)");
  std::string log_level = "info";
  app.add_option("--log-level", log_level,
                 "trace, debug, info, warn, error, off")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "off"}))
      ->capture_default_str();
  RunArgs run;
  FlushArgs flush;
  AddRun(app, run);
  AddFlush(app, flush);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return iom::robot::cli::kUsage;
  }
  spdlog::set_default_logger(spdlog::stderr_color_mt("iom-robot"));
  spdlog::set_level(spdlog::level::from_str(log_level));
  if (app.got_subcommand("run")) return iom::robot::cli::Run(run);
  return iom::robot::cli::Flush(flush);
}
