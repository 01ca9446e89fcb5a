// iom-recog-bench: recognition accuracy (COIL, clean and cluttered, HSV
// histogram baseline beside the built-in key) and latency.
//
//   iom-recog-bench [--data DIR] [--quick] [--out results.json]
//                   [--local orb|sift|akaze|none] [--calibrate]
//
// Prints markdown tables on stdout (progress on stderr) and writes the same
// figures as JSON with --out.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "bench/recog/accuracy.h"
#include "bench/recog/latency.h"

namespace iom::recog::bench {
namespace {

const char* const kMethods[] = {"hsv-hist", "iom", "iom-global", "iom-local"};

LocalFeatureKind ParseKind(const std::string& s) {
  if (s == "sift") return LocalFeatureKind::kSift;
  if (s == "akaze") return LocalFeatureKind::kAkaze;
  if (s == "none") return LocalFeatureKind::kNone;
  return LocalFeatureKind::kOrb;
}

void PrintAccuracy(const AccuracyResult& r, const AccuracyOptions& o,
                   nlohmann::json* json) {
  std::printf(
      "\n## Accuracy (top-1 / accepted at zero false accepts), %d queries\n",
      r.queries);
  for (Variant v : o.variants) {
    std::printf("\n### %s\n\n| offset |", VariantName(v));
    for (const char* m : kMethods) std::printf(" %s |", m);
    std::printf(" iom @thr %.2f (accepted, false) |\n|---|",
                o.config.accept_threshold);
    for (size_t i = 0; i <= std::size(kMethods); ++i) std::printf("---|");
    std::printf("\n");
    std::map<std::string, std::vector<OffsetStats>> stats;
    for (const char* m : kMethods) {
      stats[m] =
          Summarize(r.methods.at(m).outcomes.at(v), o.config.accept_threshold);
    }
    for (size_t row = 0; row < stats["iom"].size(); ++row) {
      const int off = stats["iom"][row].offset;
      std::printf(off < 0 ? "| all |" : "| ±%d° |", off);
      for (const char* m : kMethods) {
        const OffsetStats& s = stats[m][row];
        std::printf(" %.2f / %.2f |", s.top1, s.accepted_at_zero_fa);
        (*json)["accuracy"][VariantName(v)][m].push_back(
            {{"offset", off},
             {"known", s.known},
             {"unknown", s.unknown},
             {"top1", s.top1},
             {"accepted_at_zero_fa", s.accepted_at_zero_fa},
             {"accepted_at_threshold", s.accepted_at_threshold},
             {"false_accepts_at_threshold", s.false_accepts_at_threshold}});
      }
      const OffsetStats& s = stats["iom"][row];
      std::printf(" %.2f, %d |\n", s.accepted_at_threshold,
                  s.false_accepts_at_threshold);
    }
  }
}

double Fused(const Logistic& f, const PairSample& p) {
  const double z =
      f.bias + f.w_global * p.global + f.w_inliers * std::log1p(p.inliers);
  return 1 / (1 + std::exp(-z));
}

// Fits the score model on every (query, registered object) pair, then
// sweeps the accept threshold over the top-1 decisions it implies.
void Calibrate(const AccuracyResult& r, const RecognizerConfig& c,
               nlohmann::json* json) {
  const Logistic fit = FitLogistic(r.pairs);
  std::printf(
      "\n## Calibration (%zu pairs)\n\nfitted: bias %.3f, w_global %.3f, "
      "w_inliers %.3f (configured: %.3f, %.3f, %.3f)\n\n| threshold | "
      "known accepted | false accepts | of queries |\n|---|---|---|---|\n",
      r.pairs.size(), fit.bias, fit.w_global, fit.w_inliers, c.score.bias,
      c.score.w_global, c.score.w_inliers);
  std::map<int, std::pair<double, bool>> top;  // query -> (score, right)
  std::map<int, bool> known;
  for (const PairSample& p : r.pairs) {
    const double s = Fused(fit, p);
    known[p.query] = p.known;
    auto it = top.find(p.query);
    if (it == top.end() || s > it->second.first) top[p.query] = {s, p.same};
  }
  int n_known = 0;
  for (const auto& [q, k] : known) n_known += k;
  for (double t : {0.5, 0.6, 0.7, 0.8, 0.85, 0.9, 0.95, 0.98, 0.99}) {
    int accepted = 0, false_accepts = 0;
    for (const auto& [q, st] : top) {
      if (st.first < t) continue;
      (st.second ? accepted : false_accepts) += 1;
    }
    std::printf("| %.2f | %.3f | %d | %zu |\n", t,
                static_cast<double>(accepted) / std::max(1, n_known),
                false_accepts, top.size());
    (*json)["calibration"]["sweep"].push_back(
        {{"threshold", t},
         {"known_accepted", accepted},
         {"false_accepts", false_accepts}});
  }
  (*json)["calibration"]["model"] = {{"bias", fit.bias},
                                     {"w_global", fit.w_global},
                                     {"w_inliers", fit.w_inliers}};
}

void PrintLatency(const std::vector<LatencyRow>& rows, nlohmann::json* json) {
  std::printf(
      "\n## Latency (CPU time of the one benchmark thread)\n\n| what | stored "
      "| index | n | p50 ms | "
      "p99 ms | note |\n|---|---|---|---|---|---|---|\n");
  for (const LatencyRow& r : rows) {
    std::string note;
    if (r.extra >= 0)
      note = r.extra_name + " " + std::to_string(r.extra).substr(0, 5);
    std::printf("| %s | %zu | %s | %d | %.2f | %.2f | %s |\n", r.what.c_str(),
                r.stored, r.index.c_str(), r.samples, r.p50_ms, r.p99_ms,
                note.c_str());
    (*json)["latency"].push_back(
        {{"what", r.what},
         {"stored", r.stored},
         {"index", r.index},
         {"samples", r.samples},
         {"p50_ms", r.p50_ms},
         {"p99_ms", r.p99_ms},
         {r.extra_name.empty() ? "extra" : r.extra_name, r.extra}});
  }
}

}  // namespace
}  // namespace iom::recog::bench

