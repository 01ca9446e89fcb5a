// iom-load: N concurrent robot clients against iomd on loopback for a
// fixed time, mixing recalls (a camera frame each) and encounter posts
// (with frames); reports throughput, latency percentiles per route, every
// status seen, errors, and the daemon's RSS growth. Not a test: numbers go
// to docs/reliability.md.
//
//   iom-load --clients 8 --duration 30                 # starts its own iomd
//   iom-load --recall-share 0 --frames 10 --clients 4  # ingest only
//   iom-load --iomd-arg=--max-inflight=1 --iomd-arg=--max-queued=2
//            --clients 32                              # saturated (one line)
//   iom-load --url http://127.0.0.1:8080 --pid $(pidof iomd)
//
// After the measured window it waits for the daemon's job queue to drain
// (the frames keyed after the answer) and reports how long that took, so
// an ingest rate is quoted with the work it deferred, not without it.
#include <httplib.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <random>
#include <thread>

#include "bench/load/launcher.h"
#include "bench/load/workload.h"

namespace iom::load {
namespace {

using json = nlohmann::json;
using Clock = std::chrono::steady_clock;

struct Options {
  std::string url;
  std::string iomd = IOM_DEFAULT_IOMD;
  std::vector<std::string> iomd_args;
  std::string data_dir;
  bool keep_data = false;
  int pid = 0;
  std::string token;
  int clients = 8;
  double duration_s = 20;
  double warmup_s = 3;
  double recall_share = 0.5;
  int frames = 10;
  int width = 640;
  int height = 480;
  int objects = 24;
  int views = 4;  // distinct frames per object; encounters cycle through them
  double drain_timeout_s = 300;
  uint32_t seed = 1;
  std::string json_path;
};

struct Sample {
  bool recall = false;
  int status = 0;  // 0: no answer (transport error)
  double ms = 0;
  bool retry_after = false;
};

struct RouteReport {
  size_t requests = 0;
  size_t ok = 0;
  std::map<int, size_t> statuses;
  size_t transport_errors = 0;
  size_t server_errors = 0;  // 5xx other than 503 (and 507)
  size_t overloaded = 0;     // 503
  size_t overloaded_without_retry_after = 0;
  double p50 = 0, p90 = 0, p99 = 0, max = 0, ok_per_s = 0;
};

double Percentile(std::vector<double>& v, double p) {
  if (v.empty()) return 0;
  const size_t i =
      std::min(v.size() - 1, static_cast<size_t>(p * (v.size() - 1) + 0.5));
  std::nth_element(v.begin(), v.begin() + static_cast<long>(i), v.end());
  return v[i];
}

RouteReport Summarise(const std::vector<Sample>& samples, bool recall,
                      double seconds) {
  RouteReport r;
  std::vector<double> ok_ms;
  for (const Sample& s : samples) {
    if (s.recall != recall) continue;
    ++r.requests;
    if (s.status == 0) {
      ++r.transport_errors;
      continue;
    }
    ++r.statuses[s.status];
    if (s.status / 100 == 2) {
      ++r.ok;
      ok_ms.push_back(s.ms);
    } else if (s.status == 503) {
      ++r.overloaded;
      if (!s.retry_after) ++r.overloaded_without_retry_after;
    } else if (s.status >= 500 && s.status != 507) {
      ++r.server_errors;
    }
  }
  r.ok_per_s = seconds > 0 ? static_cast<double>(r.ok) / seconds : 0;
  r.p50 = Percentile(ok_ms, 0.50);
  r.p90 = Percentile(ok_ms, 0.90);
  r.p99 = Percentile(ok_ms, 0.99);
  r.max = ok_ms.empty() ? 0 : *std::max_element(ok_ms.begin(), ok_ms.end());
  return r;
}

json ToJson(const RouteReport& r) {
  json statuses = json::object();
  for (const auto& [code, n] : r.statuses) statuses[std::to_string(code)] = n;
  return {
      {"requests", r.requests},
      {"ok", r.ok},
      {"ok_per_s", r.ok_per_s},
      {"latency_ms",
       {{"p50", r.p50}, {"p90", r.p90}, {"p99", r.p99}, {"max", r.max}}},
      {"statuses", statuses},
      {"transport_errors", r.transport_errors},
      {"server_errors_5xx", r.server_errors},
      {"overloaded_503", r.overloaded},
      {"overloaded_503_without_retry_after", r.overloaded_without_retry_after}};
}

struct Drain {
  int64_t queued_at_end = 0;
  double seconds = 0;
  bool drained = false;
};

// iom_jobs_queued from /metrics; -1 when unreadable.
int64_t QueuedJobs(httplib::Client& c, const httplib::Headers& auth) {
  auto res = c.Get("/metrics", auth);
  if (!res || res->status != 200) return -1;
  const std::string name = "\niom_jobs_queued ";
  const size_t at = res->body.find(name);
  if (at == std::string::npos) return -1;
  return std::atoll(res->body.c_str() + at + name.size());
}

// Waits for the job queue to empty: the work the daemon deferred past its
// answers (frames keyed after the 201) is part of the ingest's cost.
Drain WaitForJobs(const std::string& host, int port,
                  const httplib::Headers& auth, double timeout_s) {
  httplib::Client c(host, port);
  c.set_tcp_nodelay(true);
  Drain d;
  const Clock::time_point t0 = Clock::now();
  d.queued_at_end = QueuedJobs(c, auth);
  for (int64_t n = d.queued_at_end; n > 0;) {
    if (std::chrono::duration<double>(Clock::now() - t0).count() > timeout_s) {
      return d;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    n = QueuedJobs(c, auth);
  }
  d.drained = d.queued_at_end >= 0;
  d.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  return d;
}

void PrintRoute(const char* name, const RouteReport& r) {
  std::printf("%-16s %8zu %8zu %9.1f %8.1f %8.1f %8.1f %8.1f  ", name,
              r.requests, r.ok, r.ok_per_s, r.p50, r.p90, r.p99, r.max);
  for (const auto& [code, n] : r.statuses) std::printf("%d:%zu ", code, n);
  if (r.transport_errors) std::printf("conn-err:%zu", r.transport_errors);
  std::printf("\n");
}

int Run(const Options& o) {
  WorkloadConfig wc;
  wc.objects = o.objects;
  wc.width = o.width;
  wc.height = o.height;
  wc.frames = o.frames;
  wc.views = o.views;
  std::printf("iom-load: encoding %d objects x %d views (%dx%d JPEG)...\n",
              wc.objects, wc.views, wc.width, wc.height);
  const Workload workload(wc);

  Launched launched;
  std::string host = "127.0.0.1";
  int port = 0;
  pid_t pid = o.pid;
  std::string data_dir;
  if (o.url.empty()) {
    data_dir = o.data_dir.empty() ? (std::filesystem::temp_directory_path() /
                                     ("iom-load-" + std::to_string(::getpid())))
                                        .string()
                                  : o.data_dir;
    std::filesystem::remove_all(data_dir);
    std::string error;
    if (!launched.Start(o.iomd, data_dir, o.iomd_args, &error)) {
      std::fprintf(stderr, "iom-load: %s\n", error.c_str());
      return 1;
    }
    port = launched.port();
    pid = launched.pid();
  } else {
    httplib::Client probe(o.url);
    const std::string rest = o.url.substr(o.url.find("://") + 3);
    host = rest.substr(0, rest.rfind(':'));
    port = std::stoi(rest.substr(rest.rfind(':') + 1));
  }
  httplib::Headers auth;
  if (!o.token.empty()) auth.emplace("Authorization", "Bearer " + o.token);

  // Every object is known before the run, so recalls exercise the whole
  // recognition path (shortlist and verification), as in a warm memory.
  {
    httplib::Client c(host, port);
    c.set_tcp_nodelay(true);
    c.set_read_timeout(60, 0);
    for (int k = 0; k < workload.objects(); ++k) {
      auto res = c.Post("/v1/encounters", auth, workload.RegisterBody(k),
                        "application/json");
      if (!res || res->status != 201) {
        std::fprintf(stderr, "iom-load: registering object %d failed: %s\n", k,
                     res ? res->body.c_str() : "no answer");
        return 1;
      }
    }
  }

  const Clock::time_point start = Clock::now();
  const Clock::time_point measure_from =
      start +
      std::chrono::milliseconds(static_cast<int64_t>(o.warmup_s * 1000));
  const Clock::time_point end =
      measure_from +
      std::chrono::milliseconds(static_cast<int64_t>(o.duration_s * 1000));
  std::mutex mu;
  std::vector<Sample> samples;
  std::vector<std::thread> clients;
  for (int i = 0; i < o.clients; ++i) {
    clients.emplace_back([&, i] {
      httplib::Client c(host, port);
      c.set_tcp_nodelay(true);
      c.set_keep_alive(true);
      c.set_read_timeout(60, 0);
      c.set_write_timeout(60, 0);
      std::mt19937 rng(o.seed * 1000u + static_cast<uint32_t>(i));
      std::uniform_real_distribution<double> coin(0, 1);
      const std::string robot = "load-" + std::to_string(i);
      std::vector<Sample> mine;
      for (int n = 0; Clock::now() < end; ++n) {
        const int k =
            static_cast<int>(rng() % static_cast<uint32_t>(workload.objects()));
        const int view = 1 + static_cast<int>(rng() % 3u);
        Sample s;
        s.recall = coin(rng) < o.recall_share;
        const std::string body =
            s.recall ? workload.RecallBody(k, view, robot)
                     : workload.EncounterBody(k, view,
                                              robot + "-" + std::to_string(n) +
                                                  "-" + std::to_string(o.seed),
                                              robot);
        const Clock::time_point t0 = Clock::now();
        auto res = c.Post(s.recall ? "/v1/recall" : "/v1/encounters", auth,
                          body, "application/json");
        const Clock::time_point t1 = Clock::now();
        s.ms = std::chrono::duration<double, std::milli>(t1 - t0).count();
        if (res) {
          s.status = res->status;
          s.retry_after = res->has_header("Retry-After");
        }
        if (t0 >= measure_from && t1 <= end) mine.push_back(s);
        if (res && res->status == 503) {
          // A robot honours Retry-After (capped: this is a benchmark).
          std::this_thread::sleep_for(std::chrono::milliseconds(50));
        }
      }
      std::lock_guard<std::mutex> lock(mu);
      samples.insert(samples.end(), mine.begin(), mine.end());
    });
  }
  // RSS: at the start of the measured window, its peak, and at its end.
  Memory at_start, at_end;
  long peak = 0;
  double cpu_from = -1;
  while (Clock::now() < end) {
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    if (pid <= 0) continue;
    const Memory m = ReadMemory(pid);
    if (at_start.rss_kib == 0 && Clock::now() >= measure_from) {
      at_start = m;
      cpu_from = ReadCpuSeconds(pid);
    }
    if (Clock::now() >= measure_from) peak = std::max(peak, m.rss_kib);
    at_end = m;
  }
  for (std::thread& t : clients) t.join();
  const double seconds = o.duration_s;
  const RouteReport recall = Summarise(samples, true, seconds);
  const RouteReport encounter = Summarise(samples, false, seconds);
  const Drain drain = WaitForJobs(host, port, auth, o.drain_timeout_s);
  // The daemon's CPU over the window and the drain: per request, what the
  // run costs on an idle machine (the clients' late requests, sent in the
  // window's last moments, are a small error on top).
  const double cpu_to = ReadCpuSeconds(pid);
  const double cpu_s = cpu_from >= 0 && cpu_to >= 0 ? cpu_to - cpu_from : -1;
  const size_t answered = recall.ok + encounter.ok;
  const double cpu_ms_per_request =
      cpu_s >= 0 && answered > 0 ? cpu_s * 1000 / static_cast<double>(answered)
                                 : -1;

  int exit_code = 0;
  if (launched.pid() > 0) exit_code = launched.Stop();
  std::printf(
      "\niom-load: %d clients, %.0f s measured after %.0f s warm-up, recall "
      "share "
      "%.2f, %d frames/encounter of ~%zu KiB\n",
      o.clients, o.duration_s, o.warmup_s, o.recall_share, o.frames,
      workload.frame_bytes() / 1024);
  std::printf("%-16s %8s %8s %9s %8s %8s %8s %8s  %s\n", "route", "requests",
              "ok", "ok/s", "p50 ms", "p90 ms", "p99 ms", "max ms", "statuses");
  PrintRoute("POST /v1/recall", recall);
  PrintRoute("POST /v1/encounters", encounter);
  std::printf(
      "daemon RSS: %.1f MiB at start of window, %.1f MiB peak, %.1f MiB at end "
      "(growth %+.1f MiB); VmHWM %.1f MiB\n",
      at_start.rss_kib / 1024.0, peak / 1024.0, at_end.rss_kib / 1024.0,
      (at_end.rss_kib - at_start.rss_kib) / 1024.0, at_end.hwm_kib / 1024.0);
  // Acknowledged encounters over the window plus the time their deferred
  // frames took to be keyed once the clients had stopped.
  const double sustained =
      static_cast<double>(encounter.ok) / (seconds + drain.seconds);
  std::printf(
      "jobs queued at the end of the window: %lld; drained in %.1f s%s; "
      "encounters with their frames keyed: %.1f/s\n",
      static_cast<long long>(drain.queued_at_end), drain.seconds,
      drain.drained ? "" : " (NOT drained: timeout)", sustained);
  std::printf(
      "iomd CPU from the window's start to the drained queue: %.1f s, %.1f "
      "ms per answered request (with its deferred work)\n",
      cpu_s, cpu_ms_per_request);
  const size_t bad = recall.server_errors + encounter.server_errors;
  std::printf(
      "5xx other than 503/507: %zu; 503 without Retry-After: %zu; iomd exit "
      "%d\n",
      bad,
      recall.overloaded_without_retry_after +
          encounter.overloaded_without_retry_after,
      exit_code);
  if (!o.json_path.empty()) {
    json report = {
        {"clients", o.clients},
        {"duration_s", o.duration_s},
        {"warmup_s", o.warmup_s},
        {"recall_share", o.recall_share},
        {"frames_per_encounter", o.frames},
        {"frame_kib", workload.frame_bytes() / 1024.0},
        {"iomd_args", o.iomd_args},
        {"recall", ToJson(recall)},
        {"encounter", ToJson(encounter)},
        {"jobs",
         {{"queued_at_end", drain.queued_at_end},
          {"drain_s", drain.seconds},
          {"drained", drain.drained},
          {"encounters_keyed_per_s", sustained}}},
        {"iomd_cpu",
         {{"seconds", cpu_s}, {"ms_per_answered_request", cpu_ms_per_request}}},
        {"rss_mib",
         {{"start", at_start.rss_kib / 1024.0},
          {"peak", peak / 1024.0},
          {"end", at_end.rss_kib / 1024.0},
          {"growth", (at_end.rss_kib - at_start.rss_kib) / 1024.0},
          {"hwm", at_end.hwm_kib / 1024.0}}},
        {"iomd_exit", exit_code}};
    std::ofstream(o.json_path) << report.dump(2) << "\n";
  }
  if (!data_dir.empty() && !o.keep_data) {
    std::filesystem::remove_all(data_dir);
    std::filesystem::remove(data_dir + ".iomd.log");
  }
  return bad == 0 ? 0 : 3;
}

}  // namespace
}  // namespace iom::load

int main(int argc, char** argv) {
  iom::load::Options o;
  CLI::App app{"iom-load: concurrent robot clients against iomd"};
  app.add_option("--url", o.url, "a running iomd (default: start one)");
  app.add_option("--pid", o.pid, "its pid, for RSS (with --url)");
  app.add_option("--iomd", o.iomd, "the iomd binary to start")
      ->capture_default_str();
  app.add_option("--iomd-arg", o.iomd_args, "extra iomd flag (repeatable)");
  app.add_option("--data-dir", o.data_dir, "data dir of the started iomd");
  app.add_flag("--keep-data", o.keep_data, "keep that data dir");
  app.add_option("--token", o.token, "bearer token");
  app.add_option("--clients", o.clients, "concurrent robots")
      ->capture_default_str();
  app.add_option("--duration", o.duration_s, "measured seconds")
      ->capture_default_str();
  app.add_option("--warmup", o.warmup_s, "seconds before measuring")
      ->capture_default_str();
  app.add_option("--recall-share", o.recall_share, "share of recalls (0..1)")
      ->capture_default_str();
  app.add_option("--frames", o.frames,
                 "images per encounter, first_frame included")
      ->capture_default_str();
  app.add_option("--width", o.width, "frame width")->capture_default_str();
  app.add_option("--height", o.height, "frame height")->capture_default_str();
  app.add_option("--objects", o.objects, "distinct objects")
      ->capture_default_str();
  app.add_option("--views", o.views,
                 "distinct frames per object (encounters cycle through them)")
      ->capture_default_str();
  app.add_option("--drain-timeout", o.drain_timeout_s,
                 "seconds to wait for the job queue after the window")
      ->capture_default_str();
  app.add_option("--seed", o.seed, "client RNG seed")->capture_default_str();
  app.add_option("--json", o.json_path, "write the report as JSON");
  CLI11_PARSE(app, argc, argv);
  if (o.frames < 1 || o.clients < 1 || o.duration_s <= 0 || o.views < 1) {
    std::fprintf(
        stderr,
        "iom-load: --frames, --clients and --duration must be positive\n");
    return 2;
  }
  return iom::load::Run(o);
}
