// iomd's configuration: flags, IOM_* environment variables and an optional
// config file (TOML/INI `key = value`, keys named like the long flags), in
// that order of precedence (docs/design.md#rest-contract; docs/operations.md
// lists every key). Secrets (tokens, the VLM API key) come from files or the
// environment and are redacted when the configuration is printed.
#ifndef IOM_SERVER_CONFIG_H_
#define IOM_SERVER_CONFIG_H_

#include <cstdint>
#include <optional>
#include <ostream>
#include <string>

#include "proto/status.h"

namespace iom::daemon {

struct DaemonConfig {
  std::string listen = "127.0.0.1:8080";
  std::string data_dir = "./data";
  std::string config_file;
  std::string tokens_file;
  std::string tokens_env;  // IOM_TOKENS="name:scope:token,..." (secret)
  bool allow_unauthenticated_remote = false;
  std::string tasks_dir;
  std::string log_level = "info";
  bool synchronous_full = true;
  // HTTP limits.
  int worker_threads = 32;
  int max_connections = 512;
  // Per client address (0: no cap); trusted proxies are exempt and their
  // forwarded clients capped instead (docs/security.md#fair-limits).
  int max_connections_per_address = 32;
  int max_pending_heads_per_address = 8;
  std::string trusted_proxies;  // comma-separated addresses
  int max_inflight = 0;  // 0: twice the cores
  int max_queued = 64;
  int max_body_mb = 64;
  int header_timeout_ms = 10'000;
  int shutdown_drain_ms = 10'000;
  // Recognition.
  std::optional<double> accept_threshold;
  int max_views_per_instance = 8;
  std::string onnx_model;
  std::string qr = "auto";  // QR codes in frames: never, auto, always
  // Scale (docs/recognition.md#scale): memory budget of the recognition
  // index (0: none) and how often the index is saved beside the store
  // (also at clean shutdown; 0: only then).
  int max_index_memory_mb = 0;
  int index_save_interval_s = 300;
  // Memory.
  bool add_key_views = true;
  int max_recall_frames = 3;  // frames of one recall (image and images)
  int key_view_workers = 1;   // threads keying frames after the answer
  int ambiguity_threshold = 2;
  std::string vlm_distill = "fallback";
  std::string recall_verifier = "none";
  int recall_vlm_deadline_ms = 1500;
  int distill_vlm_deadline_ms = 60'000;
  // VLM (off unless vlm_base_url is set).
  std::string vlm_base_url;
  std::string vlm_model = "gpt-4o-mini";
  std::string vlm_api_key;  // from IOM_VLM_API_KEY or vlm_api_key_file
  std::string vlm_api_key_file;
  int vlm_timeout_ms = 60'000;
  int vlm_max_retries = 2;
  int vlm_max_concurrency = 4;
  std::string vlm_response_format = "json_schema";
  // Jobs.
  int job_workers = 1;
  int job_max_attempts = 5;
};

struct ParsedCommandLine {
  DaemonConfig config;
  // Set when the command line asked for something other than running
  // (--help, --version, --print-config, --hash-token, or an error): print
  // `output` and exit with `exit_code`.
  std::optional<int> exit_code;
  std::string output;
};

ParsedCommandLine ParseCommandLine(int argc, char** argv);

// The effective configuration, one `key = value` per line, secrets redacted.
std::string ConfigToText(const DaemonConfig& config);

// Splits "host:port"; kInvalidArgument when malformed.
Status SplitListen(const std::string& listen, std::string* host, int* port);

}  // namespace iom::daemon

#endif  // IOM_SERVER_CONFIG_H_
