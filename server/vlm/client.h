// VlmClient: asks an OpenAI-compatible vision-language model a
// ChoiceRequest and returns a validated Choice, with the policy that keeps a
// slow or dead VLM from blocking its callers: per-call deadlines, a
// concurrency limit, retries with jittered exponential backoff (honouring
// Retry-After, capped), and a circuit breaker.
//
// Deadlines are absolute times on the injected Clock (Unix ms). At entry a
// call converts its deadline into a monotonic one, so queueing for a slot,
// every attempt and every backoff sleep end by it: a call returns
// kDeadlineExceeded rather than block past its deadline. The breaker's open
// period is measured on the injected Clock, so tests can advance it.
//
// Errors: kDeadlineExceeded (deadline reached, waiting or in flight),
// kUnavailable (connection failure, 5xx, stall, truncated/oversized body,
// garbage answer, circuit open), kResourceExhausted (429 after retries),
// kUnauthenticated / kPermissionDenied (401/403), kNotFound (404: wrong
// base_url or model), kInvalidArgument (400, or an unusable request).
//
// Ownership: owns the Transport; the Clock is borrowed and must outlive the
// client. Thread-safety: Choose(), ListModels() and Stats() may be called
// concurrently from any number of threads.
#ifndef IOM_SERVER_VLM_CLIENT_H_
#define IOM_SERVER_VLM_CLIENT_H_

#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <random>
#include <string>
#include <vector>

#include "proto/clock.h"
#include "proto/status.h"
#include "server/vlm/choice.h"
#include "server/vlm/circuit_breaker.h"
#include "server/vlm/concurrency_limiter.h"
#include "server/vlm/stats.h"
#include "server/vlm/transport.h"
#include "server/vlm/vlm_config.h"

namespace iom::vlm {

class VlmClient {
 public:
  // Sleeps for a backoff delay. Injectable so tests can observe the delays
  // the policy chose; the default really sleeps.
  using SleepFn = std::function<void(std::chrono::milliseconds)>;

  // kInvalidArgument if the config does not validate.
  static StatusOr<std::unique_ptr<VlmClient>> Create(
      VlmConfig config, std::unique_ptr<Transport> transport,
      const Clock& clock, SleepFn sleep = nullptr);
  // The production client: libcurl transport, the given (or system) clock.
  static StatusOr<std::unique_ptr<VlmClient>> CreateWithCurl(
      VlmConfig config, const Clock& clock = SystemClock::Get());

  VlmClient(const VlmClient&) = delete;
  VlmClient& operator=(const VlmClient&) = delete;

  // Asks the model; returns by `deadline_ms` (injected clock, Unix ms).
  StatusOr<Choice> Choose(const ChoiceRequest& request, int64_t deadline_ms);

  // GET {base_url}/models, one attempt, outside the breaker: a readiness
  // probe that the endpoint and key work. Returns the model ids.
  StatusOr<std::vector<std::string>> ListModels(int64_t deadline_ms);

  ClientStats Stats() const;
  const VlmConfig& config() const { return config_; }

 private:
  using SteadyTime = std::chrono::steady_clock::time_point;
  struct Attempt;

  VlmClient(VlmConfig config, std::unique_ptr<Transport> transport,
            const Clock& clock, SleepFn sleep);

  SteadyTime ToSteadyDeadline(int64_t deadline_ms) const;
  HttpRequest BaseRequest(HttpRequest::Method method, std::string path) const;
  // OK if attempt number `attempt` may go out now (deadline left, breaker
  // allows it); sets *remaining_ms.
  Status MayAttempt(int attempt, const Status& last, SteadyTime deadline,
                    int64_t* remaining_ms);
  Attempt RunAttempt(HttpRequest& http, const ChoiceRequest& request,
                     int64_t remaining_ms);
  StatusOr<Choice> RunAttempts(HttpRequest& http, const ChoiceRequest& request,
                               SteadyTime deadline);
  int64_t NextDelayMs(int retry, const Attempt& failed);
  void CountFailure(FailureKind kind);

  const VlmConfig config_;
  const std::unique_ptr<Transport> transport_;
  const Clock& clock_;
  const SleepFn sleep_;
  CircuitBreaker breaker_;
  ConcurrencyLimiter limiter_;

  std::mutex rng_mu_;
  std::mt19937_64 rng_;  // guarded by rng_mu_

  std::atomic<uint64_t> calls_{0};
  std::atomic<uint64_t> successes_{0};
  std::atomic<uint64_t> attempts_{0};
  std::atomic<uint64_t> retries_{0};
  std::array<std::atomic<uint64_t>, kFailureKindCount> failures_{};
};

}  // namespace iom::vlm

#endif  // IOM_SERVER_VLM_CLIENT_H_
