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

// The literals below are the daemon's own defaults. A setting a component
// owns (marked "component") has no literal here: DefaultConfig() fills it
// from that component's config (RecognizerConfig{}, MemoryConfig{},
// RequestLimits{}, http::ServerOptions{}, vlm::VlmConfig{},
// jobs::JobRunnerOptions{}), so a default is written once.
struct DaemonConfig {
  std::string listen = "127.0.0.1:8080";
  std::string data_dir = "./data";
  // sqlite:DIR or postgresql://... (may hold a password: print it through
  // store::RedactDatabaseUrl). Empty: sqlite:<data_dir>, the default.
  std::string database_url;
  std::string config_file;
  std::string tokens_file;
  std::string tokens_env;  // IOM_TOKENS="name:scope:token,..." (secret)
  bool allow_unauthenticated_remote = false;
  std::string tasks_dir;
  std::string log_level = "info";
  bool synchronous_full = true;
  // HTTP limits.
  int worker_threads = 0;   // component
  int max_connections = 0;  // component
  // Per client address (0: no cap); trusted proxies are exempt and their
  // forwarded clients capped instead (docs/security.md#fair-limits).
  int max_connections_per_address = 0;    // component
  int max_pending_heads_per_address = 0;  // component
  std::string trusted_proxies;            // comma-separated addresses
  int max_inflight = 0;                   // component; 0: twice the cores
  int max_queued = 0;                     // component
  // The daemon's own: above the HTTP layer's 32 MiB, so a recall or an
  // encounter with several full-size frames fits.
  int max_body_mb = 64;
  int header_timeout_ms = 0;  // component
  int shutdown_drain_ms = 10'000;
  // Recognition.
  std::optional<double> accept_threshold;
  int max_views_per_instance = 0;  // component
  std::string onnx_model;
  std::string qr;  // component; QR codes in frames: never, auto, always
  // Scale (docs/recognition.md#scale): memory budget of the recognition
  // index (0: none) and how often the index is saved beside the store
  // (also at clean shutdown; 0: only then).
  int max_index_memory_mb = 0;
  int index_save_interval_s = 300;
  // Compact key views: the full keys (local features) of at most this many
  // MiB stay cached, the others are read from the store when verified;
  // -1: every key decoded in memory (the way before issue 18).
  int key_view_cache_mb = 256;
  // Memory.
  bool add_key_views = false;       // component
  int max_recall_frames = 0;        // component; frames of one recall
  int key_view_workers = 1;         // threads keying frames after the answer
  int key_view_frames = 0;          // component; later frames keyed at most
  int key_view_hold_ms = 0;         // key_views jobs wait this long when due
  int key_view_nice = 10;           // niceness added to those threads
  int ambiguity_threshold = 0;      // component
  std::string vlm_distill;          // component
  std::string recall_verifier;      // component
  int recall_vlm_deadline_ms = 0;   // component
  int distill_vlm_deadline_ms = 0;  // component
  // VLM (off unless vlm_base_url is set).
  std::string vlm_base_url;
  std::string vlm_model = "gpt-4o-mini";
  std::string vlm_api_key;  // from IOM_VLM_API_KEY or vlm_api_key_file
  std::string vlm_api_key_file;
  int vlm_timeout_ms = 0;           // component
  int vlm_max_retries = 0;          // component
  int vlm_max_concurrency = 0;      // component
  std::string vlm_response_format;  // component
  // Jobs.
  int job_workers = 0;       // component
  int job_max_attempts = 0;  // component
};

// A DaemonConfig with every default, the components' included: what the
// command line, the environment and the config file start from.
DaemonConfig DefaultConfig();

struct ParsedCommandLine {
  DaemonConfig config = DefaultConfig();
  // Set when the command line asked for something other than running
  // (--help, --version, --print-config, --hash-token, or an error): print
  // `output` and exit with `exit_code`.
  std::optional<int> exit_code;
  std::string output;
};

ParsedCommandLine ParseCommandLine(int argc, char** argv);

// The effective configuration, one `key = value` per line, secrets redacted.
std::string ConfigToText(const DaemonConfig& config);

// The database URL iomd uses: database_url, or sqlite:<data_dir>.
std::string EffectiveDatabaseUrl(const DaemonConfig& config);

// Splits "host:port"; kInvalidArgument when malformed.
Status SplitListen(const std::string& listen, std::string* host, int* port);

}  // namespace iom::daemon

#endif  // IOM_SERVER_CONFIG_H_
