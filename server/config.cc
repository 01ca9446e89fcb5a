#include "server/config.h"

#include <CLI/CLI.hpp>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <sstream>
#include <vector>

#include "server/http/auth.h"
#include "server/http/server_options.h"
#include "server/jobs/job_runner.h"
#include "server/memory/memory_config.h"
#include "server/recog/recognizer.h"
#include "server/store/open_store.h"
#include "server/vlm/vlm_config.h"

namespace iom::daemon {
namespace {

void AddOptions(CLI::App& app, DaemonConfig& c) {
  app.add_option("--listen", c.listen, "HOST:PORT to serve on")
      ->envname("IOM_LISTEN")
      ->capture_default_str();
  app.add_option("--data-dir", c.data_dir,
                 "local files: the default SQLite store, the saved index")
      ->envname("IOM_DATA_DIR")
      ->capture_default_str();
  app.add_option("--database-url", c.database_url,
                 "the store: sqlite:DIR or postgresql://... "
                 "(default sqlite:<data-dir>)")
      ->envname("IOM_DATABASE_URL");
  app.add_option("--tokens-file", c.tokens_file,
                 "bearer tokens: lines 'name scope sha256:<hex>'")
      ->envname("IOM_TOKENS_FILE");
  app.add_option("--allow-unauthenticated-remote",
                 c.allow_unauthenticated_remote,
                 "serve a non-loopback address without tokens")
      ->envname("IOM_ALLOW_UNAUTHENTICATED_REMOTE");
  app.add_option("--tasks-dir", c.tasks_dir, "extra task files (*.json)")
      ->envname("IOM_TASKS_DIR");
  // spdlog reads an unknown name as "off", which would hide why a start
  // failed.
  app.add_option("--log-level", c.log_level, "trace|debug|info|warn|error")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error"}))
      ->envname("IOM_LOG_LEVEL")
      ->capture_default_str();
  app.add_option("--synchronous-full", c.synchronous_full,
                 "fsync every commit (false: survive crashes, not power loss)")
      ->envname("IOM_SYNCHRONOUS_FULL")
      ->capture_default_str();
  app.add_option("--worker-threads", c.worker_threads, "connection threads")
      ->envname("IOM_WORKER_THREADS")
      ->capture_default_str();
  app.add_option("--max-connections", c.max_connections,
                 "open connections before a canned 503")
      ->envname("IOM_MAX_CONNECTIONS")
      ->capture_default_str();
  app.add_option("--max-connections-per-address", c.max_connections_per_address,
                 "open connections per client address (0: no cap)")
      ->envname("IOM_MAX_CONNECTIONS_PER_ADDRESS")
      ->capture_default_str();
  app.add_option("--max-pending-heads-per-address",
                 c.max_pending_heads_per_address,
                 "connections per address still sending a head (0: no cap)")
      ->envname("IOM_MAX_PENDING_HEADS_PER_ADDRESS")
      ->capture_default_str();
  app.add_option("--trusted-proxies", c.trusted_proxies,
                 "comma-separated proxy addresses whose X-Forwarded-For "
                 "is believed")
      ->envname("IOM_TRUSTED_PROXIES");
  app.add_option("--max-inflight", c.max_inflight,
                 "concurrent heavy requests (0: 2x cores)")
      ->envname("IOM_MAX_INFLIGHT")
      ->capture_default_str();
  app.add_option("--max-queued", c.max_queued,
                 "heavy requests waiting before 503 + Retry-After")
      ->envname("IOM_MAX_QUEUED")
      ->capture_default_str();
  app.add_option("--max-body-mb", c.max_body_mb, "request body cap (MiB)")
      ->envname("IOM_MAX_BODY_MB")
      ->capture_default_str();
  app.add_option("--header-timeout-ms", c.header_timeout_ms,
                 "time to send a request head (slowloris bound)")
      ->envname("IOM_HEADER_TIMEOUT_MS")
      ->capture_default_str();
  app.add_option("--shutdown-drain-ms", c.shutdown_drain_ms,
                 "SIGTERM: time in-flight requests get to finish")
      ->envname("IOM_SHUTDOWN_DRAIN_MS")
      ->capture_default_str();
}

void AddMemoryOptions(CLI::App& app, DaemonConfig& c) {
  app.add_option("--accept-threshold", c.accept_threshold,
                 "recognition: fused score needed for a hit")
      ->envname("IOM_ACCEPT_THRESHOLD");
  app.add_option("--max-views-per-instance", c.max_views_per_instance,
                 "recognition: key views kept per instance")
      ->envname("IOM_MAX_VIEWS_PER_INSTANCE")
      ->capture_default_str();
  app.add_option("--onnx-model", c.onnx_model,
                 "recognition: optional ONNX CNN embedder")
      ->envname("IOM_ONNX_MODEL");
  app.add_option("--qr", c.qr,
                 "recognition: look for QR codes never, auto (decode only "
                 "where a code is plausible) or always; requests may override")
      ->envname("IOM_QR")
      ->check(CLI::IsMember({"never", "auto", "always"}))
      ->capture_default_str();
  app.add_option("--max-index-memory-mb", c.max_index_memory_mb,
                 "recognition: index memory budget in MiB; past it new key "
                 "views are refused (0: none)")
      ->envname("IOM_MAX_INDEX_MEMORY_MB")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--index-save-interval-s", c.index_save_interval_s,
                 "recognition: save the index beside the store this often "
                 "when it changed, and at clean shutdown (0: only then)")
      ->envname("IOM_INDEX_SAVE_INTERVAL_S")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--key-view-cache-mb", c.key_view_cache_mb,
                 "recognition: MiB of full key views kept in memory; the "
                 "rest are read from the store when verified (-1: all in "
                 "memory)")
      ->envname("IOM_KEY_VIEW_CACHE_MB")
      ->check(CLI::Range(-1, 1 << 20))
      ->capture_default_str();
  app.add_option("--add-key-views", c.add_key_views,
                 "add encounter frames as key views")
      ->envname("IOM_ADD_KEY_VIEWS")
      ->capture_default_str();
  app.add_option("--max-recall-frames", c.max_recall_frames,
                 "frames of one recall (image and images)")
      ->envname("IOM_MAX_RECALL_FRAMES")
      ->check(CLI::Range(1, 8))
      ->capture_default_str();
  app.add_option("--key-view-workers", c.key_view_workers,
                 "threads keying encounter frames after the answer")
      ->envname("IOM_KEY_VIEW_WORKERS")
      ->check(CLI::Range(1, 64))
      ->capture_default_str();
  app.add_option("--key-view-frames", c.key_view_frames,
                 "of an encounter's frames, at most this many keyed in all")
      ->envname("IOM_KEY_VIEW_FRAMES")
      ->check(CLI::Range(1, 64))
      ->capture_default_str();
  app.add_option("--key-view-hold-ms", c.key_view_hold_ms,
                 "keying of later frames waits this long after the answer")
      ->envname("IOM_KEY_VIEW_HOLD_MS")
      ->check(CLI::Range(0, 86'400'000))
      ->capture_default_str();
  app.add_option("--key-view-nice", c.key_view_nice,
                 "niceness added to the key-view threads (answers first)")
      ->envname("IOM_KEY_VIEW_NICE")
      ->check(CLI::Range(0, 19))
      ->capture_default_str();
  app.add_option("--ambiguity-threshold", c.ambiguity_threshold,
                 "contradictions before a key is marked ambiguous")
      ->envname("IOM_AMBIGUITY_THRESHOLD")
      ->capture_default_str();
  app.add_option("--vlm-distill", c.vlm_distill, "never|fallback|always")
      ->envname("IOM_VLM_DISTILL")
      ->capture_default_str();
  app.add_option("--recall-verifier", c.recall_verifier, "none|vlm")
      ->envname("IOM_RECALL_VERIFIER")
      ->capture_default_str();
  app.add_option("--recall-vlm-deadline-ms", c.recall_vlm_deadline_ms,
                 "VLM recall verification deadline")
      ->envname("IOM_RECALL_VLM_DEADLINE_MS")
      ->capture_default_str();
  app.add_option("--distill-vlm-deadline-ms", c.distill_vlm_deadline_ms,
                 "VLM distillation deadline per attempt")
      ->envname("IOM_DISTILL_VLM_DEADLINE_MS")
      ->capture_default_str();
  app.add_option("--vlm-base-url", c.vlm_base_url,
                 "OpenAI-compatible base URL, e.g. http://127.0.0.1:8000/v1")
      ->envname("IOM_VLM_BASE_URL");
  app.add_option("--vlm-model", c.vlm_model, "model name")
      ->envname("IOM_VLM_MODEL")
      ->capture_default_str();
  app.add_option("--vlm-api-key-file", c.vlm_api_key_file,
                 "file holding the API key (or set IOM_VLM_API_KEY)")
      ->envname("IOM_VLM_API_KEY_FILE");
  app.add_option("--vlm-timeout-ms", c.vlm_timeout_ms, "per VLM request")
      ->envname("IOM_VLM_TIMEOUT_MS")
      ->capture_default_str();
  app.add_option("--vlm-max-retries", c.vlm_max_retries, "on 429/5xx")
      ->envname("IOM_VLM_MAX_RETRIES")
      ->capture_default_str();
  app.add_option("--vlm-max-concurrency", c.vlm_max_concurrency,
                 "VLM calls in flight")
      ->envname("IOM_VLM_MAX_CONCURRENCY")
      ->capture_default_str();
  app.add_option("--vlm-response-format", c.vlm_response_format,
                 "json_schema|json_object|none")
      ->envname("IOM_VLM_RESPONSE_FORMAT")
      ->capture_default_str();
  app.add_option("--job-workers", c.job_workers, "distillation job threads")
      ->envname("IOM_JOB_WORKERS")
      ->capture_default_str();
  app.add_option("--job-max-attempts", c.job_max_attempts,
                 "VLM distillation attempts before giving up")
      ->envname("IOM_JOB_MAX_ATTEMPTS")
      ->capture_default_str();
}

