#include "tests/mock_vlm/mock_server.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <memory>
#include <thread>

#include "tests/mock_vlm/mock_answer.h"

namespace iom::mock {
namespace {

using nlohmann::json;

constexpr size_t kChunk = 64 * 1024;

void SendJson(httplib::Response& res, int status, const json& body) {
  res.status = status;
  res.set_content(body.dump(), "application/json");
}

void SendError(httplib::Response& res, int status, const std::string& message,
               int retry_after_s) {
  if (retry_after_s >= 0)
    res.set_header("Retry-After", std::to_string(retry_after_s));
  SendJson(
      res, status,
      {{"error",
        {{"message", message}, {"type", "mock_error"}, {"code", status}}}});
}

}  // namespace

MockServer::MockServer(MockConfig config)
    : initial_(config), config_(config), rng_(config.seed) {
  server_.set_tcp_nodelay(true);
  server_.set_keep_alive_max_count(100000);
  server_.set_payload_max_length(size_t{64} << 20);
  server_.set_read_timeout(30, 0);
  server_.set_write_timeout(30, 0);
  server_.new_task_queue = [] { return new httplib::ThreadPool(16); };
  server_.set_exception_handler(
      [](const httplib::Request&, httplib::Response& res, std::exception_ptr) {
        SendError(res, 500, "mock: internal error", -1);
      });
  AddRoutes();
}

void MockServer::AddRoutes() {
  auto chat = [this](const httplib::Request& q, httplib::Response& s) {
    HandleChat(q, s);
  };
  auto models = [this](const httplib::Request& q, httplib::Response& s) {
    HandleModels(q, s);
  };
  server_.Post("/v1/chat/completions", chat);
  server_.Post("/chat/completions", chat);
  server_.Get("/v1/models", models);
  server_.Get("/models", models);
  auto config = [this](const httplib::Request& q, httplib::Response& s) {
    HandleConfig(q, s);
  };
  server_.Get("/_mock/config", config);
  server_.Post("/_mock/config", config);
  server_.Get("/_mock/stats", [this](const httplib::Request&,
                                     httplib::Response& s) { HandleStats(s); });
  server_.Post("/_mock/reset",
               [this](const httplib::Request&, httplib::Response& s) {
                 HandleReset(s);
               });
  server_.Get("/_mock/last_request",
              [this](const httplib::Request&, httplib::Response& s) {
                std::lock_guard<std::mutex> lock(mu_);
                if (last_request_.empty())
                  return SendError(s, 404, "no chat request yet", -1);
                s.set_content(last_request_, "application/json");
              });
}

int MockServer::Bind(const std::string& host, int port) {
  if (port == 0) return server_.bind_to_any_port(host);
  return server_.bind_to_port(host, port) ? port : -1;
}

bool MockServer::Run() { return server_.listen_after_bind(); }

void MockServer::Stop() {
  stopping_ = true;
  server_.stop();
}

MockConfig MockServer::Snapshot() {
  std::lock_guard<std::mutex> lock(mu_);
  return config_;
}

void MockServer::Count(const std::string& counter, int64_t delta) {
  std::lock_guard<std::mutex> lock(mu_);
  counters_[counter] += delta;
}

MockServer::Faults MockServer::DrawFaults(const MockConfig& c) {
  std::lock_guard<std::mutex> lock(mu_);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  // Always five draws, so one switch does not shift the others' sequence.
  const double e = u(rng_), m = u(rng_), t = u(rng_), o = u(rng_), w = u(rng_);
  Faults f;
  if (config_.fail_next > 0) {
    --config_.fail_next;
    f.error = true;
  } else {
    f.error = e < c.error_rate;
  }
  f.malformed = m < c.malformed_rate;
  f.truncate = t < c.truncate_rate;
  f.oversize = o < c.oversize_rate;
  f.wrong = w < c.wrong_rate;
  if (f.malformed) f.malformed_kind = counters_["malformed"];
  return f;
}

bool MockServer::Authorized(const httplib::Request& req, const MockConfig& c) {
  if (c.api_key.empty()) return true;
  return req.get_header_value("Authorization") == "Bearer " + c.api_key;
}

bool MockServer::SleepMs(int64_t ms) {
  const auto end =
      std::chrono::steady_clock::now() + std::chrono::milliseconds(ms);
  while (std::chrono::steady_clock::now() < end) {
    if (stopping_) return false;
    const auto left = end - std::chrono::steady_clock::now();
    std::this_thread::sleep_for(std::min<std::chrono::steady_clock::duration>(
        left, std::chrono::milliseconds(5)));
  }
  return !stopping_;
}

void MockServer::HandleChat(const httplib::Request& req,
                            httplib::Response& res) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    ++counters_["chat_requests"];
    counters_["max_in_flight"] =
        std::max(counters_["max_in_flight"], ++in_flight_);
  }
  struct Leave {
    MockServer* s;
    ~Leave() {
      std::lock_guard<std::mutex> lock(s->mu_);
      --s->in_flight_;
    }
  } leave{this};

  const MockConfig cfg = Snapshot();
  json body;
  MockAnswer answer;
  if (!Admit(req, res, cfg, &body, &answer)) return;
  if (!SleepMs(cfg.latency_ms)) {
    return SendError(res, 503, "mock: stopping", -1);
  }
  Respond(res, body, answer, cfg);
}

