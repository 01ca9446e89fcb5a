#include "robot/encounter_runner.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>

namespace iom::robot {
namespace {

constexpr int kMaxFrames = 32;  // the daemon's cap on `frames`

// The probe to run when memory has nothing (or cannot be asked).
Procedure LocalProbe(const Task& task) {
  if (!task.probes().empty()) return task.probes().front();
  if (!task.procedures().empty()) return task.procedures().front();
  return {};
}

std::string Join(const Procedure& ops) {
  std::string out;
  for (const std::string& op : ops) out += (out.empty() ? "" : ",") + op;
  return out;
}

}  // namespace

const char* DeliveryName(Delivery delivery) {
  switch (delivery) {
    case Delivery::kDelivered:
      return "delivered";
    case Delivery::kSpooled:
      return "spooled";
    case Delivery::kRejected:
      return "rejected";
    case Delivery::kLost:
      return "lost";
    case Delivery::kNotPosted:
      break;
  }
  return "not_posted";
}

EncounterRunner::EncounterRunner(RunnerOptions options, client::Client* client,
                                 SkillExecutor* executor, FrameSource* camera,
                                 Spool* spool)
    : options_(std::move(options)),
      client_(client),
      executor_(executor),
      camera_(camera),
      spool_(spool) {
  options_.max_frames = std::clamp(options_.max_frames, 0, kMaxFrames);
}

StatusOr<EncounterReport> EncounterRunner::RunEncounter(const Task& task) {
  EncounterReport report;
  report.task = task.name();
  report.idempotency_key = NewEncounterKey(options_.robot_id);
  StatusOr<std::string> first = camera_->Capture(options_.first_frame);
  if (!first.ok()) return first.status().WithContext("first frame");
  spdlog::info("robot: encounter {} task={} camera={} executor={}",
               report.idempotency_key, task.name(), camera_->Describe(),
               executor_->Describe());
  Recall(task, *first, report);
  if (options_.after_recall) options_.after_recall(task, report);
  std::vector<std::string> frames;
  Act(task, report, frames);
  spdlog::info("robot: encounter {} ops={} goal_reached={}{}",
               report.idempotency_key, report.operations.size(),
               report.goal_reached,
               report.aborted.empty() ? "" : " aborted: " + report.aborted);
  Deliver(BuildRequest(report, std::move(first).value(), std::move(frames)),
          report);
  return report;
}

void EncounterRunner::Recall(const Task& task, const std::string& first_frame,
                             EncounterReport& report) {
  client::Client* recaller =
      options_.recall_client ? options_.recall_client : client_;
  client::RecallRequest ask;
  ask.task = task.name();
  ask.image = first_frame;
  ask.robot_id = options_.robot_id;
  ask.object_key = options_.object_key;
  const auto asked = std::chrono::steady_clock::now();
  client::Result<client::RecallResult> recall = recaller->Recall(ask);
  report.recall_ms = std::chrono::duration<double, std::milli>(
                         std::chrono::steady_clock::now() - asked)
                         .count();
  report.procedure = LocalProbe(task);
  report.source = policy::ProcedureOrigin::kProbe;
  if (!recall.ok()) {
    report.recall_error = recall.error().ToString();
    spdlog::warn("robot: recall failed ({}); probing with {}",
                 report.recall_error, Join(report.procedure));
    return;
  }
  report.recall = *recall;
  const Status valid = task.ValidateProcedure(recall->procedure, "procedure");
  if (!valid.ok() || recall->procedure.empty()) {
    // The daemon's task differs from ours: trust our model's probe.
    report.recall_error = "recalled procedure does not fit the task model: " +
                          (valid.ok() ? "empty" : valid.message());
    spdlog::warn("robot: {}; probing with {}", report.recall_error,
                 Join(report.procedure));
    return;
  }
  report.procedure = recall->procedure;
  if (recall->kind == "recalled") {
    report.source = policy::ProcedureOrigin::kRecalled;
  }
  spdlog::info("robot: recall {} {} instance={} procedure={}",
               recall->recall_id, recall->kind,
               recall->instance_id ? std::to_string(*recall->instance_id) : "-",
               Join(report.procedure));
}

void EncounterRunner::Act(const Task& task, EncounterReport& report,
                          std::vector<std::string>& frames) {
  policy::SoftBiasSequencer sequencer(task, report.procedure, report.source,
                                      options_.sequencer);
  executor_->BeginEncounter(task);
  const bool after_each_op =
      options_.frame_timing == FrameTiming::kAfterEachOp;
  bool camera_done = options_.max_frames == 0;
  int index = 0;
  while (std::optional<std::string> op = sequencer.Next()) {
    SkillRequest request;
    request.op = *op;
    request.task = task.name();
    request.robot_id = options_.robot_id;
    request.encounter_key = report.idempotency_key;
    request.index = index++;
    const SkillResult result = executor_->Run(request);
    if (!result.ran) {
      report.aborted = "executor could not run " + *op + ": " + result.detail;
      spdlog::error("robot: {}", report.aborted);
      break;
    }
    spdlog::info("robot: op {} {}: {} ({})", request.index, *op,
                 OutcomeName(result.outcome), result.detail);
    sequencer.Report(*op, result.outcome, result.goal_reached);
    if (after_each_op && !camera_done) RecordFrame(frames, camera_done);
  }
  if (!after_each_op && !camera_done) RecordFrame(frames, camera_done);
  report.operations = sequencer.log();
  report.goal_reached = sequencer.goal_reached();
  report.timed_out = sequencer.timed_out();
  report.deviated = sequencer.deviated();
  report.frames = static_cast<int>(frames.size());
}

void EncounterRunner::RecordFrame(std::vector<std::string>& frames,
                                  bool& camera_done) {
  StatusOr<std::string> frame = camera_->Capture(options_.frame);
  if (!frame.ok()) {
    spdlog::warn("robot: no more frames recorded: {}",
                 frame.status().message());
    camera_done = true;
    return;
  }
  frames.push_back(std::move(frame).value());
  camera_done = static_cast<int>(frames.size()) >= options_.max_frames;
}

client::EncounterRequest EncounterRunner::BuildRequest(
    const EncounterReport& report, std::string first_frame,
    std::vector<std::string> frames) const {
  client::EncounterRequest request;
  request.task = report.task;
  request.robot_id = options_.robot_id;
  if (report.recall) request.recall_id = report.recall->recall_id;
  request.object_key = options_.object_key;
  request.idempotency_key = report.idempotency_key;
  request.first_frame = std::move(first_frame);
  request.frames = std::move(frames);
  request.operations = report.operations;
  request.success = report.goal_reached;
  request.conditioned_on = report.procedure;
  return request;
}

void EncounterRunner::Deliver(const client::EncounterRequest& request,
                              EncounterReport& report) {
  if (request.operations.empty()) {
    report.delivery = Delivery::kNotPosted;
    return;  // nothing happened: an empty encounter would only add noise
  }
  const std::string& key = report.idempotency_key;
  bool spooled = false;
  if (spool_) {
    spool_->Claim(key);
    const Status put = spool_->Put(request);
    spooled = put.ok();
    if (!put.ok()) spdlog::error("robot: spool: {}", put.message());
  }
  client::Result<client::EncounterResult> posted =
      client_->PostEncounter(request);
  const PostFate fate = ClassifyPost(posted);
  if (fate == PostFate::kDelivered) {
    report.delivery = Delivery::kDelivered;
    report.posted = *posted;
    if (spooled) {
      const Status removed = spool_->Remove(key);
      // Left behind, it is re-sent once and answered as a replay.
      if (!removed.ok()) spdlog::error("robot: spool: {}", removed.message());
    }
  } else {
    report.post_error = posted.error().ToString();
    if (fate == PostFate::kReject) {
      report.delivery = Delivery::kRejected;
      if (spooled) (void)spool_->Reject(key, report.post_error);
    } else {
      report.delivery = spooled ? Delivery::kSpooled : Delivery::kLost;
    }
    spdlog::error("robot: encounter {} not delivered ({}): {}", key,
                  DeliveryName(report.delivery), report.post_error);
  }
  if (spool_) spool_->Release(key);
}

}  // namespace iom::robot