std::string ReadSecretFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  std::string s = text.str();
  while (!s.empty() &&
         (s.back() == '\n' || s.back() == '\r' || s.back() == ' ')) {
    s.pop_back();
  }
  return s;
}

// CLI11 (2.1.2, Debian 12) applies the config file before the environment,
// and an option set by either is not set again, so a file key would beat its
// IOM_* variable. Dropping, while the file is read, every key whose variable
// is set lets the environment fill it afterwards: flags > IOM_* > file.
class EnvFirstConfig final : public CLI::ConfigBase {
 public:
  explicit EnvFirstConfig(const CLI::App* app) : app_(app) {}

  std::vector<CLI::ConfigItem> from_config(std::istream& input) const override {
    std::vector<CLI::ConfigItem> items = CLI::ConfigBase::from_config(input);
    std::erase_if(items, [this](const CLI::ConfigItem& item) {
      if (!item.parents.empty()) return false;
      const CLI::Option* opt = app_->get_option_no_throw("--" + item.name);
      if (opt == nullptr || opt->get_envname().empty()) return false;
      const char* value = std::getenv(opt->get_envname().c_str());
      return value != nullptr && value[0] != '\0';
    });
    return items;
  }

 private:
  const CLI::App* app_;
};

}  // namespace

DaemonConfig DefaultConfig() {
  DaemonConfig c;
  const http::ServerOptions http;
  c.worker_threads = static_cast<int>(http.worker_threads);
  c.max_connections = static_cast<int>(http.max_connections);
  c.max_connections_per_address =
      static_cast<int>(http.max_connections_per_address);
  c.max_pending_heads_per_address =
      static_cast<int>(http.max_pending_heads_per_address);
  c.max_inflight = static_cast<int>(http.max_inflight);
  c.max_queued = static_cast<int>(http.max_queued);
  c.header_timeout_ms = static_cast<int>(http.header_timeout.count());
  const recog::RecognizerConfig recog;
  c.max_views_per_instance = recog.max_views_per_instance;
  c.qr = std::string(QrModeName(recog.qr_mode));
  const memory::MemoryConfig memory;
  c.add_key_views = memory.add_key_views;
  c.key_view_frames = memory.max_key_view_frames;
  c.max_recall_frames =
      static_cast<int>(memory.request_limits.max_recall_frames);
  c.ambiguity_threshold = memory.ambiguity_threshold;
  c.vlm_distill = std::string(distill::VlmModeName(memory.vlm_distill));
  c.recall_verifier =
      std::string(memory::RecallVerifierName(memory.recall_verifier));
  c.recall_vlm_deadline_ms = static_cast<int>(memory.recall_vlm_deadline_ms);
  c.distill_vlm_deadline_ms = static_cast<int>(memory.distill_vlm_deadline_ms);
  const vlm::VlmConfig vlm;
  c.vlm_timeout_ms = static_cast<int>(vlm.request_timeout_ms);
  c.vlm_max_retries = vlm.max_retries;
  c.vlm_max_concurrency = vlm.max_concurrency;
  c.vlm_response_format =
      std::string(vlm::ResponseFormatName(vlm.response_format));
  const jobs::JobRunnerOptions jobs;
  c.job_workers = jobs.workers;
  c.job_max_attempts = jobs.max_attempts;
  return c;
}

