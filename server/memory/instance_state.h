// What the memory keeps of an instance for a task besides K̂: the start
// state its encounters revealed and the state the last one left, as JSON in
// the procedure record. For `persist` tasks the next encounter starts from
// NextEncounterStart(start, left), and the recalled procedure is κ of that.
#ifndef IOM_SERVER_MEMORY_INSTANCE_STATE_H_
#define IOM_SERVER_MEMORY_INSTANCE_STATE_H_

#include <optional>
#include <string>
#include <vector>

#include "proto/task.h"
#include "server/store/records.h"

namespace iom::memory {

struct InstanceState {
  std::optional<WorldState> start;  // revealed start of the last encounter
  std::optional<WorldState> left;   // what the last encounter left
};

std::string EncodeInstanceState(const Task& task, const InstanceState& state);
// Tolerant: a record written for an older task version decodes as empty.
InstanceState DecodeInstanceState(const Task& task, const std::string& json);

// The start state expected at the next encounter, when known.
std::optional<WorldState> ExpectedStart(const Task& task,
                                        const InstanceState& state);

// What to recall: κ of the expected start for tasks with persisting
// variables (falling back to the stored K̂), the stored K̂ otherwise.
Procedure ProcedureToRecall(const Task& task,
                            const store::ProcedureRecord& record);

}  // namespace iom::memory

#endif  // IOM_SERVER_MEMORY_INSTANCE_STATE_H_