int main(int argc, char** argv) {
  using namespace iom::recog;
  using namespace iom::recog::bench;
  CLI::App app{"IOM recognition benchmark"};
  std::string data = std::string(IOM_SOURCE_DIR) + "/../shared/data/coil-dev";
  std::string out, local = "orb", onnx;
  std::string variants = "clean,light,clutter,clutter+light";
  bool quick = false, calibrate = false, no_accuracy = false,
       no_latency = false;
  int threads = 1, max_features = 0;
  app.add_option("--data", data, "COIL directory (objN__DEG.png)");
  app.add_option("--out", out, "write results as JSON here");
  app.add_flag("--quick", quick, "small run (well under a minute)");
  app.add_option("--local", local, "local features: orb, sift, akaze, none");
  app.add_option("--max-features", max_features, "local features per view");
  app.add_option("--onnx", onnx, "ONNX embedder model");
  app.add_option("--variants", variants, "comma-separated variants to run");
  app.add_flag("--calibrate", calibrate, "fit the score model, print it");
  app.add_flag("--no-accuracy", no_accuracy, "skip the accuracy part");
  app.add_flag("--no-latency", no_latency, "skip the latency part");
  app.add_option("--threads", threads, "OpenCV threads (default 1 = one core)");
  size_t index_size = 0;
  app.add_option("--index-size", index_size,
                 "vectors for the index-search row (default 10^6, quick 10^5)");
  CLI11_PARSE(app, argc, argv);
  cv::setNumThreads(threads);
  std::setvbuf(stdout, nullptr, _IOLBF, 0);  // tables appear as they finish

  RecognizerConfig config;
  config.key.local_kind = ParseKind(local);
  if (max_features > 0) config.key.max_features = max_features;
  config.onnx_model_path = onnx;
  if (auto r = Recognizer::Create(config); !r.ok()) {
    std::fprintf(stderr, "%s\n", r.status().ToString().c_str());
    return 2;
  }
  Coil coil;
  std::string error;
  if (!LoadCoil(data, &coil, &error)) {
    std::fprintf(stderr, "%s (use --data)\n", error.c_str());
    return 2;
  }
  nlohmann::json json = {{"local", local},
                         {"quick", quick},
                         {"accept_threshold", config.accept_threshold},
                         {"objects", coil.objects.size()}};
  std::printf("# iom-recog-bench: %zu objects, local features %s%s\n",
              coil.objects.size(), local.c_str(), quick ? ", quick" : "");
  if (!no_accuracy) {
    AccuracyOptions ao;
    ao.config = config;
    if (!quick) ao.bases = {0, 90, 180, 270};
    ao.variants.clear();
    for (Variant v : {Variant::kClean, Variant::kLight, Variant::kClutter,
                      Variant::kClutterLight}) {
      const std::string name = VariantName(v);
      if (("," + variants + ",").find("," + name + ",") != std::string::npos) {
        ao.variants.push_back(v);
      }
    }
    const AccuracyResult r = RunAccuracy(coil, ao);
    PrintAccuracy(r, ao, &json);
    if (calibrate) Calibrate(r, config, &json);
  }
  if (!no_latency) {
    LatencyOptions lo;
    lo.config = config;
    if (quick) {
      lo.recall_sizes = {1000, 10000};
      lo.index_size = 100000;
      lo.samples = 100;
    }
    if (index_size > 0) lo.index_size = index_size;
    PrintLatency(RunLatency(coil, lo), &json);
  }
  if (!out.empty()) std::ofstream(out) << json.dump(2) << "\n";
  return 0;
}
