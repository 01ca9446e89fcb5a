// SkillExecutor: how the robot's own controller runs one atomic operation
// ("release-latch") and says what happened. The encounter loop asks the
// soft-bias sequencer for the next op, hands it to the executor, and feeds
// the outcome back; the executor never decides what to run.
//
// Adapters (MakeExecutor specs):
//   exec:CMD     an external command per op (CommandExecutor)
//   http:URL     an HTTP skill endpoint (HttpSkillExecutor)
//   script:FILE  a scripted dry run, no robot (ScriptedExecutor)
//
// Outcome rules shared by every adapter: `succeeded` and `failed` are the
// skill's own verdict; everything the executor cannot vouch for (a crash, a
// garbled answer, a timeout) is `unknown`, never `failed`, because a failure
// is evidence about the object's hidden state and the daemon learns from it.
// A skill that could not be started at all (command missing, endpoint
// refusing connections) did not happen: `ran` is false and the encounter
// ends there.
//
// Thread-safety: an executor runs one op at a time; calls come from the
// thread running the encounter.
#ifndef IOM_ROBOT_EXECUTOR_H_
#define IOM_ROBOT_EXECUTOR_H_

#include <chrono>
#include <map>
#include <memory>
#include <optional>
#include <string>

#include "proto/status.h"
#include "proto/task.h"

namespace iom::robot {

struct SkillRequest {
  std::string op;             // an operation of the task
  std::string task;           // the task's name
  std::string robot_id;       // may be empty
  std::string encounter_key;  // the encounter's idempotency key
  int index = 0;              // the op's position in the encounter, from 0
};

struct SkillResult {
  Outcome outcome = Outcome::kUnknown;
  // Whether the task is now complete, when the skill can sense it.
  std::optional<bool> goal_reached;
  bool ran = true;         // false: the skill could not be started
  bool timed_out = false;  // the op ran past its timeout and was stopped
  std::string detail;      // for logs ("exit 1", "HTTP 500", ...)
};

struct ExecutorOptions {
  // Per op. A hung exec skill is killed (SIGTERM, then SIGKILL after
  // kill_grace); an HTTP skill's request is abandoned. Either way the
  // outcome is unknown.
  std::chrono::milliseconds op_timeout{30000};
  // Op-specific timeouts, over op_timeout ("open-door" -> 60 s for a slow
  // arm motion).
  std::map<std::string, std::chrono::milliseconds> op_timeouts;
  std::chrono::milliseconds kill_grace{500};

  std::chrono::milliseconds TimeoutFor(const std::string& op) const {
    auto it = op_timeouts.find(op);
    return it == op_timeouts.end() ? op_timeout : it->second;
  }
};

// Reads an "OP=MS" op timeout (the --op-timeout flag) into `options`;
// kInvalidArgument for a bad op name or a non-positive time.
Status AddOpTimeout(const std::string& spec, ExecutorOptions& options);

class SkillExecutor {
 public:
  virtual ~SkillExecutor() = default;
  // Called once before an encounter's first op with the task model, which
  // outlives the encounter.
  virtual void BeginEncounter(const Task& task) { (void)task; }
  virtual SkillResult Run(const SkillRequest& request) = 0;
  // What it is, for logs and reports ("exec:./skills/{op}.sh").
  virtual std::string Describe() const = 0;
};

// Builds an executor from a spec (see above). kInvalidArgument names the
// problem: an unknown scheme, an empty command, a bad URL, an unreadable or
// malformed script.
StatusOr<std::unique_ptr<SkillExecutor>> MakeExecutor(
    const std::string& spec, const ExecutorOptions& options);

// Whether `value` may be substituted into a command or sent to a skill: a
// letter or digit first, then letters, digits, '_', '.', '-' (no '/', no
// leading '-'), at most 128 characters. Op and task names come from the
// daemon, so they are checked before they reach a command line.
bool IsSafeSkillToken(const std::string& value);

}  // namespace iom::robot

#endif  // IOM_ROBOT_EXECUTOR_H_
