// EncounterRunner: one robot encounter with one object, end to end
// (docs/robot.md, "The loop"):
//
//   capture the first frame → recall → run the procedure with the soft-bias
//   sequencer over the skill executor, recording frames → spool the
//   encounter durably → post it → unspool once acknowledged
//
// When the recall fails (the daemon is down or slow) the task's uncovering
// probe runs instead, from the local task model; the encounter then goes
// without a recall_id and the daemon recognises its first frame later.
// A post that fails stays in the spool, to be re-sent by Spool::Flush (the
// next run, `iom-robot flush`, or a SpoolFlusher) under the same
// idempotency key.
//
//   iom::robot::EncounterRunner runner(options, &client, &executor, &camera,
//                                      spool.get());
//   StatusOr<iom::robot::EncounterReport> report = runner.RunEncounter(task);
//
// Ownership: borrows the client(s), executor, camera and spool; all must
// outlive the runner. The spool may be null (then a failed post is lost
// after the client's own retries, and the report says so).
// Thread-safety: one encounter at a time per runner.
#ifndef IOM_ROBOT_ENCOUNTER_RUNNER_H_
#define IOM_ROBOT_ENCOUNTER_RUNNER_H_

#include <iom/client.h>

#include <functional>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <vector>

#include "policy/sequencer.h"
#include "proto/status.h"
#include "proto/task.h"
#include "robot/camera.h"
#include "robot/executor.h"
#include "robot/spool.h"

namespace iom::robot {

struct EncounterReport;

// When the runner records the encounter's frames (besides the first).
enum class FrameTiming {
  kAfterEachOp,  // after each op, up to max_frames: the robot's view
  kAtEnd,        // one frame when the episode ends: the state it leaves
};

struct RunnerOptions {
  std::string robot_id;
  // Sent with the recall and the encounter (an asset tag, a fiducial id).
  std::optional<std::string> object_key;
  policy::SequencerOptions sequencer;  // max_ops bounds the episode
  // Frames recorded after ops (the first frame is extra), at most 32.
  int max_frames = 8;
  FrameSpec first_frame{640, 90};  // recalled, and may become a key view
  FrameSpec frame{320, 80};        // the keyframes for VLM distillation
  FrameTiming frame_timing = FrameTiming::kAfterEachOp;
  // A client for the recall only, with a short timeout so a slow daemon
  // does not hold the robot up; null uses the main client.
  client::Client* recall_client = nullptr;
  // Evaluation only (iom-sim's wrong-procedure injection): called after the
  // recall and before the robot acts; may replace report.procedure. A
  // robot leaves it empty.
  std::function<void(const Task&, EncounterReport&)> after_recall;
};

// How the encounter reached the daemon.
enum class Delivery {
  kDelivered,  // acknowledged (201, or 200 replayed)
  kSpooled,    // not acknowledged; kept in the spool for a later flush
  kRejected,   // refused for good (4xx); set aside in spool/rejected
  kLost,       // not acknowledged and no spool to keep it in
  kNotPosted,  // nothing happened worth posting (no op ran)
};
const char* DeliveryName(Delivery delivery);

struct EncounterReport {
  std::string task;
  std::string task_origin;  // set by the caller: "daemon" | "cache" | ...
  std::string idempotency_key;
  std::optional<client::RecallResult> recall;  // set when recall answered
  std::string recall_error;                    // set when it did not
  double recall_ms = 0;                        // the recall's round trip
  Procedure procedure;                         // K, what the robot was given
  policy::ProcedureOrigin source = policy::ProcedureOrigin::kProbe;
  std::vector<ExecutedOp> operations;  // as posted
  bool goal_reached = false;
  bool timed_out = false;  // max_ops spent
  bool deviated = false;   // the sequencer left K
  std::string aborted;     // why the episode stopped early ("" if not)
  int frames = 0;          // recorded besides the first
  Delivery delivery = Delivery::kNotPosted;
  std::optional<client::EncounterResult> posted;
  std::string post_error;
};

// The report as JSON (what `iom-robot run` prints).
nlohmann::json ReportJson(const EncounterReport& report);

class EncounterRunner {
 public:
  EncounterRunner(RunnerOptions options, client::Client* client,
                  SkillExecutor* executor, FrameSource* camera,
                  Spool* spool = nullptr);

  // Runs one encounter with `task` (which must be the daemon's model of
  // it, or a copy). Errors only when nothing could start: no first frame
  // (the camera's status). Everything after that is in the report.
  StatusOr<EncounterReport> RunEncounter(const Task& task);

 private:
  void Recall(const Task& task, const std::string& first_frame,
              EncounterReport& report);
  void Act(const Task& task, EncounterReport& report,
           std::vector<std::string>& frames);
  void RecordFrame(std::vector<std::string>& frames, bool& camera_done);
  client::EncounterRequest BuildRequest(const EncounterReport& report,
                                        std::string first_frame,
                                        std::vector<std::string> frames) const;
  void Deliver(const client::EncounterRequest& request,
               EncounterReport& report);

  RunnerOptions options_;
  client::Client* client_;
  SkillExecutor* executor_;
  FrameSource* camera_;
  Spool* spool_;
};

}  // namespace iom::robot

#endif  // IOM_ROBOT_ENCOUNTER_RUNNER_H_
