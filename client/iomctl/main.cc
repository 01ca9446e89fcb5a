// iomctl: the command-line front end of iomd's REST API (docs/api.md).
//
//   iomctl [--server URL] [--token T] [--json] <command> ...
//
// --server defaults to $IOM_SERVER, else http://127.0.0.1:8080; --token to
// $IOM_TOKEN. The token is sent as a bearer credential and never printed.
//
//   iomctl migrate --from URL --to URL    runs `iomd migrate` (migrate.h)
#include <CLI/CLI.hpp>
#include <iostream>
#include <string_view>

#include "client/iomctl/migrate.h"
#include "client/iomctl/output.h"

namespace {

constexpr char kVersion[] = "0.1.0";

struct Globals {
  std::string server = "http://127.0.0.1:8080";
  std::string token;
  bool json = false;
  double timeout_s = 30;
  int retries = 2;
};

void AddGlobals(CLI::App& app, Globals& g) {
  app.add_option("--server", g.server, "iomd base URL")
      ->envname("IOM_SERVER")
      ->capture_default_str();
  // No default shown and no envname in the help text's value: the token
  // must not end up in a terminal scrollback.
  app.add_option("--token", g.token, "bearer token (or set IOM_TOKEN)")
      ->envname("IOM_TOKEN");
  app.add_flag("--json", g.json, "machine output: JSON on stdout");
  app.add_option("--timeout", g.timeout_s, "seconds to wait for an answer")
      ->check(CLI::Range(0.1, 3600.0))
      ->capture_default_str();
  app.add_option("--retries", g.retries,
                 "retries on 429/503 and lost connections")
      ->check(CLI::Range(0, 10))
      ->capture_default_str();
  app.set_version_flag("--client-version", std::string("iomctl ") + kVersion);
}

iom::client::ClientOptions MakeOptions(const Globals& g) {
  iom::client::ClientOptions o;
  o.base_url = g.server;
  o.token = g.token;
  const auto timeout =
      std::chrono::milliseconds(static_cast<int64_t>(g.timeout_s * 1000));
  o.read_timeout = o.write_timeout = timeout;
  o.connect_timeout = std::min(timeout, std::chrono::milliseconds(5000));
  o.max_retries = g.retries;
  o.user_agent = std::string("iomctl/") + kVersion;
  return o;
}

}  // namespace

int main(int argc, char** argv) {
  // Not a REST command: the store copy runs in iomd, with its own options.
  if (argc > 1 && std::string_view(argv[1]) == "migrate") {
    return iom::ctl::ExecIomdMigrate(argc - 1, argv + 1);
  }
  CLI::App app{"iomctl: inspect and administer an iomd memory daemon"};
  app.fallthrough();  // --json and --server also after the subcommand
  app.require_subcommand(1);
  app.footer(
      "iomctl migrate --from URL --to URL: copy a store and verify it (runs "
      "iomd migrate; iomctl migrate --help)");
  Globals globals;
  AddGlobals(app, globals);
  iom::ctl::Action action;
  iom::ctl::AddInstanceCommands(app, &action);
  iom::ctl::AddTaskCommands(app, &action);
  iom::ctl::AddServiceCommands(app, &action);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return iom::ctl::kUsage;
  }
  if (!action) return iom::ctl::kUsage;
  iom::client::Client client(MakeOptions(globals));
  iom::ctl::Context ctx{&client, globals.json, &std::cout, &std::cerr};
  return action(ctx);
}
