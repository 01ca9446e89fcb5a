// Derivation of a task's candidate procedures 𝒦 and uncovering probes 𝒰
// when the task file omits them (docs/design.md#the-task-model; the
// paper's ν(𝒦), §III-F).
#ifndef IOM_PROTO_TASK_DERIVE_H_
#define IOM_PROTO_TASK_DERIVE_H_

#include <vector>

#include "proto/task.h"

namespace iom {

// The shortest failure-free op sequences that reach the goal from `state`,
// at most `max_count` of them, in operation-declaration order.
std::vector<Procedure> ShortestCompletions(const Task& task,
                                           const WorldState& state,
                                           size_t max_count);

// 𝒦 derived: the union over hidden states of their shortest completions.
std::vector<Procedure> DeriveProcedures(const Task& task);

// 𝒰 derived: the candidates that are uncovering; when none is, the shortest
// op sequence (up to 10 ops) whose outcomes separate every κ class; when no
// sequence can (the state is not observable through outcomes), the
// candidate that completes the task from the most hidden states.
std::vector<Procedure> DeriveProbes(const Task& task);

}  // namespace iom

#endif  // IOM_PROTO_TASK_DERIVE_H_
