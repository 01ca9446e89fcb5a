// iomd: the IOM memory daemon. `iomd --help` lists every option;
// `iomd migrate --help` the store copy (server/migrate.h).
#include <malloc.h>
#include <signal.h>
#include <spdlog/spdlog.h>

#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <string_view>

#include "server/config.h"
#include "server/daemon.h"
#include "server/migrate.h"

int main(int argc, char** argv) {
  // glibc gives threads that allocate at once their own arenas (up to 8
  // per core) and keeps what each freed: with 32 HTTP workers decoding
  // large bodies, RSS climbed to the sum of every arena's peak. A few
  // arenas keep lock contention low; MALLOC_ARENA_MAX overrides.
  if (!std::getenv("MALLOC_ARENA_MAX")) mallopt(M_ARENA_MAX, 4);
  if (argc > 1 && std::string_view(argv[1]) == "migrate") {
    spdlog::set_level(spdlog::level::warn);
    return iom::daemon::RunMigrate(argc - 1, argv + 1, std::cout, std::cerr);
  }
  iom::daemon::ParsedCommandLine parsed =
      iom::daemon::ParseCommandLine(argc, argv);
  if (parsed.exit_code) {
    std::cout << parsed.output;
    return *parsed.exit_code;
  }
  spdlog::set_level(spdlog::level::from_str(parsed.config.log_level));
  spdlog::set_pattern("%Y-%m-%dT%H:%M:%S.%eZ %l %v",
                      spdlog::pattern_time_type::utc);
  // Signals are taken synchronously by this thread; every other thread
  // inherits the blocked mask.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGTERM);
  sigaddset(&signals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);
  signal(SIGPIPE, SIG_IGN);

  auto daemon = iom::daemon::Daemon::Start(parsed.config);
  if (!daemon.ok()) {
    spdlog::critical("iomd: start failed: {}", daemon.status().ToString());
    return 1;
  }
  // For scripts and tests that asked for port 0.
  std::printf("iomd: listening on port %d\n", (*daemon)->port());
  std::fflush(stdout);
  int received = 0;
  sigwait(&signals, &received);
  spdlog::info("iomd: signal={} shutting down", received);
  (*daemon)->Shutdown();
  return 0;
}
