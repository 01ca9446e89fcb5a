#include "server/daemon.h"

#include <fcntl.h>
#include <spdlog/spdlog.h>
#include <sys/file.h>
#include <sys/resource.h>
#include <unistd.h>

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "proto/catalog.h"
#include "server/api/routes.h"
#include "server/http/auth.h"
#include "server/http/http_server.h"
#include "server/index_keeper.h"
#include "server/index_sync.h"
#include "server/jobs/job_runner.h"
#include "server/memory/memory_service.h"
#include "server/metrics/metrics.h"
#include "server/recog/recognizer.h"
#include "server/store/open_store.h"
#include "server/store/store.h"
#include "server/vlm/client.h"

namespace iom::daemon {

struct Daemon::Parts {
  int lock_fd = -1;
  int store_lock_fd = -1;  // sqlite:DIR outside the data dir
  std::string data_dir;
  metrics::Registry registry;
  std::unique_ptr<store::Store> store;
  std::unique_ptr<recog::Recognizer> recognizer;
  std::unique_ptr<IndexKeeper> index;  // the saved recognition index
  std::unique_ptr<IndexSync> sync;     // shared database: others' views
  memory::TaskCatalog catalog;
  std::unique_ptr<vlm::VlmClient> vlm;
  std::unique_ptr<memory::MemoryService> memory;
  std::unique_ptr<jobs::JobRunner> jobs;           // VLM distillation
  std::unique_ptr<jobs::JobRunner> key_view_jobs;  // frames after the answer
  std::unique_ptr<http::TokenStore> tokens;
  std::unique_ptr<http::HttpServer> http;
  int shutdown_drain_ms = 10'000;
};

namespace {

// The safety net of the index sync: at the latest this long after a
// change, also when its notification was lost.
constexpr int kIndexSyncPollMs = 1000;

bool IsLoopback(const std::string& host) {
  return host == "127.0.0.1" || host == "localhost" || host == "::1" ||
         host.rfind("127.", 0) == 0;
}

// One daemon per data dir: a second one would fight over the WAL.
StatusOr<int> LockDataDir(const std::string& dir) {
  const std::string path = dir + "/iomd.lock";
  const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) return FailedPrecondition("cannot open " + path);
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    ::close(fd);
    return FailedPrecondition("another iomd holds " + path);
  }
  return fd;
}

// The store --database-url names (sqlite:<data dir> by default). A SQLite
// directory other than the data dir gets its own lock: two daemons on one
// file would each keep a recognition index blind to the other's writes.
Status OpenDaemonStore(const DaemonConfig& config, int* store_lock_fd,
                       std::unique_ptr<store::Store>* out) {
  const std::string url = EffectiveDatabaseUrl(config);
  IOM_ASSIGN_OR_RETURN(store::DatabaseUrl parsed, store::ParseDatabaseUrl(url));
  if (parsed.kind == store::DatabaseUrl::Kind::kSqlite) {
    std::error_code ec;
    std::filesystem::create_directories(parsed.sqlite_dir, ec);
    if (!std::filesystem::equivalent(parsed.sqlite_dir, config.data_dir, ec)) {
      IOM_ASSIGN_OR_RETURN(*store_lock_fd, LockDataDir(parsed.sqlite_dir));
    }
  }
  IOM_ASSIGN_OR_RETURN(
      *out, store::OpenStore({.database_url = url,
                              .synchronous_full = config.synchronous_full}));
  spdlog::info("iomd: store url={} schema_version={} synchronous={}",
               store::RedactDatabaseUrl(url), (*out)->schema_version(),
               config.synchronous_full ? "full" : "normal");
  return Status::Ok();
}

// "a, b,c" -> {"a", "b", "c"}: the --trusted-proxies list.
std::vector<std::string> SplitAddresses(const std::string& list) {
  std::vector<std::string> out;
  std::string item;
  for (char ch : list + ",") {
    if (ch == ',') {
      if (!item.empty()) out.push_back(item);
      item.clear();
    } else if (ch != ' ' && ch != '\t') {
      item += ch;
    }
  }
  return out;
}

// Descriptors iomd holds besides client sockets: the store (database, WAL,
// shared memory, lock), epoll and wake-up fds, VLM connections, logs.
constexpr rlim_t kFdHeadroom = 64;

