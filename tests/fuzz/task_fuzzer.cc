// Task files: the text of schema/tasks/*.json, --tasks-dir files and
// PUT /v1/tasks/{name} bodies. Properties: a task that parses has a
// canonical form that parses again to the same canonical form (iomd stores
// the canonical text and reloads it at every start), and the computed
// objects (κ, c(p), K°(p), probes) can be evaluated on it.
#include <string_view>

#include "proto/json_util.h"
#include "proto/task.h"
#include "tests/fuzz/fuzz_targets.h"

namespace iom::fuzz {
namespace {

void Exercise(const Task& task, const uint8_t* data, size_t size) {
  const std::string canonical = task.ToJson().dump();
  StatusOr<Task> again = Task::FromJsonText(canonical);
  IOM_FUZZ_CHECK(again.ok());
  IOM_FUZZ_CHECK(again->ToJson().dump() == canonical);
  IOM_FUZZ_CHECK(!task.procedures().empty());
  // An op log drawn from the input bytes, over the task's own ops.
  std::vector<ExecutedOp> log;
  const size_t ops = task.operations().size();
  for (size_t i = 0; i < size && i < 12 && ops > 0; ++i) {
    ExecutedOp op;
    op.op = task.operations()[data[i] % ops].name;
    op.outcome = static_cast<Outcome>((data[i] >> 4) % 3);
    log.push_back(op);
  }
  Procedure seq;
  for (const ExecutedOp& op : log) seq.push_back(op.op);
  for (const WorldState& s : task.hidden_states()) {
    (void)task.optimal_for(s);
    (void)task.redundancy(seq, s);
    (void)task.Execute(s, seq);
    const WorldState left = task.StateAfter(s, log);
    (void)task.NextEncounterStart(s, left);
    StatusOr<WorldState> parsed =
        task.ParseState(task.DescribeState(left, true));
    IOM_FUZZ_CHECK(parsed.ok() && *parsed == left);
  }
  (void)task.training_conditions(log);
  for (const Procedure& probe : task.probes()) (void)task.IsUncovering(probe);
}

}  // namespace

int FuzzTask(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  // The file loader parses the text itself (declaration order kept); the
  // PUT route parses bounded JSON and hands the (key-sorted) object over.
  StatusOr<Task> from_text = Task::FromJsonText(text);
  if (from_text.ok()) Exercise(*from_text, data, size);
  StatusOr<nlohmann::json> body = ParseJsonBounded(text, 32);
  if (body.ok()) {
    StatusOr<Task> from_body = Task::FromJson(*body);
    if (from_body.ok()) Exercise(*from_body, data, size);
  }
  return 0;
}

}  // namespace iom::fuzz

IOM_FUZZ_ENTRY(FuzzTask)
