#include "bench/recog/latency.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

#include "bench/recog/gallery.h"
#include "bench/recog/metrics.h"
#include "server/recog/index.h"

namespace iom::recog::bench {
namespace {

PrepareOptions JpegOption(bool key_view_jpeg) {
  PrepareOptions o;
  o.key_view_jpeg = key_view_jpeg;
  return o;
}

// The machine is shared (builds and tests of other components run
// beside the benchmark), so wall time mostly measures the queue for a core.
// Latencies are therefore this thread's CPU time: what one request costs
// on one core. Wall time is kept for the index build.
struct Clock {
  using time_point = double;  // milliseconds
  static time_point now() {
    timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return ts.tv_sec * 1e3 + ts.tv_nsec / 1e6;
  }
};
using WallClock = std::chrono::steady_clock;

double Ms(Clock::time_point a, Clock::time_point b) { return b - a; }

// Camera-like 640×480 JPEG frames: COIL objects on cluttered scenes.
std::vector<std::string> Frames(const Coil& coil, int n) {
  std::vector<std::string> out;
  int i = 0;
  while (static_cast<int>(out.size()) < n) {
    for (const auto& [obj, views] : coil.objects) {
      if (static_cast<int>(out.size()) >= n) break;
      const cv::Mat& img = views.begin()->second;
      out.push_back(MakeFrame(img, Variant::kClutter, 777 + 31 * i++,
                              cv::Size(640, 480)));
    }
  }
  return out;
}

// The same scenes as a 1920x1080 camera would send them.
std::vector<std::string> LargeFrames(const Coil& coil, int n) {
  std::vector<std::string> out;
  for (const std::string& small : Frames(coil, n)) {
    const cv::Mat buf(1, static_cast<int>(small.size()), CV_8U,
                      const_cast<char*>(small.data()));
    cv::Mat img = cv::imdecode(buf, cv::IMREAD_COLOR), big;
    cv::resize(img, big, cv::Size(1920, 1080), 0, 0, cv::INTER_CUBIC);
    std::vector<uchar> jpeg;
    cv::imencode(".jpg", big, jpeg, {cv::IMWRITE_JPEG_QUALITY, 90});
    out.emplace_back(jpeg.begin(), jpeg.end());
  }
  return out;
}

LatencyRow Row(std::string what, size_t stored, std::string index,
               const std::vector<double>& ms) {
  return {std::move(what),
          stored,
          std::move(index),
          static_cast<int>(ms.size()),
          Percentile(ms, 50),
          Percentile(ms, 99),
          -1,
          ""};
}

struct StageTimes {
  std::vector<double> total, decode, qr, key, jpeg;
  int decoder_frames = 0;  // frames where the QR decoder ran
};

void AddSample(const PreparedImage& p, double total_ms, StageTimes* t) {
  t->total.push_back(total_ms);
  t->decode.push_back(p.trace.decode_ms);
  t->qr.push_back(p.trace.qr_ms);
  t->key.push_back(p.trace.key_ms);
  t->jpeg.push_back(p.trace.jpeg_ms);
  if (p.trace.qr_decodes > 0) ++t->decoder_frames;
}

// Each frame is prepared with every option in turn (kAlways on every fifth
// frame: it decodes every frame), so load on the shared machine affects
// them alike.
std::vector<StageTimes> TimePrepare(
    const Recognizer& rec, const std::vector<std::string>& frames, int samples,
    const std::vector<PrepareOptions>& options) {
  std::vector<StageTimes> t(options.size());
  for (int i = 0; i < samples; ++i) {
    const std::string& f = frames[i % frames.size()];
    for (size_t k = 0; k < options.size(); ++k) {
      if (options[k].qr == QrMode::kAlways && i % 5 != 0) continue;
      const auto t0 = Clock::now();
      auto p = rec.Prepare(f, options[k]);
      const auto t1 = Clock::now();
      if (p.ok()) AddSample(*p, Ms(t0, t1), &t[k]);
    }
  }
  return t;
}

// Key time with each QR mode, then its stages (CPU time of this thread).
std::vector<LatencyRow> KeyLatency(const Recognizer& rec,
                                   const std::vector<std::string>& frames,
                                   const std::string& size, int samples) {
  std::vector<PrepareOptions> options;
  for (QrMode mode : {QrMode::kNever, QrMode::kAuto, QrMode::kAlways}) {
    options.push_back(PrepareOptions{.key_view_jpeg = false, .qr = mode});
  }
  options.push_back(PrepareOptions{.key_view_jpeg = true, .qr = QrMode::kAuto});
  // Warm-up: first calls pay for page faults and lazy OpenCV set-up.
  (void)TimePrepare(rec, frames, static_cast<int>(frames.size()), {options[0]});
  const std::vector<StageTimes> t = TimePrepare(rec, frames, samples, options);
  std::vector<LatencyRow> rows;
  for (size_t k = 0; k < 3; ++k) {
    const std::string m(QrModeName(*options[k].qr));
    LatencyRow r =
        Row("key, QR " + m + " (" + size + " jpeg)", 0, "-", t[k].total);
    r.extra = t[k].total.empty() ? 0
                                 : static_cast<double>(t[k].decoder_frames) /
                                       t[k].total.size();
    r.extra_name = "decoder-ran share";
    rows.push_back(r);
    rows.push_back(Row("  decode", 0, "-", t[k].decode));
    rows.push_back(Row("  QR " + m, 0, "-", t[k].qr));
    rows.push_back(Row("  colour + ORB", 0, "-", t[k].key));
  }
  rows.push_back(
      Row("key + key-view jpeg, QR auto (" + size + ")", 0, "-", t[3].total));
  rows.push_back(Row("  key-view jpeg encode", 0, "-", t[3].jpeg));
  return rows;
}

// Decoding a large camera frame in full versus at the reduction Prepare
// picks (IMREAD_REDUCED_COLOR_2 for 1920x1080 and a 640-px key).
std::vector<LatencyRow> DecodeLatency(const std::string& jpeg, int samples) {
  std::vector<double> full, reduced;
  const cv::Mat buf(1, static_cast<int>(jpeg.size()), CV_8U,
                    const_cast<char*>(jpeg.data()));
  for (int i = 0; i < samples; ++i) {
    const auto t0 = Clock::now();
    const cv::Mat a = cv::imdecode(buf, cv::IMREAD_COLOR);
    const auto t1 = Clock::now();
    const cv::Mat b = cv::imdecode(buf, cv::IMREAD_REDUCED_COLOR_2);
    const auto t2 = Clock::now();
    if (a.empty() || b.empty()) continue;
    full.push_back(Ms(t0, t1));
    reduced.push_back(Ms(t1, t2));
  }
  return {Row("decode 1920x1080 jpeg, full", 0, "-", full),
          Row("decode 1920x1080 jpeg, reduced 1/2", 0, "-", reduced)};
}

// A recognizer holding `n` views: the real keys of `frames` under random
// global descriptors (their local features are what verification costs).
std::unique_ptr<Recognizer> Populate(const RecognizerConfig& config,
                                     const std::vector<KeyView>& pool,
                                     size_t n) {
  auto rec = MakeRecognizer(config);
  std::mt19937_64 rng(config.seed);
  for (size_t i = 0; i < n; ++i) {
    KeyView k = pool[i % pool.size()];
    k.global = SyntheticGlobal(static_cast<int>(k.global.size()), rng);
    (void)AddStoredView(*rec, static_cast<int64_t>(i) + 1000,
                        static_cast<int64_t>(i) + 1000, k);
  }
  return rec;
}

// Index search alone at size n: graph build time, p50/p99 and recall@10
// against the exact answer.
std::vector<LatencyRow> IndexLatency(size_t n, int dim, int samples,
                                     const RecognizerConfig& config) {
  IndexConfig ic{
      .dim = dim, .hnsw_min_size = config.hnsw_min_views, .seed = config.seed};
  DescriptorIndex graph(ic);
  ic.hnsw_min_size = n + 1;  // never switches: the exact reference
  DescriptorIndex exact(ic);
  std::mt19937_64 rng(config.seed + 1);
  std::vector<std::vector<float>> data(n);
  for (size_t i = 0; i < n; ++i) data[i] = SyntheticGlobal(dim, rng);
  const auto t0 = WallClock::now();
  for (size_t i = 0; i < n; ++i) (void)graph.Add(i, data[i]);
  const double build_s =
      std::chrono::duration<double>(WallClock::now() - t0).count();
  for (size_t i = 0; i < n; ++i) (void)exact.Add(i, data[i]);
  std::vector<double> g_ms, e_ms;
  double found = 0;
  for (int i = 0; i < samples; ++i) {
    const std::vector<float> q = SyntheticGlobal(dim, rng);
    auto a = Clock::now();
    const auto approx = graph.Search(q, 16);
    auto b = Clock::now();
    const auto truth = exact.Search(q, 10);
    auto c = Clock::now();
    g_ms.push_back(Ms(a, b));
    e_ms.push_back(Ms(b, c));
    for (const Neighbour& t : truth) {
      for (size_t j = 0; j < std::min<size_t>(10, approx.size()); ++j) {
        if (approx[j].label == t.label) found += 1;
      }
    }
  }
  LatencyRow g = Row("index search (k=16)", n,
                     graph.using_hnsw() ? "hnsw" : "exact", g_ms);
  g.extra = found / (10.0 * samples);
  g.extra_name = "recall@10";
  LatencyRow build = g;
  build.what = "index build (wall)";
  build.samples = 1;
  build.p50_ms = build.p99_ms = build_s * 1000;
  build.extra = -1;
  return {g, Row("index search (k=10)", n, "exact", e_ms), build};
}

}  // namespace

// A sparse non-negative unit vector, like a colour histogram of a few
// dominant colours, so similarities spread as on real keys.
std::vector<float> SyntheticGlobal(int dim, std::mt19937_64& rng) {
  std::vector<float> v(dim, 0.0f);
  std::uniform_int_distribution<int> bin(0, dim - 1);
  std::exponential_distribution<float> mass(1.0f);
  for (int i = 0; i < 8; ++i) v[bin(rng)] += mass(rng);
  double n = 0;
  for (float& x : v) {
    x = std::sqrt(x);
    n += double{x} * x;
  }
  for (float& x : v) x = static_cast<float>(x / std::sqrt(n));
  return v;
}

std::vector<LatencyRow> RunLatency(const Coil& coil, const LatencyOptions& o) {
  std::vector<LatencyRow> rows;
  auto rec = std::move(Recognizer::Create(o.config)).value();
  const std::vector<std::string> frames = Frames(coil, 64);
  for (LatencyRow& r : KeyLatency(*rec, frames, "640x480", o.samples)) {
    rows.push_back(r);
  }
  const std::vector<std::string> large = LargeFrames(coil, 8);
  for (LatencyRow& r : KeyLatency(*rec, large, "1920x1080", o.samples / 4)) {
    if (r.what.find("QR auto") != std::string::npos ||
        r.what.find("QR never") != std::string::npos) {
      rows.push_back(r);
    }
  }
  for (LatencyRow& r : DecodeLatency(large[0], o.samples / 4)) {
    rows.push_back(r);
  }
  std::vector<KeyView> pool;
  for (const std::string& f : frames) {
    auto p = rec->Prepare(f, JpegOption(false));
    if (p.ok()) pool.push_back(std::move(p->key));
  }
  for (size_t n : o.recall_sizes) {
    auto store = Populate(o.config, pool, n);
    std::vector<double> recall_ms, search_ms;
    for (int i = 0; i < o.samples; ++i) {
      const std::string& f = frames[(i * 7) % frames.size()];
      auto t0 = Clock::now();
      auto p = store->Prepare(f, JpegOption(false));
      auto t1 = Clock::now();
      if (!p.ok()) continue;
      const Recognition r = store->Recognize(p->key);
      auto t2 = Clock::now();
      recall_ms.push_back(Ms(t0, t2));
      search_ms.push_back(Ms(t1, t2));
    }
    const std::string index = n >= o.config.hnsw_min_views ? "hnsw" : "exact";
    rows.push_back(Row("recall (key+search+verify)", n, index, recall_ms));
    rows.push_back(Row("  search+verify only", n, index, search_ms));
    std::fprintf(stderr, "  recall at %zu: done\n", n);
  }
  const int dim = pool.empty() ? 72 : static_cast<int>(pool[0].global.size());
  for (LatencyRow& r : IndexLatency(o.index_size, dim, o.samples, o.config)) {
    rows.push_back(r);
  }
  return rows;
}

}  // namespace iom::recog::bench