// Every open connection is a descriptor: with a soft RLIMIT_NOFILE below
// --max-connections + headroom, accept() fails with EMFILE before the
// canned 503 can be sent. Containers often start at 1024 (docker/README.md).
void LogOpenFileLimit(int max_connections) {
  struct rlimit rl {};
  if (::getrlimit(RLIMIT_NOFILE, &rl) != 0) return;
  const rlim_t need = static_cast<rlim_t>(max_connections) + kFdHeadroom;
  auto str = [](rlim_t v) {
    return v == RLIM_INFINITY ? std::string("unlimited") : std::to_string(v);
  };
  spdlog::info("iomd: open-file limit soft={} hard={}", str(rl.rlim_cur),
               str(rl.rlim_max));
  if (rl.rlim_cur != RLIM_INFINITY && rl.rlim_cur < need) {
    spdlog::warn(
        "iomd: open-file limit {} is below the {} that --max-connections={} "
        "needs (connections + {} for the store and workers); raise it "
        "(ulimit -n, systemd LimitNOFILE, compose ulimits) or lower "
        "--max-connections",
        str(rl.rlim_cur), str(need), max_connections, str(kFdHeadroom));
  }
}

// The recognition index in /metrics (docs/operations.md#recognition-index).
void AddIndexMetrics(metrics::Registry& registry, recog::Recognizer* r,
                     IndexKeeper* index, size_t budget) {
  registry.AddCallbackGauge(
      "iom_recog_index_bytes",
      "Bytes held by the recognition index and its key views (estimate)",
      [r] { return static_cast<double>(r->IndexMemoryBytes()); });
  registry.AddCallbackGauge("iom_recog_index_budget_bytes",
                            "--max-index-memory-mb in bytes (0: no budget)",
                            [budget] { return static_cast<double>(budget); });
  registry.AddCallbackGauge(
      "iom_recog_key_views_refused",
      "Key views refused by the index memory budget since start",
      [r] { return static_cast<double>(r->views_refused()); });
  registry.AddCallbackGauge(
      "iom_recog_key_view_cache_bytes",
      "Bytes of full key views cached (bounded by --key-view-cache-mb)",
      [r] { return static_cast<double>(r->ViewCacheBytes()); });
  registry.AddCallbackGauge(
      "iom_recog_key_view_load_failures",
      "Shortlisted key views whose key the store could not give since start",
      [r] { return static_cast<double>(r->view_load_failures()); });
  registry.AddCallbackGauge(
      "iom_recog_index_complete",
      "1 when the recognition index is loaded or rebuilt, 0 while building",
      [index] { return index->complete() ? 1.0 : 0.0; });
  // iomd's RSS is iom_process_resident_memory_bytes (server/http).
}

}  // namespace

Daemon::Daemon() : parts_(std::make_unique<Parts>()) {}

Daemon::~Daemon() {
  Shutdown();
  if (parts_->lock_fd >= 0) ::close(parts_->lock_fd);
  if (parts_->store_lock_fd >= 0) ::close(parts_->store_lock_fd);
}

StatusOr<std::unique_ptr<Daemon>> Daemon::Start(const DaemonConfig& config) {
  std::unique_ptr<Daemon> d(new Daemon());
  IOM_RETURN_IF_ERROR(d->Open(config));
  return d;
}

int Daemon::port() const { return parts_->http ? parts_->http->port() : 0; }

Status Daemon::Open(const DaemonConfig& config) {
  std::string host;
  int port = 0;
  IOM_RETURN_IF_ERROR(SplitListen(config.listen, &host, &port));
  IOM_RETURN_IF_ERROR(OpenAuth(config, host));
  std::error_code ec;
  std::filesystem::create_directories(config.data_dir, ec);
  if (ec) {
    return FailedPrecondition("data dir " + config.data_dir + ": " +
                              ec.message());
  }
  parts_->data_dir = config.data_dir;
  IOM_ASSIGN_OR_RETURN(parts_->lock_fd, LockDataDir(config.data_dir));
  IOM_RETURN_IF_ERROR(
      OpenDaemonStore(config, &parts_->store_lock_fd, &parts_->store));
  IOM_RETURN_IF_ERROR(OpenRecognition(config));
  IOM_RETURN_IF_ERROR(OpenVlm(config));
  IOM_RETURN_IF_ERROR(OpenMemory(config));
  IOM_RETURN_IF_ERROR(OpenHttp(config, host, port));
  ready_ = true;
  return Status::Ok();
}