bool MockServer::Admit(const httplib::Request& req, httplib::Response& res,
                       const MockConfig& cfg, json* body, MockAnswer* answer) {
  if (!Authorized(req, cfg)) {
    Count("unauthorized");
    SendError(res, 401, "mock: invalid or missing API key", -1);
    return false;
  }
  *body = json::parse(req.body, nullptr, false);
  if (!body->is_object()) {
    Count("bad_requests");
    SendError(res, 400, "mock: request body is not a JSON object", -1);
    return false;
  }
  {
    std::lock_guard<std::mutex> lock(mu_);
    last_request_ = req.body;
  }
  *answer = Decide(*body, cfg.match_threshold);
  if (!answer->error.empty()) {
    Count("bad_requests");
    SendError(res, 400, "mock: " + answer->error, -1);
    return false;
  }
  Count(answer->kind == PromptKind::kDistill ? "distill_requests"
                                             : "recall_requests");
  return true;
}

void MockServer::Respond(httplib::Response& res, const json& body,
                         const MockAnswer& answer, const MockConfig& cfg) {
  const Faults f = DrawFaults(cfg);
  if (f.error) {
    Count("injected_errors");
    return SendError(res, cfg.http_status, "mock: injected error",
                     cfg.retry_after_s);
  }
  if (f.malformed) {
    Count("malformed");
    return SendGarbage(res, f.malformed_kind, body, answer.num_candidates, cfg);
  }
  std::optional<int> index = answer.index;
  if (f.wrong) {
    Count("wrong");
    index = WrongAnswer(answer);
  }
  std::string envelope =
      Envelope(body, cfg, ShapeContent(body, answer, index, cfg.fence));
  if (f.oversize) {
    Count("oversized");
    // Trailing whitespace keeps it valid JSON: only a size cap rejects it.
    envelope.append(
        std::max(cfg.oversize_bytes, envelope.size()) - envelope.size(), ' ');
  }
  if (f.truncate) Count("truncated");
  Count("answered");
  SendBody(res, std::move(envelope), cfg, f.truncate);
}

std::string MockServer::Envelope(const json& request, const MockConfig& cfg,
                                 const std::string& content) {
  const auto it = request.find("model");
  const std::string model = it != request.end() && it->is_string()
                                ? it->get<std::string>()
                                : cfg.model;
  const int64_t n = [this] {
    std::lock_guard<std::mutex> lock(mu_);
    return ++counters_["completions"];
  }();
  const auto now = std::chrono::system_clock::now().time_since_epoch();
  const json envelope = {
      {"id", "chatcmpl-mock-" + std::to_string(n)},
      {"object", "chat.completion"},
      {"created",
       std::chrono::duration_cast<std::chrono::seconds>(now).count()},
      {"model", model},
      {"choices",
       {{{"index", 0},
         {"message", {{"role", "assistant"}, {"content", content}}},
         {"finish_reason", "stop"}}}},
      {"usage",
       {{"prompt_tokens", 100},
        {"completion_tokens", 8},
        {"total_tokens", 108}}}};
  return envelope.dump();
}

