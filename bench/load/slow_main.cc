// iom-slow-load: what a slow-head flood (slowloris) does to normal robots.
// Starts iomd, registers a few objects, then measures one normal client's
// recalls (sequential, from 127.0.0.1) with no flood, and again while
// --slow-clients connections from --slow-addresses source addresses
// (127.0.0.2 ...) trickle request heads. Reports recall p50/p99 of both,
// normal requests refused, what the flood got, and iomd's RSS.
//
//   iom-slow-load --slow-clients 1000 --slow-addresses 1
//   iom-slow-load --slow-clients 1000 --slow-addresses 50 --recalls 300
//
// Loopback only; every loop is bounded by --recalls and --max-seconds.
#include <httplib.h>
#include <sys/resource.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "bench/load/launcher.h"
#include "bench/load/slow_flood.h"
#include "bench/load/workload.h"

namespace iom::load {
namespace {

using Clock = std::chrono::steady_clock;

struct Phase {
  std::vector<double> ms;
  int refused = 0;  // 503
  int failed = 0;   // no answer or another status
};

double Pct(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, size_t(p * double(v.size() - 1) + 0.5))];
}

Phase Recalls(int port, const Workload& w, int count, double max_s) {
  Phase ph;
  httplib::Client c("127.0.0.1", port);
  c.set_tcp_nodelay(true);
  c.set_read_timeout(30, 0);
  c.set_connection_timeout(30, 0);
  const auto end = Clock::now() + std::chrono::milliseconds(int64_t(max_s * 1e3));
  for (int i = 0; i < count && Clock::now() < end; ++i) {
    const auto t0 = Clock::now();
    auto res = c.Post("/v1/recall", w.RecallBody(i % w.objects(), 1, "bench"),
                      "application/json");
    const double ms =
        std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    if (res && res->status == 200) {
      ph.ms.push_back(ms);
    } else if (res && res->status == 503) {
      ++ph.refused;
    } else {
      ++ph.failed;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return ph;
}

void Print(const char* name, const Phase& p) {
  std::printf("%-28s recalls %4zu  p50 %7.1f ms  p99 %7.1f ms  refused %d"
              "  failed %d\n",
              name, p.ms.size(), Pct(p.ms, 0.5), Pct(p.ms, 0.99), p.refused,
              p.failed);
}

}  // namespace
}  // namespace iom::load

int main(int argc, char** argv) {
  using namespace iom::load;
  std::string iomd = IOM_DEFAULT_IOMD;
  std::vector<std::string> iomd_args;
  int slow_clients = 1000, slow_addresses = 1, recalls = 200, objects = 8;
  double max_seconds = 120, settle_s = 3;
  CLI::App app{"iom-slow-load: recall latency under a slow-head flood"};
  app.add_option("--iomd", iomd, "the iomd binary to start");
  app.add_option("--iomd-arg", iomd_args, "extra iomd flag (repeatable)");
  app.add_option("--slow-clients", slow_clients, "flood connections")
      ->capture_default_str();
  app.add_option("--slow-addresses", slow_addresses,
                 "source addresses of the flood (127.0.0.2 ...)")
      ->check(CLI::Range(1, 200))
      ->capture_default_str();
  app.add_option("--recalls", recalls, "normal recalls per phase")
      ->capture_default_str();
  app.add_option("--objects", objects, "objects registered")
      ->capture_default_str();
  app.add_option("--max-seconds", max_seconds, "bound of each phase")
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  // Two descriptors per flood connection (ours and iomd's, same limit).
  rlimit nofile{};
  ::getrlimit(RLIMIT_NOFILE, &nofile);
  nofile.rlim_cur = nofile.rlim_max;
  ::setrlimit(RLIMIT_NOFILE, &nofile);

  const std::string dir =
      (std::filesystem::temp_directory_path() /
       ("iom_slow_load_" + std::to_string(::getpid())))
          .string();
  Launched launched;
  std::string error;
  if (!launched.Start(iomd, dir, iomd_args, &error)) {
    std::fprintf(stderr, "iom-slow-load: %s\n", error.c_str());
    return 1;
  }
  Workload w(WorkloadConfig{.objects = objects, .views = 2});
  {
    httplib::Client c("127.0.0.1", launched.port());
    c.set_read_timeout(60, 0);
    for (int k = 0; k < objects; ++k) {
      auto res = c.Post("/v1/encounters", w.RegisterBody(k), "application/json");
      if (!res || res->status != 201) {
        std::fprintf(stderr, "iom-slow-load: registering %d failed\n", k);
        return 1;
      }
    }
  }
  Recalls(launched.port(), w, 20, max_seconds);  // warm-up
  const Phase quiet = Recalls(launched.port(), w, recalls, max_seconds);
  const Memory before = ReadMemory(launched.pid());
  SlowFlood flood(launched.port(), slow_clients, slow_addresses,
                  max_seconds + settle_s + 10);
  flood.Start();
  std::this_thread::sleep_for(
      std::chrono::milliseconds(int64_t(settle_s * 1000)));
  const FloodStats at_start = flood.stats();
  const Phase flooded = Recalls(launched.port(), w, recalls, max_seconds);
  const FloodStats at_end = flood.stats();
  const Memory during = ReadMemory(launched.pid());
  flood.Stop();
  std::printf("iom-slow-load: %d slow clients from %d address(es), %d "
              "recalls per phase\n",
              slow_clients, slow_addresses, recalls);
  Print("no flood", quiet);
  Print("during the flood", flooded);
  std::printf("flood: open after %.0f s %zu, at the end %zu; opened %zu, "
              "refused 503 %zu, closed otherwise %zu\n",
              settle_s, at_start.open_now, at_end.open_now, at_end.opened,
              at_end.refused, at_end.timed_out);
  std::printf("iomd RSS: %ld MiB before the flood, %ld MiB during (peak %ld "
              "MiB)\n",
              before.rss_kib / 1024, during.rss_kib / 1024,
              during.hwm_kib / 1024);
  launched.Stop();
  std::filesystem::remove_all(dir);
  return flooded.refused + flooded.failed > 0 ? 2 : 0;
}