Status Daemon::OpenAuth(const DaemonConfig& config, const std::string& host) {
  auto tokens = std::make_unique<http::TokenStore>();
  std::vector<std::string> warnings;
  if (!config.tokens_file.empty()) {
    IOM_ASSIGN_OR_RETURN(*tokens,
                         http::LoadTokensFile(config.tokens_file, &warnings));
  }
  if (!config.tokens_env.empty()) {
    IOM_ASSIGN_OR_RETURN(http::TokenStore env,
                         http::ParseTokensEnv(config.tokens_env));
    IOM_RETURN_IF_ERROR(tokens->Merge(env));
  }
  for (const std::string& w : warnings) spdlog::warn("iomd: tokens {}", w);
  if (tokens->empty()) {
    if (!IsLoopback(host) && !config.allow_unauthenticated_remote) {
      return FailedPrecondition(
          "refusing to serve " + host +
          " without tokens; set --tokens-file (or IOM_TOKENS), or "
          "--allow-unauthenticated-remote=true behind a trusted proxy");
    }
    spdlog::warn("iomd: auth=off (no tokens configured)");
    return Status::Ok();
  }
  spdlog::info("iomd: auth=bearer tokens={}", tokens->size());
  parts_->tokens = std::move(tokens);
  return Status::Ok();
}

Status Daemon::OpenRecognition(const DaemonConfig& config) {
  recog::RecognizerConfig rc;
  if (config.accept_threshold) rc.accept_threshold = *config.accept_threshold;
  rc.max_views_per_instance = config.max_views_per_instance;
  rc.onnx_model_path = config.onnx_model;
  rc.qr_mode = recog::ParseQrMode(config.qr).value_or(rc.qr_mode);
  rc.max_index_bytes = static_cast<size_t>(config.max_index_memory_mb) << 20;
  IOM_ASSIGN_OR_RETURN(parts_->recognizer, recog::Recognizer::Create(rc));
  return Status::Ok();
}

Status Daemon::OpenVlm(const DaemonConfig& config) {
  if (config.vlm_base_url.empty()) {
    spdlog::info("iomd: vlm=off (no vlm-base-url): rule distiller only");
    return Status::Ok();
  }
  vlm::VlmConfig vc;
  vc.base_url = config.vlm_base_url;
  vc.model = config.vlm_model;
  vc.api_key = config.vlm_api_key;
  vc.request_timeout_ms = config.vlm_timeout_ms;
  vc.max_retries = config.vlm_max_retries;
  vc.max_concurrency = config.vlm_max_concurrency;
  IOM_ASSIGN_OR_RETURN(vc.response_format,
                       vlm::ParseResponseFormat(config.vlm_response_format));
  IOM_ASSIGN_OR_RETURN(parts_->vlm, vlm::VlmClient::CreateWithCurl(vc));
  spdlog::info("iomd: vlm={}", vc.ToString());
  return Status::Ok();
}

