// iom-mock-vlm: a deterministic OpenAI-compatible VLM for IOM's tests.
// Prints "listening on PORT" once it accepts connections; stops cleanly on
// SIGINT/SIGTERM. Switches: docs/vlm.md.
#include <signal.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <csignal>
#include <cstdio>
#include <string>
#include <thread>

#include "tests/mock_vlm/mock_config.h"
#include "tests/mock_vlm/mock_server.h"

namespace {

bool SplitHostPort(const std::string& listen, std::string* host, int* port) {
  const size_t colon = listen.rfind(':');
  if (colon == std::string::npos || colon == 0) return false;
  *host = listen.substr(0, colon);
  try {
    size_t used = 0;
    *port = std::stoi(listen.substr(colon + 1), &used);
    return used == listen.size() - colon - 1 && *port >= 0 && *port <= 65535;
  } catch (const std::exception&) {
    return false;
  }
}

void AddSwitches(CLI::App& app, iom::mock::MockConfig& c) {
  auto rate = CLI::Range(0.0, 1.0);
  app.add_option("--latency-ms", c.latency_ms, "delay before every answer");
  app.add_option("--error-rate", c.error_rate,
                 "answer --http-status at this rate")
      ->check(rate);
  app.add_option("--http-status", c.http_status, "status of injected errors")
      ->check(CLI::Range(100, 599));
  app.add_option("--retry-after", c.retry_after_s,
                 "Retry-After seconds on errors (-1: none)");
  app.add_option("--fail-next", c.fail_next, "fail the next N chat requests");
  app.add_option("--malformed-rate", c.malformed_rate, "garbage 200 answers")
      ->check(rate);
  app.add_option("--truncate-rate", c.truncate_rate, "bodies cut off mid-way")
      ->check(rate);
  app.add_option("--oversize-rate", c.oversize_rate, "oversized bodies")
      ->check(rate);
  app.add_option("--oversize-bytes", c.oversize_bytes,
                 "size of an oversized body");
  app.add_option("--wrong-rate", c.wrong_rate, "wrong-candidate answers")
      ->check(rate);
  app.add_option("--trickle", c.trickle_ms, "send the body one byte per N ms");
  app.add_flag("--fence", c.fence, "wrap answers in ```json fences");
  app.add_option("--match-threshold", c.match_threshold,
                 "recall thumbnail distance");
  app.add_option("--api-key", c.api_key, "require Authorization: Bearer KEY");
  app.add_option("--model", c.model, "model id reported by /v1/models");
  app.add_option("--seed", c.seed, "fault-injection seed");
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app("Deterministic mock of an OpenAI-compatible VLM for IOM tests");
  std::string listen = "127.0.0.1:0";
  std::string log_level = "warn";
  iom::mock::MockConfig config;
  app.add_option("--listen", listen, "HOST:PORT, port 0 picks a free one");
  app.add_option("--log-level", log_level, "spdlog level");
  AddSwitches(app, config);
  CLI11_PARSE(app, argc, argv);

  std::string host;
  int port = 0;
  if (!SplitHostPort(listen, &host, &port)) {
    std::fprintf(stderr, "iom-mock-vlm: bad --listen '%s'\n", listen.c_str());
    return 2;
  }
  spdlog::set_level(spdlog::level::from_str(log_level));

  // Block the stop signals in every thread; one thread waits for them.
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGINT);
  sigaddset(&stop_signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);
  std::signal(SIGPIPE, SIG_IGN);

  iom::mock::MockServer server(config);
  const int bound = server.Bind(host, port);
  if (bound < 0) {
    std::fprintf(stderr, "iom-mock-vlm: cannot listen on %s\n", listen.c_str());
    return 1;
  }
  std::thread waiter([&server, stop_signals] {
    int sig = 0;
    sigwait(&stop_signals, &sig);
    server.Stop();
  });
  std::printf("listening on %d\n", bound);
  std::fflush(stdout);
  const bool ok = server.Run();
  // Run() can also end on its own (socket error): wake the waiter.
  if (!ok) kill(getpid(), SIGTERM);
  waiter.join();
  return ok ? 0 : 1;
}