ParsedCommandLine ParseCommandLine(int argc, char** argv) {
  ParsedCommandLine parsed;
  DaemonConfig& c = parsed.config;
  CLI::App app{"iomd: instance-oriented procedure memory daemon"};
  // IOM_CONFIG names the file when --config does not. It is the config
  // option's default, not its envname: CLI11 reads the file before it looks
  // at the environment.
  const char* config_env = std::getenv("IOM_CONFIG");
  const std::string config_default = config_env ? config_env : "";
  app.set_config("--config", config_default,
                 "config file (TOML/INI key = value; env IOM_CONFIG)");
  app.config_formatter(std::make_shared<EnvFirstConfig>(&app));
  // A misspelt key (max_body_mb for max-body-mb) must not pass silently.
  app.allow_config_extras(CLI::config_extras_mode::error);
  // An option given twice takes the last value, as most daemons do, so a
  // wrapper's defaults can be overridden by appending the same flag.
  app.option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  bool print_config = false, version = false;
  std::string hash_token;
  app.add_flag("--print-config", print_config,
               "print the effective configuration and exit");
  app.add_flag("--version", version, "print the version and exit");
  app.add_option("--hash-token", hash_token,
                 "print the sha256: form of a token for a tokens file");
  AddOptions(app, c);
  AddMemoryOptions(app, c);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ConfigError& e) {
    // CLI11 words an unknown key "INI was not able to parse KEY".
    parsed.exit_code = 2;
    parsed.output = std::string("config file: ") + e.what() +
                    " (keys are the long options without --, e.g. "
                    "max-body-mb)\n";
    return parsed;
  } catch (const CLI::ParseError& e) {
    std::ostringstream out, err;
    parsed.exit_code = app.exit(e, out, err);
    parsed.output = out.str() + err.str();
    return parsed;
  }
  if (const char* tokens = std::getenv("IOM_TOKENS")) c.tokens_env = tokens;
  if (const char* key = std::getenv("IOM_VLM_API_KEY")) c.vlm_api_key = key;
  if (!c.vlm_api_key_file.empty())
    c.vlm_api_key = ReadSecretFile(c.vlm_api_key_file);
  if (auto* opt = app.get_option("--config"); opt && opt->count() > 0) {
    c.config_file = opt->as<std::string>();
  } else if (!config_default.empty()) {
    // CLI11 skips a missing default file silently; a named one must exist.
    parsed.exit_code = 2;
    parsed.output = "IOM_CONFIG: " + config_default + ": no such file\n";
    return parsed;
  }
  if (version) {
    parsed.exit_code = 0;
    parsed.output = std::string("iomd ") + IOM_VERSION + "\n";
  } else if (!hash_token.empty()) {
    parsed.exit_code = 0;
    parsed.output = http::HashToken(hash_token) + "\n";
  } else if (print_config) {
    parsed.exit_code = 0;
    parsed.output = ConfigToText(c);
  }
  return parsed;
}