Status Daemon::OpenMemory(const DaemonConfig& config) {
  IOM_ASSIGN_OR_RETURN(std::vector<Task> builtin, BuiltinTasks());
  for (Task& t : builtin) {
    parts_->catalog.Put(std::move(t), memory::TaskCatalog::Origin::kBuiltin);
  }
  if (!config.tasks_dir.empty()) {
    IOM_ASSIGN_OR_RETURN(std::vector<Task> extra,
                         LoadTaskDir(config.tasks_dir));
    for (Task& t : extra) {
      parts_->catalog.Put(std::move(t),
                          memory::TaskCatalog::Origin::kDirectory);
    }
  }
  memory::MemoryConfig mc;
  mc.add_key_views = config.add_key_views;
  mc.max_key_view_frames = config.key_view_frames;
  mc.request_limits.max_recall_frames =
      static_cast<size_t>(config.max_recall_frames);
  mc.ambiguity_threshold = config.ambiguity_threshold;
  IOM_ASSIGN_OR_RETURN(mc.vlm_distill,
                       distill::ParseVlmMode(config.vlm_distill));
  IOM_ASSIGN_OR_RETURN(mc.recall_verifier,
                       memory::ParseRecallVerifier(config.recall_verifier));
  mc.recall_vlm_deadline_ms = config.recall_vlm_deadline_ms;
  mc.distill_vlm_deadline_ms = config.distill_vlm_deadline_ms;
  parts_->memory = std::make_unique<memory::MemoryService>(
      parts_->store.get(), parts_->recognizer.get(), &parts_->catalog,
      &SystemClock::Get(), mc, parts_->vlm.get());
  parts_->index = std::make_unique<IndexKeeper>(
      parts_->store.get(), parts_->recognizer.get(),
      config.data_dir + "/recog-index", config.index_save_interval_s);
  if (config.key_view_cache_mb >= 0) {
    // Compact key views (docs/recognition.md#scale): before any AddView.
    parts_->recognizer->SetViewLoader(
        IndexKeeper::StoreLoader(parts_->store.get()),
        static_cast<size_t>(config.key_view_cache_mb) << 20);
  }
  // On a shared database the index follows the other replicas' writes
  // from the seq read before the load (docs/operations.md#fleet).
  StatusOr<store::DatabaseUrl> db_url =
      store::ParseDatabaseUrl(EffectiveDatabaseUrl(config));
  if (db_url.ok() && db_url->kind == store::DatabaseUrl::Kind::kPostgresql) {
    int64_t seq = 0;
    IOM_RETURN_IF_ERROR(parts_->store->Read([&](store::ReadTxn& txn) -> Status {
      IOM_ASSIGN_OR_RETURN(seq, txn.KeyViewChangeSeq());
      return Status::Ok();
    }));
    parts_->sync = std::make_unique<IndexSync>(
        parts_->store.get(), parts_->recognizer.get(), seq, kIndexSyncPollMs);
  }
  parts_->index->BeforeLoad();
  IOM_RETURN_IF_ERROR(parts_->memory->Load());
  parts_->index->AfterLoad();
  if (parts_->sync) parts_->sync->Start();
  spdlog::info("iomd: tasks={}", parts_->catalog.size());
  return StartJobs(config);
}

// Two runners on the one durable queue: a slow VLM distillation must not
// hold up keying the frames of the encounters posted after it.
Status Daemon::StartJobs(const DaemonConfig& config) {
  parts_->jobs = std::make_unique<jobs::JobRunner>(
      parts_->store.get(), &SystemClock::Get(),
      jobs::JobRunnerOptions{.workers = config.job_workers,
                             .max_attempts = config.job_max_attempts,
                             .kinds = {"distill"}});
  if (auto handler = parts_->memory->MakeDistillJobHandler()) {
    parts_->jobs->Register("distill", std::move(handler));
  }
  jobs::JobRunner* runner = parts_->jobs.get();
  parts_->memory->SetJobNotifier([runner] { runner->Notify(); });
  parts_->key_view_jobs = std::make_unique<jobs::JobRunner>(
      parts_->store.get(), &SystemClock::Get(),
      jobs::JobRunnerOptions{.workers = config.key_view_workers,
                             .max_attempts = config.job_max_attempts,
                             .backoff_initial_ms = 500,
                             .kinds = {memory::kKeyViewsJob},
                             .hold_ms = config.key_view_hold_ms,
                             .nice = config.key_view_nice});
  parts_->key_view_jobs->Register(memory::kKeyViewsJob,
                                  parts_->memory->MakeKeyViewJobHandler());
  jobs::JobRunner* views = parts_->key_view_jobs.get();
  parts_->memory->SetKeyViewNotifier([views] { views->Notify(); });
  IOM_RETURN_IF_ERROR(parts_->jobs->Start());
  return parts_->key_view_jobs->Start();
}

