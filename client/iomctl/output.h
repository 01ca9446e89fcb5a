// iomctl's shared plumbing: the invocation context every subcommand runs
// with, exit codes, tables and JSON output.
//
// Exit codes (docs/api.md, "iomctl"):
//   0 ok, 1 the daemon answered an error (or a result could not be
//   written), 2 usage error (bad arguments, unreadable input file),
//   3 cannot connect (no answer from the daemon).
//
// Thread-safety: single-threaded command-line tool.
#ifndef IOM_CLIENT_IOMCTL_OUTPUT_H_
#define IOM_CLIENT_IOMCTL_OUTPUT_H_

#include <functional>
#include <iosfwd>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "iom/client.h"

namespace CLI {
class App;
}

namespace iom::ctl {

enum ExitCode { kOk = 0, kServerError = 1, kUsage = 2, kCannotConnect = 3 };

struct Context {
  client::Client* client = nullptr;
  bool json = false;  // machine output
  std::ostream* out = nullptr;
  std::ostream* err = nullptr;
};

// What the chosen subcommand will do once parsing succeeded.
using Action = std::function<int(Context&)>;
// Each Add*Commands registers its subcommands on `app`; the chosen one's
// CLI11 callback stores its Action in *action.
void AddInstanceCommands(CLI::App& app, Action* action);
void AddTaskCommands(CLI::App& app, Action* action);
void AddServiceCommands(CLI::App& app, Action* action);

// Reports `error` on stderr (and as {"error": {...}} on stdout with --json)
// and returns its exit code: kCannotConnect for a transport failure, kUsage
// for a call refused before sending, else kServerError.
int Fail(Context& ctx, const client::Error& error);
// A local problem with the arguments: message on stderr, kUsage.
int UsageError(Context& ctx, const std::string& message);

// Pretty-prints a JSON text (the daemon's answer) on stdout.
void PrintJson(Context& ctx, const std::string& json_text);

// "release-latch,open-door" ("-" for none).
std::string Join(const client::Procedure& procedure);
std::string OrDash(const std::optional<std::string>& value);
std::string OrDash(const std::optional<int64_t>& value);

// Reads a whole file; nullopt if it cannot be read.
std::optional<std::string> ReadFileBytes(const std::string& path);

// A plain text table: columns left-aligned, two spaces apart.
class Table {
 public:
  explicit Table(std::vector<std::string> header);
  void Add(std::vector<std::string> row);
  void Print(std::ostream& out) const;

 private:
  std::vector<std::vector<std::string>> rows_;  // rows_[0] is the header
};

}  // namespace iom::ctl

#endif  // IOM_CLIENT_IOMCTL_OUTPUT_H_
