#include "server/migrate.h"

#include <CLI/CLI.hpp>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <optional>
#include <sstream>
#include <string>

#include "server/store/copy.h"
#include "server/store/open_store.h"

namespace iom::daemon {
namespace {

struct MigrateArgs {
  std::string from;
  std::string to;
  bool verify_only = false;
  size_t batch_rows = store::CopyOptions{}.batch_rows;
};

// Parses `argv`; an exit code when it asked for help or was wrong.
std::optional<int> Parse(int argc, char** argv, MigrateArgs* args,
                         std::ostream& out, std::ostream& err) {
  CLI::App app{
      "iomd migrate: copy a store into another and verify it (counts and "
      "SHA-256 per table); safe to re-run"};
  app.add_option("--from", args->from, "source: sqlite:DIR or postgresql://...")
      ->required();
  app.add_option("--to", args->to,
                 "target: sqlite:DIR or postgresql://... "
                 "(default $IOM_DATABASE_URL)")
      ->envname("IOM_DATABASE_URL");
  app.add_flag("--verify-only", args->verify_only,
               "compare source and target, write nothing");
  app.add_option("--batch-rows", args->batch_rows, "rows per target commit")
      ->check(CLI::Range(1, 1'000'000))
      ->capture_default_str();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e, out, err);
    return code == 0 ? 0 : 2;
  }
  if (args->to.empty()) {
    err << "iomd migrate: --to (or IOM_DATABASE_URL) is required\n";
    return 2;
  }
  if (args->to == args->from) {
    err << "iomd migrate: --from and --to name the same store\n";
    return 2;
  }
  return std::nullopt;
}

StatusOr<std::unique_ptr<store::Store>> Open(const std::string& role,
                                             const std::string& url) {
  auto opened = store::OpenStore({.database_url = url});
  if (!opened.ok()) {
    return opened.status().WithContext(role + " " +
                                       store::RedactDatabaseUrl(url));
  }
  return std::move(opened).value();
}

// A mistyped sqlite:DIR source would otherwise be created empty and
// "copied" with every table verified.
Status CheckSourceExists(const std::string& url) {
  auto parsed = store::ParseDatabaseUrl(url);
  if (!parsed.ok() || parsed->kind != store::DatabaseUrl::Kind::kSqlite) {
    return Status::Ok();  // OpenStore reports it
  }
  const std::string file =
      parsed->sqlite_dir + "/" + std::string(store::kSqliteFileName);
  std::error_code ec;
  if (std::filesystem::exists(file, ec)) return Status::Ok();
  return NotFound("--from " + url + ": no store (" + file + ")");
}

}  // namespace

int RunMigrate(int argc, char** argv, std::ostream& out, std::ostream& err) {
  MigrateArgs args;
  if (auto code = Parse(argc, argv, &args, out, err)) return *code;
  if (Status s = CheckSourceExists(args.from); !s.ok()) {
    err << "iomd migrate: " << s.ToString() << "\n";
    return 1;
  }
  out << "iomd migrate: from " << store::RedactDatabaseUrl(args.from) << " to "
      << store::RedactDatabaseUrl(args.to)
      << (args.verify_only ? " (verify only)" : "") << "\n";
  auto from = Open("--from", args.from);
  if (!from.ok()) {
    err << "iomd migrate: " << from.status().ToString() << "\n";
    return 1;
  }
  auto to = Open("--to", args.to);
  if (!to.ok()) {
    err << "iomd migrate: " << to.status().ToString() << "\n";
    return 1;
  }
  store::CopyOptions options;
  options.verify_only = args.verify_only;
  options.batch_rows = args.batch_rows;
  auto report = store::CopyStore(**from, **to, options);
  if (!report.ok()) {
    err << "iomd migrate: " << report.status().ToString()
        << " (nothing is lost: fix the cause and run it again)\n";
    return 1;
  }
  out << store::FormatCopyReport(*report);
  return report->ok() ? 0 : 1;
}

}  // namespace iom::daemon
