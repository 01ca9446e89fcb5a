#include "bench/recog/scale.h"

#include <malloc.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <random>

#include "bench/recog/gallery.h"
#include "bench/recog/latency.h"
#include "bench/recog/metrics.h"

namespace iom::recog::bench {
namespace {

using WallClock = std::chrono::steady_clock;

double Seconds(WallClock::time_point a, WallClock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

double RssMb() {
  long pages = 0, resident = 0;
  FILE* f = std::fopen("/proc/self/statm", "r");
  if (f == nullptr) return 0;
  if (std::fscanf(f, "%ld %ld", &pages, &resident) != 2) resident = 0;
  std::fclose(f);
  return static_cast<double>(resident) * ::sysconf(_SC_PAGESIZE) / (1 << 20);
}

double AvailableMb() {
  FILE* f = std::fopen("/proc/meminfo", "r");
  if (f == nullptr) return 0;
  char key[64];
  long kb = 0;
  double out = 0;
  while (std::fscanf(f, "%63s %ld kB", key, &kb) == 2) {
    if (std::string(key) == "MemAvailable:") out = kb / 1024.0;
  }
  std::fclose(f);
  return out;
}

// The stored blobs: real keys of cluttered COIL frames, as the store holds
// them (EncodeKeyView); view i is blob i % pool with global vector i.
struct Views {
  std::vector<std::string> blobs;
  std::vector<KeyView> queries;  // 10 degrees away, real keys
};

Views MakeViews(const Recognizer& rec, const Coil& coil) {
  Views v;
  int i = 0;
  for (const auto& [obj, by_angle] : coil.objects) {
    for (const auto& [deg, img] : by_angle) {
      if (deg % 30 != 0) continue;
      auto p = rec.Prepare(
          MakeFrame(img, Variant::kClutter, 91 + i++, cv::Size(640, 480)));
      if (p.ok()) v.blobs.push_back(EncodeKeyView(p->key));
      auto q = by_angle.find((deg + 10) % 360);
      if (q == by_angle.end()) continue;
      auto k = rec.Prepare(
          MakeFrame(q->second, Variant::kClutter, 7 + i, cv::Size(640, 480)));
      if (k.ok()) v.queries.push_back(std::move(k->key));
    }
  }
  return v;
}

// The stored key of view `id` (1-based): blob (id - 1) % pool under the
// view's own synthetic global vector, as if stored.
StatusOr<KeyView> StoredKey(const Views& v, int64_t id, uint64_t seed) {
  const size_t i = static_cast<size_t>(id - 1);
  StatusOr<KeyView> key = DecodeKeyView(v.blobs[i % v.blobs.size()]);
  if (!key.ok()) return key;
  std::mt19937_64 rng(seed * 1'000'003 + i);
  key->global = SyntheticGlobal(static_cast<int>(key->global.size()), rng);
  return key;
}

// Four views per instance: view id -> instance id / 4 + 1.
std::unique_ptr<Recognizer> Make(const Views& v, size_t n,
                                 const ScaleOptions& o) {
  auto rec = std::move(Recognizer::Create(o.config)).value();
  if (!CompactViews()) return rec;
  // Compact views: the verified views' keys are decoded from the blobs on
  // demand, as iomd's loader decodes the store's.
  const uint64_t seed = o.config.seed;
  rec->SetViewLoader(
      [&v, n, seed](int64_t instance) -> StatusOr<std::vector<LoadedKeyView>> {
        std::vector<LoadedKeyView> out;
        for (int64_t id = std::max<int64_t>(1, (instance - 1) * 4);
             id < instance * 4 && id <= static_cast<int64_t>(n); ++id) {
          if (id / 4 + 1 != instance) continue;
          IOM_ASSIGN_OR_RETURN(KeyView key, StoredKey(v, id, seed));
          out.push_back({id, std::move(key)});
        }
        return out;
      },
      o.view_cache_bytes);
  return rec;
}

// What iomd's start does per stored view: decode the blob, AddView.
double AddAll(Recognizer& rec, const Views& v, size_t n, uint64_t seed,
              double* last_tenth_per_s) {
  const auto t0 = WallClock::now();
  auto tenth = t0;
  for (size_t i = 0; i < n; ++i) {
    if (i == n - n / 10) tenth = WallClock::now();
    const int64_t id = static_cast<int64_t>(i) + 1;
    StatusOr<KeyView> key = StoredKey(v, id, seed);
    if (!key.ok()) continue;
    (void)rec.AddView(id / 4 + 1, id, *key);
  }
  const auto t1 = WallClock::now();
  if (last_tenth_per_s != nullptr) {
    *last_tenth_per_s = (n / 10) / std::max(1e-9, Seconds(tenth, t1));
  }
  return Seconds(t0, t1);
}

void Recall(const Recognizer& rec, const Views& v, int samples, ScaleRow* row) {
  std::vector<double> ms;
  for (int i = 0; i < samples; ++i) {
    const KeyView& q = v.queries[i % v.queries.size()];
    const auto a = WallClock::now();
    (void)rec.Recognize(q);
    ms.push_back(Seconds(a, WallClock::now()) * 1000);
  }
  row->recall_p50_ms = Percentile(ms, 50);
  row->recall_p99_ms = Percentile(ms, 99);
}

ScaleRow RunSize(const Views& v, size_t n, const ScaleOptions& o) {
  ScaleRow row;
  row.views = n;
  const std::string path = o.dir + "/recog-index";
  malloc_trim(0);
  const double rss0 = RssMb();
  {
    // Start without a saved index: every view into the exact scan, then
    // the graph (iomd builds it in the background, not ready meanwhile).
    auto rec = Make(v, n, o);
    rec->DeferIndexGraph();
    const auto t0 = WallClock::now();
    const std::clock_t c0 = std::clock();
    AddAll(*rec, v, n, o.config.seed, &row.ingest_per_s);
    const auto t1 = WallClock::now();
    (void)rec->BuildIndexGraph();
    row.graph_build_s = Seconds(t1, WallClock::now());
    row.rebuild_s = Seconds(t0, WallClock::now());
    row.rebuild_cpu_s = double(std::clock() - c0) / CLOCKS_PER_SEC;
    row.rss_mb = RssMb() - rss0;
    row.index_mb = rec->IndexMemoryBytes() / double(1 << 20);
    const auto s0 = WallClock::now();
    Status saved = rec->SaveIndex(path, n);
    row.save_s = Seconds(s0, WallClock::now());
    if (!saved.ok()) row.note = saved.ToString();
    std::fprintf(stderr, "  scale %zu: rebuilt in %.1f s, saved in %.1f s\n", n,
                 row.rebuild_s, row.save_s);
  }
  // The stored blobs' CRC trailers (untimed: iomd reads them from the
  // store).
  std::vector<uint32_t> crcs;
  if (CompactViews()) {
    crcs.resize(n);
    for (size_t i = 0; i < n; ++i) {
      StatusOr<KeyView> key =
          StoredKey(v, static_cast<int64_t>(i) + 1, o.config.seed);
      if (key.ok()) crcs[i] = KeyViewBlobCrc(EncodeKeyView(*key));
    }
  }
  malloc_trim(0);
  {
    // Start with the saved index (as iomd: load, add the stored views,
    // replay).
    auto rec = Make(v, n, o);
    const auto t0 = WallClock::now();
    const std::clock_t c0 = std::clock();
    Status loaded = rec->LoadIndex(path, n);
    row.load_file_s = Seconds(t0, WallClock::now());
    if (CompactViews() && loaded.ok()) {
      // The save holds the compact views: iomd reads each stored blob's
      // CRC trailer and decodes none (HoldsStoredView); the store scan
      // itself is not in this figure.
      for (size_t i = 0; i < n; ++i) {
        const int64_t id = static_cast<int64_t>(i) + 1;
        if (!rec->HoldsStoredView(id / 4 + 1, id, crcs[i])) {
          row.note = "view " + std::to_string(id) + " not in the save";
        }
      }
    } else {
      AddAll(*rec, v, n, o.config.seed, nullptr);
    }
    (void)rec->FinishIndexLoad();
    row.rss_saved_mb = RssMb() - rss0;
    row.ready_saved_s = Seconds(t0, WallClock::now());
    row.ready_saved_cpu_s = double(std::clock() - c0) / CLOCKS_PER_SEC;
    if (!loaded.ok()) row.note = loaded.ToString();
    Recall(*rec, v, o.recall_samples, &row);
  }
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(o.dir, ec)) {
    std::filesystem::remove(e.path(), ec);
  }
  return row;
}

}  // namespace

std::vector<ScaleRow> RunScale(const Coil& coil, const ScaleOptions& o_in) {
  ScaleOptions o = o_in;
  if (o.dir.empty()) {
    o.dir = (std::filesystem::temp_directory_path() /
             ("iom-scale-" + std::to_string(::getpid())))
                .string();
  }
  std::filesystem::create_directories(o.dir);
  auto proto = std::move(Recognizer::Create(o.config)).value();
  const Views v = MakeViews(*proto, coil);
  size_t blob_bytes = 0;
  for (const std::string& b : v.blobs) blob_bytes += b.size();
  double per_view_mb = (blob_bytes / double(v.blobs.size())) * 1.6 / (1 << 20);
  std::vector<ScaleRow> rows;
  for (size_t n : o.sizes) {
    // Two recognizers never coexist, but the save needs headroom: skip a
    // size whose estimate (blob size x 1.6, measured at 10^4) does not fit.
    if (n * per_view_mb > AvailableMb() * 0.8) {
      ScaleRow skipped;
      skipped.views = n;
      skipped.skipped = true;
      skipped.note = "needs ~" + std::to_string(int(n * per_view_mb)) +
                     " MB, " + std::to_string(int(AvailableMb())) +
                     " MB available";
      rows.push_back(skipped);
      continue;
    }
    rows.push_back(RunSize(v, n, o));
    if (rows.back().rss_mb > 0) {
      // Measured beats the blob-size guess (compact views hold far less).
      per_view_mb = rows.back().rss_mb / n;
    }
  }
  std::filesystem::remove_all(o.dir);
  return rows;
}

void PrintScale(const std::vector<ScaleRow>& rows, nlohmann::json* json) {
  std::printf(
      "\n## Scale (one thread; wall s, process CPU s in brackets; "
      "docs/recognition.md#scale)\n\n| views | RSS MB | RSS MB after saved "
      "start | index MB (estimate) | ingest views/s (last 10%%) | start, no "
      "saved index | "
      "of which graph build | save s | start, saved index | of which file "
      "load | recall p50 ms | recall p99 ms | note "
      "|\n|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const ScaleRow& r : rows) {
    if (r.skipped) {
      std::printf("| %zu |%s not run: %s |\n", r.views,
                  " - | - | - | - | - | - | - | - | - | - | - |",
                  r.note.c_str());
    } else {
      std::printf(
          "| %zu | %.0f | %.0f | %.0f | %.0f | %.1f (%.1f) | %.1f | %.2f | "
          "%.1f (%.1f) | %.2f | %.1f | %.1f | %s |\n",
          r.views, r.rss_mb, r.rss_saved_mb, r.index_mb, r.ingest_per_s,
          r.rebuild_s, r.rebuild_cpu_s, r.graph_build_s, r.save_s,
          r.ready_saved_s, r.ready_saved_cpu_s, r.load_file_s, r.recall_p50_ms,
          r.recall_p99_ms, r.note.c_str());
    }
    (*json)["scale"].push_back({{"views", r.views},
                                {"skipped", r.skipped},
                                {"rss_mb", r.rss_mb},
                                {"rss_saved_mb", r.rss_saved_mb},
                                {"index_mb", r.index_mb},
                                {"ingest_per_s", r.ingest_per_s},
                                {"start_rebuild_s", r.rebuild_s},
                                {"start_rebuild_cpu_s", r.rebuild_cpu_s},
                                {"graph_build_s", r.graph_build_s},
                                {"save_s", r.save_s},
                                {"start_saved_s", r.ready_saved_s},
                                {"start_saved_cpu_s", r.ready_saved_cpu_s},
                                {"load_file_s", r.load_file_s},
                                {"recall_p50_ms", r.recall_p50_ms},
                                {"recall_p99_ms", r.recall_p99_ms},
                                {"note", r.note}});
  }
}

}  // namespace iom::recog::bench
