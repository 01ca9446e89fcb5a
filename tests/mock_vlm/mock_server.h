// MockServer: the mock VLM's HTTP server (cpp-httplib on loopback).
//
// Routes:
//   POST /v1/chat/completions, /chat/completions  answer an IOM prompt
//   GET  /v1/models, /models                      the one model it serves
//   GET/POST /_mock/config                        read / change switches
//   GET  /_mock/stats                             request and fault counters
//   POST /_mock/reset                             start-up switches, zero stats
//   GET  /_mock/last_request                      last chat request body
// The /_mock routes need no API key and are never faulted.
//
// Fault decisions come from one seeded RNG, drawn in a fixed order per chat
// request, so a run is reproducible for a given seed and request sequence.
//
// Thread-safety: handlers run on httplib's worker threads; configuration,
// counters and the RNG are guarded by one mutex. Stop() may be called from
// any thread.
#ifndef IOM_TESTS_MOCK_VLM_MOCK_SERVER_H_
#define IOM_TESTS_MOCK_VLM_MOCK_SERVER_H_

#include <httplib.h>

#include <atomic>
#include <cstdint>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <random>
#include <string>

#include "tests/mock_vlm/mock_answer.h"
#include "tests/mock_vlm/mock_config.h"

namespace iom::mock {

class MockServer {
 public:
  explicit MockServer(MockConfig config);

  // Binds `host:port` (0: any free port). Returns the port, or -1.
  int Bind(const std::string& host, int port);
  // Serves until Stop(). False if the server could not run.
  bool Run();
  void Stop();

 private:
  struct Faults {
    bool error = false;
    bool malformed = false;
    bool truncate = false;
    bool oversize = false;
    bool wrong = false;
    int64_t malformed_kind = 0;
  };

  void AddRoutes();
  void HandleChat(const httplib::Request& req, httplib::Response& res);
  // Authenticates, parses and reads the prompt; sends the error otherwise.
  bool Admit(const httplib::Request& req, httplib::Response& res,
             const MockConfig& config, nlohmann::json* body,
             MockAnswer* answer);
  // Sends the answer, or the fault the switches draw for this request.
  void Respond(httplib::Response& res, const nlohmann::json& body,
               const MockAnswer& answer, const MockConfig& config);
  void HandleModels(const httplib::Request& req, httplib::Response& res);
  void HandleConfig(const httplib::Request& req, httplib::Response& res);
  void HandleStats(httplib::Response& res);
  void HandleReset(httplib::Response& res);

  MockConfig Snapshot();
  Faults DrawFaults(const MockConfig& config);
  void Count(const std::string& counter, int64_t delta = 1);
  bool Authorized(const httplib::Request& req, const MockConfig& config);
  // Sleeps in small steps; false if the server is stopping.
  bool SleepMs(int64_t ms);
  void SendBody(httplib::Response& res, std::string body,
                const MockConfig& config, bool truncate);
  void SendGarbage(httplib::Response& res, int64_t kind,
                   const nlohmann::json& request, int num_candidates,
                   const MockConfig& config);
  std::string Envelope(const nlohmann::json& request, const MockConfig& config,
                       const std::string& content);

  httplib::Server server_;
  std::atomic<bool> stopping_{false};
  const MockConfig initial_;

  std::mutex mu_;
  MockConfig config_;                        // guarded by mu_
  std::mt19937_64 rng_;                      // guarded by mu_
  std::map<std::string, int64_t> counters_;  // guarded by mu_
  int64_t in_flight_ = 0;                    // guarded by mu_
  std::string last_request_;                 // guarded by mu_
};

}  // namespace iom::mock

#endif  // IOM_TESTS_MOCK_VLM_MOCK_SERVER_H_
