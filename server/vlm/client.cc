#include "server/vlm/client.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <nlohmann/json.hpp>
#include <optional>
#include <thread>
#include <utility>

#include "server/vlm/curl_transport.h"
#include "server/vlm/retry_policy.h"
#include "server/vlm/wire.h"

namespace iom::vlm {
namespace {

Status DeadlineExceeded(std::string message) {
  return Status(StatusCode::kDeadlineExceeded, std::move(message));
}

std::string TrimSlash(std::string url) {
  while (!url.empty() && url.back() == '/') url.pop_back();
  return url;
}

}  // namespace

struct VlmClient::Attempt {
  std::optional<Choice> choice;
  Status status;
  FailureKind kind = FailureKind::kGarbage;
  bool retryable = false;
  std::optional<int64_t> retry_after_ms;
};

namespace {

using AttemptFields = std::pair<Status, FailureKind>;

// Maps a non-2xx response; the caller adds retryability and Retry-After.
AttemptFields FromHttpStatus(int status, std::string_view body) {
  const std::string msg =
      "vlm: HTTP " + std::to_string(status) + ": " + DescribeErrorBody(body);
  if (status == 429) {
    return {Status(StatusCode::kResourceExhausted, msg), FailureKind::kHttp429};
  }
  if (status >= 500) return {Unavailable(msg), FailureKind::kHttp5xx};
  switch (status) {
    case 400:
    case 422:
      return {InvalidArgument(msg), FailureKind::kHttp4xx};
    case 401:
      return {Status(StatusCode::kUnauthenticated, msg), FailureKind::kHttp4xx};
    case 403:
      return {Status(StatusCode::kPermissionDenied, msg),
              FailureKind::kHttp4xx};
    case 404:
      return {NotFound(msg), FailureKind::kHttp4xx};
    case 408:
      return {Unavailable(msg), FailureKind::kHttp4xx};
    case 413:
      return {Status(StatusCode::kPayloadTooLarge, msg), FailureKind::kHttp4xx};
    default:
      return {FailedPrecondition(msg), FailureKind::kHttp4xx};
  }
}

AttemptFields FromTransportError(const HttpResult& r, const HttpRequest& req) {
  const std::string& m = r.error_message;
  switch (r.error) {
    case TransportError::kConnect:
      return {Unavailable("vlm: cannot connect: " + m), FailureKind::kConnect};
    case TransportError::kTimeout:
      return {DeadlineExceeded("vlm: no answer within " +
                               std::to_string(req.timeout_ms) + " ms"),
              FailureKind::kTimeout};
    case TransportError::kStalled:
      return {Unavailable("vlm: transfer stalled: " + m),
              FailureKind::kStalled};
    case TransportError::kTruncated:
      return {Unavailable("vlm: response cut off: " + m),
              FailureKind::kTruncated};
    case TransportError::kTooLarge:
      return {Unavailable("vlm: response larger than " +
                          std::to_string(req.max_response_bytes) + " bytes"),
              FailureKind::kOversize};
    case TransportError::kOther:
    case TransportError::kNone:
      break;
  }
  return {Unavailable("vlm: transport error: " + m), FailureKind::kConnect};
}

}  // namespace

VlmClient::VlmClient(VlmConfig config, std::unique_ptr<Transport> transport,
                     const Clock& clock, SleepFn sleep)
    : config_(std::move(config)),
      transport_(std::move(transport)),
      clock_(clock),
      sleep_(sleep ? std::move(sleep)
                   : SleepFn([](std::chrono::milliseconds d) {
                       std::this_thread::sleep_for(d);
                     })),
      breaker_(config_.breaker_failure_threshold, config_.breaker_open_ms,
               clock),
      limiter_(config_.max_concurrency),
      rng_(config_.seed) {}

StatusOr<std::unique_ptr<VlmClient>> VlmClient::Create(
    VlmConfig config, std::unique_ptr<Transport> transport, const Clock& clock,
    SleepFn sleep) {
  IOM_RETURN_IF_ERROR(config.Validate());
  if (transport == nullptr) return InvalidArgument("vlm: no transport");
  spdlog::info("vlm: client {}", config.ToString());
  return std::unique_ptr<VlmClient>(new VlmClient(
      std::move(config), std::move(transport), clock, std::move(sleep)));
}

StatusOr<std::unique_ptr<VlmClient>> VlmClient::CreateWithCurl(
    VlmConfig config, const Clock& clock) {
  const int handles = config.max_concurrency;
  return Create(std::move(config), std::make_unique<CurlTransport>(handles),
                clock);
}

VlmClient::SteadyTime VlmClient::ToSteadyDeadline(int64_t deadline_ms) const {
  // Clamped so that a "no deadline" INT64_MAX cannot overflow the clock.
  constexpr int64_t kMaxMs = int64_t{7} * 24 * 3600 * 1000;
  const int64_t remaining =
      std::clamp<int64_t>(deadline_ms - clock_.NowMs(), -1, kMaxMs);
  return std::chrono::steady_clock::now() +
         std::chrono::milliseconds(remaining);
}

HttpRequest VlmClient::BaseRequest(HttpRequest::Method method,
                                   std::string path) const {
  HttpRequest http;
  http.method = method;
  http.url = TrimSlash(config_.base_url) + path;
  if (method == HttpRequest::Method::kPost) {
    http.headers.push_back("Content-Type: application/json");
  }
  if (!config_.api_key.empty()) {
    http.headers.push_back("Authorization: Bearer " + config_.api_key);
  }
  http.connect_timeout_ms = config_.connect_timeout_ms;
  http.low_speed_limit_bytes = config_.low_speed_limit_bytes;
  http.low_speed_time_s = config_.low_speed_time_s;
  http.max_response_bytes = config_.max_response_bytes;
  http.proxy = config_.proxy;
  http.ca_file = config_.ca_file;
  return http;
}

void VlmClient::CountFailure(FailureKind kind) {
  failures_[static_cast<size_t>(kind)].fetch_add(1, std::memory_order_relaxed);
}

StatusOr<Choice> VlmClient::Choose(const ChoiceRequest& request,
                                   int64_t deadline_ms) {
  calls_.fetch_add(1, std::memory_order_relaxed);
  const SteadyTime deadline = ToSteadyDeadline(deadline_ms);
  IOM_ASSIGN_OR_RETURN(std::string body, BuildRequestBody(request, config_));
  if (std::chrono::steady_clock::now() >= deadline) {
    return DeadlineExceeded("vlm: deadline passed before the call");
  }
  ConcurrencyLimiter::Permit permit(limiter_, deadline);
  if (!permit.held()) {
    CountFailure(FailureKind::kQueueTimeout);
    return DeadlineExceeded("vlm: deadline passed waiting for one of " +
                            std::to_string(config_.max_concurrency) +
                            " concurrent slots");
  }
  HttpRequest http =
      BaseRequest(HttpRequest::Method::kPost, "/chat/completions");
  http.body = std::move(body);
  StatusOr<Choice> result = RunAttempts(http, request, deadline);
  if (result.ok()) {
    successes_.fetch_add(1, std::memory_order_relaxed);
    return result;
  }
  const Status status = result.status().WithContext(request.schema_name);
  spdlog::debug("vlm: call failed: {}", status.ToString());
  return status;
}

Status VlmClient::MayAttempt(int attempt, const Status& last,
                             SteadyTime deadline, int64_t* remaining_ms) {
  *remaining_ms = std::chrono::duration_cast<std::chrono::milliseconds>(
                      deadline - std::chrono::steady_clock::now())
                      .count();
  if (*remaining_ms <= 0) {
    return attempt == 0 ? DeadlineExceeded("vlm: deadline passed")
                        : DeadlineExceeded("vlm: deadline passed after: " +
                                           last.message());
  }
  if (breaker_.Allow()) return Status::Ok();
  CountFailure(FailureKind::kBreakerOpen);
  if (attempt > 0) return last;  // the breaker opened during this call
  if (breaker_.state() == BreakerState::kHalfOpen) {
    return Unavailable("vlm: circuit half-open, its trial is in flight");
  }
  return Unavailable("vlm: circuit open for another " +
                     std::to_string(breaker_.RemainingOpenMs()) + " ms");
}

StatusOr<Choice> VlmClient::RunAttempts(HttpRequest& http,
                                        const ChoiceRequest& request,
                                        SteadyTime deadline) {
  Status last;
  for (int attempt = 0; attempt <= config_.max_retries; ++attempt) {
    int64_t remaining = 0;
    IOM_RETURN_IF_ERROR(MayAttempt(attempt, last, deadline, &remaining));
    if (attempt > 0) retries_.fetch_add(1, std::memory_order_relaxed);
    Attempt a = RunAttempt(http, request, remaining);
    if (a.choice.has_value()) {
      breaker_.RecordSuccess();
      return *a.choice;
    }
    breaker_.RecordFailure();
    CountFailure(a.kind);
    last = a.status;
    if (!a.retryable || attempt == config_.max_retries) break;
    const int64_t delay = NextDelayMs(attempt, a);
    const auto wake =
        std::chrono::steady_clock::now() + std::chrono::milliseconds(delay);
    // Sleeping into the deadline would only turn a known error into a
    // timeout.
    if (wake >= deadline) return last.WithContext("no time left to retry");
    sleep_(std::chrono::milliseconds(delay));
  }
  return last;
}

VlmClient::Attempt VlmClient::RunAttempt(HttpRequest& http,
                                         const ChoiceRequest& request,
                                         int64_t remaining_ms) {
  // The attempt ends at the call's deadline if that comes first; a timeout
  // then means there is no time for another attempt.
  const bool deadline_bound = remaining_ms <= config_.request_timeout_ms;
  http.timeout_ms = std::min(remaining_ms, config_.request_timeout_ms);
  attempts_.fetch_add(1, std::memory_order_relaxed);
  const HttpResult r = transport_->Send(http);

  Attempt a;
  if (r.error == TransportError::kNone && r.status >= 200 && r.status < 300) {
    StatusOr<Choice> choice = ParseCompletion(r.body, request);
    if (choice.ok()) {
      a.choice = *choice;
      return a;
    }
    a.status = choice.status();
    a.kind = FailureKind::kGarbage;
    return a;
  }
  auto [status, kind] = r.error != TransportError::kNone
                            ? FromTransportError(r, http)
                            : FromHttpStatus(r.status, r.body);
  a.status = std::move(status);
  a.kind = kind;
  a.retryable = IsRetryableKind(kind) || r.status == 408;
  if (kind == FailureKind::kTimeout && deadline_bound) a.retryable = false;
  if (r.status == 501 || r.status == 505) a.retryable = false;
  a.retry_after_ms =
      ParseRetryAfterMs(r.retry_after, r.retry_after_ms, clock_.NowMs());
  spdlog::debug("vlm: {} attempt failed: {}", request.schema_name,
                a.status.ToString());
  return a;
}

int64_t VlmClient::NextDelayMs(int retry, const Attempt& failed) {
  double jitter;
  {
    std::lock_guard<std::mutex> lock(rng_mu_);
    jitter = std::uniform_real_distribution<double>(0.0, 1.0)(rng_);
  }
  int64_t delay = BackoffDelayMs(retry, config_.backoff_initial_ms,
                                 config_.backoff_max_ms, jitter);
  if (failed.retry_after_ms.has_value()) {
    delay = std::max(
        delay, std::min(*failed.retry_after_ms, config_.retry_after_cap_ms));
  }
  return delay;
}

StatusOr<std::vector<std::string>> VlmClient::ListModels(int64_t deadline_ms) {
  const int64_t remaining = deadline_ms - clock_.NowMs();
  if (remaining <= 0) return DeadlineExceeded("vlm: deadline passed");
  HttpRequest http = BaseRequest(HttpRequest::Method::kGet, "/models");
  http.timeout_ms = std::min(remaining, config_.request_timeout_ms);
  const HttpResult r = transport_->Send(http);
  if (r.error != TransportError::kNone) {
    return FromTransportError(r, http).first.WithContext("models");
  }
  if (r.status < 200 || r.status >= 300) {
    return FromHttpStatus(r.status, r.body).first.WithContext("models");
  }
  const auto body = nlohmann::json::parse(r.body, nullptr, false);
  const auto data = body.is_object() ? body.find("data") : body.end();
  if (!body.is_object() || data == body.end() || !data->is_array()) {
    return Unavailable("vlm: models: response has no data array");
  }
  std::vector<std::string> ids;
  for (const auto& model : *data) {
    if (model.is_object() && model.contains("id") && model["id"].is_string()) {
      ids.push_back(model["id"].get<std::string>());
    }
  }
  return ids;
}

ClientStats VlmClient::Stats() const {
  ClientStats s;
  s.calls = calls_.load(std::memory_order_relaxed);
  s.successes = successes_.load(std::memory_order_relaxed);
  s.attempts = attempts_.load(std::memory_order_relaxed);
  s.retries = retries_.load(std::memory_order_relaxed);
  for (size_t i = 0; i < kFailureKindCount; ++i) {
    s.failures[i] = failures_[i].load(std::memory_order_relaxed);
  }
  s.breaker_state = breaker_.state();
  s.breaker_opened = breaker_.times_opened();
  s.in_flight = limiter_.in_flight();
  s.waiting = limiter_.waiting();
  return s;
}

}  // namespace iom::vlm