void MockServer::SendBody(httplib::Response& res, std::string body,
                          const MockConfig& cfg, bool truncate) {
  res.status = 200;
  if (!truncate && cfg.trickle_ms <= 0 && body.size() <= kChunk) {
    res.set_content(body, "application/json");
    return;
  }
  auto shared = std::make_shared<const std::string>(std::move(body));
  // Content-Length announces the whole body; a truncated one stops halfway
  // and returns false, which makes httplib drop the connection.
  const size_t stop_at = truncate ? shared->size() / 2 : shared->size();
  const int64_t trickle = cfg.trickle_ms;
  res.set_content_provider(shared->size(), "application/json",
                           [this, shared, stop_at, trickle](
                               size_t offset, size_t, httplib::DataSink& sink) {
                             if (offset >= stop_at || stopping_) return false;
                             size_t n = std::min(kChunk, stop_at - offset);
                             if (trickle > 0) {
                               if (!SleepMs(trickle)) return false;
                               n = 1;
                             }
                             return sink.write(shared->data() + offset, n);
                           });
}

void MockServer::SendGarbage(httplib::Response& res, int64_t kind,
                             const json& request, int num_candidates,
                             const MockConfig& cfg) {
  switch (kind % 6) {
    case 0:
      res.status = 200;
      res.set_content("<html><body><h1>502 Bad Gateway</h1></body></html>",
                      "text/html");
      return;
    case 1:
      return SendBody(res,
                      Envelope(request, cfg,
                               "I think the robot should use the second one."),
                      cfg, false);
    case 2:
      return SendBody(
          res,
          Envelope(request, cfg, json{{"choice", num_candidates + 7}}.dump()),
          cfg, false);
    case 3:
      return SendBody(res, R"({"object":"chat.completion","choices":[]})", cfg,
                      false);
    case 4:
      return SendBody(res,
                      Envelope(request, cfg, "```json\n{\"choice\": \n```"),
                      cfg, false);
    default: {
      // Complete at the HTTP level, but the JSON stops mid-way.
      const std::string whole = Envelope(request, cfg, "{\"choice\": 0}");
      return SendBody(res, whole.substr(0, whole.size() / 2), cfg, false);
    }
  }
}

void MockServer::HandleModels(const httplib::Request& req,
                              httplib::Response& res) {
  const MockConfig cfg = Snapshot();
  Count("models_requests");
  if (!Authorized(req, cfg)) {
    Count("unauthorized");
    return SendError(res, 401, "mock: invalid or missing API key", -1);
  }
  SendJson(res, 200,
           {{"object", "list"},
            {"data",
             {{{"id", cfg.model}, {"object", "model"}, {"owned_by", "iom"}}}}});
}

void MockServer::HandleConfig(const httplib::Request& req,
                              httplib::Response& res) {
  std::lock_guard<std::mutex> lock(mu_);
  if (req.method == "POST") {
    const json patch = json::parse(req.body, nullptr, false);
    const uint64_t old_seed = config_.seed;
    const std::string error = ApplyConfigJson(patch, &config_);
    if (!error.empty()) return SendError(res, 400, "mock: " + error, -1);
    if (patch.contains("seed") || config_.seed != old_seed)
      rng_.seed(config_.seed);
    spdlog::info("mock-vlm: config {}", ConfigToJson(config_).dump());
  }
  SendJson(res, 200, ConfigToJson(config_));
}

void MockServer::HandleStats(httplib::Response& res) {
  std::lock_guard<std::mutex> lock(mu_);
  json stats = json::object();
  for (const char* key :
       {"chat_requests", "distill_requests", "recall_requests",
        "models_requests", "answered", "injected_errors", "malformed",
        "truncated", "oversized", "wrong", "unauthorized", "bad_requests",
        "max_in_flight"}) {
    const auto it = counters_.find(key);
    stats[key] = it == counters_.end() ? 0 : it->second;
  }
  stats["in_flight"] = in_flight_;
  SendJson(res, 200, stats);
}

void MockServer::HandleReset(httplib::Response& res) {
  std::lock_guard<std::mutex> lock(mu_);
  config_ = initial_;
  rng_.seed(config_.seed);
  counters_.clear();
  last_request_.clear();
  SendJson(res, 200, ConfigToJson(config_));
}

}  // namespace iom::mock