std::string ConfigToText(const DaemonConfig& c) {
  std::ostringstream out;
  auto secret = [](const std::string& s) {
    return s.empty() ? std::string("<unset>") : std::string("<redacted>");
  };
  out << "listen = " << c.listen << "\n"
      << "data-dir = " << c.data_dir << "\n"
      << "database-url = " << store::RedactDatabaseUrl(EffectiveDatabaseUrl(c))
      << "\n"
      << "config = " << c.config_file << "\n"
      << "tokens-file = " << c.tokens_file << "\n"
      << "IOM_TOKENS = " << secret(c.tokens_env) << "\n"
      << "allow-unauthenticated-remote = " << c.allow_unauthenticated_remote
      << "\n"
      << "tasks-dir = " << c.tasks_dir << "\n"
      << "log-level = " << c.log_level << "\n"
      << "synchronous-full = " << c.synchronous_full << "\n"
      << "worker-threads = " << c.worker_threads << "\n"
      << "max-connections = " << c.max_connections << "\n"
      << "max-connections-per-address = " << c.max_connections_per_address
      << "\n"
      << "max-pending-heads-per-address = " << c.max_pending_heads_per_address
      << "\n"
      << "trusted-proxies = " << c.trusted_proxies << "\n"
      << "max-inflight = " << c.max_inflight << "\n"
      << "max-queued = " << c.max_queued << "\n"
      << "max-body-mb = " << c.max_body_mb << "\n"
      << "header-timeout-ms = " << c.header_timeout_ms << "\n"
      << "shutdown-drain-ms = " << c.shutdown_drain_ms << "\n"
      << "accept-threshold = "
      << (c.accept_threshold ? std::to_string(*c.accept_threshold)
                             : std::string("<calibrated default>"))
      << "\n"
      << "max-views-per-instance = " << c.max_views_per_instance << "\n"
      << "onnx-model = " << c.onnx_model << "\n"
      << "qr = " << c.qr << "\n"
      << "max-index-memory-mb = " << c.max_index_memory_mb << "\n"
      << "index-save-interval-s = " << c.index_save_interval_s << "\n"
      << "key-view-cache-mb = " << c.key_view_cache_mb << "\n"
      << "add-key-views = " << c.add_key_views << "\n"
      << "max-recall-frames = " << c.max_recall_frames << "\n"
      << "key-view-workers = " << c.key_view_workers << "\n"
      << "key-view-frames = " << c.key_view_frames << "\n"
      << "key-view-hold-ms = " << c.key_view_hold_ms << "\n"
      << "key-view-nice = " << c.key_view_nice << "\n"
      << "ambiguity-threshold = " << c.ambiguity_threshold << "\n"
      << "vlm-distill = " << c.vlm_distill << "\n"
      << "recall-verifier = " << c.recall_verifier << "\n"
      << "recall-vlm-deadline-ms = " << c.recall_vlm_deadline_ms << "\n"
      << "distill-vlm-deadline-ms = " << c.distill_vlm_deadline_ms << "\n"
      << "vlm-base-url = " << c.vlm_base_url << "\n"
      << "vlm-model = " << c.vlm_model << "\n"
      << "vlm-api-key = " << secret(c.vlm_api_key) << "\n"
      << "vlm-timeout-ms = " << c.vlm_timeout_ms << "\n"
      << "vlm-max-retries = " << c.vlm_max_retries << "\n"
      << "vlm-max-concurrency = " << c.vlm_max_concurrency << "\n"
      << "vlm-response-format = " << c.vlm_response_format << "\n"
      << "job-workers = " << c.job_workers << "\n"
      << "job-max-attempts = " << c.job_max_attempts << "\n";
  return out.str();
}

std::string EffectiveDatabaseUrl(const DaemonConfig& config) {
  return config.database_url.empty() ? "sqlite:" + config.data_dir
                                     : config.database_url;
}

Status SplitListen(const std::string& listen, std::string* host, int* port) {
  const size_t colon = listen.rfind(':');
  if (colon == std::string::npos || colon == 0) {
    return InvalidArgument("listen: expected HOST:PORT, got '" + listen + "'");
  }
  *host = listen.substr(0, colon);
  if (host->size() > 2 && host->front() == '[' && host->back() == ']') {
    *host = host->substr(1, host->size() - 2);
  }
  const std::string p = listen.substr(colon + 1);
  char* end = nullptr;
  const long value = std::strtol(p.c_str(), &end, 10);
  if (p.empty() || *end != '\0' || value < 0 || value > 65535) {
    return InvalidArgument("listen: bad port '" + p + "'");
  }
  *port = static_cast<int>(value);
  return Status::Ok();
}

}  // namespace iom::daemon