Status Daemon::OpenHttp(const DaemonConfig& config, const std::string& host,
                        int port) {
  http::ServerOptions so;
  so.host = host;
  so.port = port;
  so.worker_threads = static_cast<size_t>(config.worker_threads);
  so.max_connections = static_cast<size_t>(config.max_connections);
  so.max_connections_per_address =
      static_cast<size_t>(config.max_connections_per_address);
  so.max_pending_heads_per_address =
      static_cast<size_t>(config.max_pending_heads_per_address);
  so.trusted_proxies = SplitAddresses(config.trusted_proxies);
  so.max_inflight = static_cast<size_t>(config.max_inflight);
  so.max_queued = static_cast<size_t>(config.max_queued);
  so.max_body_bytes = static_cast<size_t>(config.max_body_mb) << 20;
  so.header_timeout = std::chrono::milliseconds(config.header_timeout_ms);
  parts_->shutdown_drain_ms = config.shutdown_drain_ms;
  LogOpenFileLimit(config.max_connections);
  parts_->http = std::make_unique<http::HttpServer>(
      so, &parts_->registry, parts_->tokens.get(), &SystemClock::Get());
  api::ApiContext ctx;
  ctx.memory = parts_->memory.get();
  ctx.store = parts_->store.get();
  ctx.registry = &parts_->registry;
  ctx.clock = &SystemClock::Get();
  ctx.backup_dir = config.data_dir + "/backups";
  IndexKeeper* index = parts_->index.get();
  // A shared database that went away makes the replica not ready, so a
  // balancer sends its traffic elsewhere: one snapshot round trip per
  // probe. (Not for SQLite: its file does not go away, and a probe must not
  // queue behind busy readers.)
  std::function<Status()> store_check = [] { return Status::Ok(); };
  StatusOr<store::DatabaseUrl> db_url =
      store::ParseDatabaseUrl(EffectiveDatabaseUrl(config));
  if (db_url.ok() && db_url->kind == store::DatabaseUrl::Kind::kPostgresql) {
    store::Store* db = parts_->store.get();
    store_check = [db] {
      return db->Read([](store::ReadTxn&) { return Status::Ok(); });
    };
  }
  ctx.ready = [this, index, store_check] {
    return ready_.load() && index->complete() && store_check().ok();
  };
  ctx.not_ready_reason = [this, index, store_check] {
    if (!ready_.load()) return std::string();
    Status store_status = store_check();
    if (!store_status.ok()) return "store: " + store_status.message();
    return index->not_ready_reason();
  };
  ctx.version = {{"iomd", IOM_VERSION},
                 {"api", "v1"},
                 {"schema_version", parts_->store->schema_version()},
                 {"tasks", parts_->catalog.size()},
                 {"vlm", parts_->vlm ? parts_->vlm->config().model : ""}};
  ctx.max_image_body_bytes = so.max_body_bytes;
  ctx.request_limits.max_recall_frames =
      static_cast<size_t>(config.max_recall_frames);
  api::RegisterRoutes(*parts_->http, ctx);
  recog::Recognizer* recognizer = parts_->recognizer.get();
  parts_->registry.AddCallbackGauge(
      "iom_instances_indexed", "Instances in the recognition index",
      [recognizer] {
        return static_cast<double>(recognizer->instance_count());
      });
  AddIndexMetrics(parts_->registry, recognizer, index,
                  static_cast<size_t>(config.max_index_memory_mb) << 20);
  if (IndexSync* sync = parts_->sync.get()) {
    parts_->registry.AddCallbackGauge(
        "iom_recog_sync_applied_seq",
        "Store change seq up to which other replicas' key views are applied",
        [sync] { return static_cast<double>(sync->applied_seq()); });
    parts_->registry.AddCallbackGauge(
        "iom_recog_sync_lag",
        "Store changes seen but not yet applied to the index",
        [sync] { return static_cast<double>(sync->lag()); });
  }
  IOM_ASSIGN_OR_RETURN(int bound, parts_->http->Start());
  spdlog::info("iomd: listening host={} port={}", host, bound);
  return Status::Ok();
}

void Daemon::Shutdown() {
  if (stopped_) return;
  stopped_ = true;
  ready_ = false;
  if (parts_->http) {
    parts_->http->Stop(std::chrono::milliseconds(parts_->shutdown_drain_ms));
  }
  if (parts_->jobs) parts_->jobs->Stop();
  if (parts_->key_view_jobs) parts_->key_view_jobs->Stop();
  if (parts_->sync) parts_->sync->Stop();
  if (parts_->index) parts_->index->Stop();  // saves the index
  if (parts_->store) {
    Status checkpoint = parts_->store->Checkpoint();
    spdlog::info("iomd: stopped checkpoint={}", checkpoint.ToString());
  }
}

}  // namespace iom::daemon
