// The vocabulary every layer shares, from proto to the installed client: a
// procedure (the ops to run, by name), an op's outcome, and one executed op
// of an encounter's log (docs/design.md#the-task-model).
//
// Header-only and free of other IOM headers on purpose: the client library
// copies it to iom/procedure.h and installs it beside iom/types.h
// (client/CMakeLists.txt), so a robot's code and iomd name these alike.
//
// Thread-safety: value types and pure functions.
#ifndef IOM_PROTO_PROCEDURE_H_
#define IOM_PROTO_PROCEDURE_H_

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace iom {

// Ops as executed or as a procedure: a list of operation names
// ("release-latch").
using Procedure = std::vector<std::string>;

enum class Outcome { kSucceeded, kFailed, kUnknown };

// "succeeded" | "failed" | "unknown": the names on the wire and in spools.
constexpr std::string_view OutcomeName(Outcome outcome) {
  switch (outcome) {
    case Outcome::kSucceeded:
      return "succeeded";
    case Outcome::kFailed:
      return "failed";
    case Outcome::kUnknown:
      return "unknown";
  }
  return "unknown";
}

// Inverse of OutcomeName; nullopt for any other text.
constexpr std::optional<Outcome> ParseOutcome(std::string_view name) {
  if (name == "succeeded") return Outcome::kSucceeded;
  if (name == "failed") return Outcome::kFailed;
  if (name == "unknown") return Outcome::kUnknown;
  return std::nullopt;
}

// One operation of an encounter's log, with what the robot observed.
struct ExecutedOp {
  std::string op;
  Outcome outcome = Outcome::kUnknown;
  bool operator==(const ExecutedOp&) const = default;
};

}  // namespace iom

#endif  // IOM_PROTO_PROCEDURE_H_
