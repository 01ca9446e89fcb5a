// iom-recog-bench: recognition accuracy (COIL, clean and cluttered, HSV
// histogram baseline beside the built-in key) and latency.
//
//   iom-recog-bench [--data DIR] [--quick] [--out results.json]
//                   [--local orb|sift|akaze|none] [--calibrate]
//                   [--legacy-model] [--variants clean,light,...]
//
// Prints markdown tables on stdout (progress on stderr) and writes the same
// figures as JSON with --out.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "bench/recog/accuracy.h"
#include "bench/recog/gallery.h"
#include "bench/recog/latency.h"
#include "bench/recog/scale.h"
#include "bench/recog/sim.h"

namespace iom::recog::bench {
namespace {

LocalFeatureKind ParseKind(const std::string& s) {
  if (s == "sift") return LocalFeatureKind::kSift;
  if (s == "akaze") return LocalFeatureKind::kAkaze;
  if (s == "none") return LocalFeatureKind::kNone;
  return LocalFeatureKind::kOrb;
}

void PrintCells(const std::vector<OffsetStats>& iom,
                const std::vector<OffsetStats>* hist, const char* variant,
                const char* key, nlohmann::json* json) {
  std::printf(hist ? "| offset | hsv-hist top-1 / oracle | iom top-1 |"
                   : "| offset | top-1 |");
  std::printf(
      " known accepted and right | false accepts (unknown) | wrong "
      "instance (known) |\n|---|---|---|---|---|%s\n",
      hist ? "---|" : "");
  for (size_t row = 0; row < iom.size(); ++row) {
    const OffsetStats& s = iom[row];
    std::printf(s.offset < 0 ? "| all |" : "| ±%d° |", s.offset);
    if (hist) {
      std::printf(" %.2f / %.2f |", (*hist)[row].top1,
                  (*hist)[row].accepted_at_zero_fa);
    }
    std::printf(" %.2f | %.2f | %.3f (%d/%d) | %.3f (%d/%d) |\n", s.top1,
                s.accepted_right, s.false_accepts, s.false_accept_count,
                s.unknown, s.wrong_instance, s.wrong_instance_count, s.known);
    nlohmann::json cell = {{"offset", s.offset},
                           {"known", s.known},
                           {"unknown", s.unknown},
                           {"top1", s.top1},
                           {"accepted_right", s.accepted_right},
                           {"false_accepts", s.false_accepts},
                           {"wrong_instance", s.wrong_instance}};
    if (hist) {
      cell["hsv_top1"] = (*hist)[row].top1;
      cell["hsv_oracle"] = (*hist)[row].accepted_at_zero_fa;
    }
    (*json)[key][variant].push_back(cell);
  }
}

void PrintAccuracy(const AccuracyResult& r, const AccuracyOptions& o,
                   nlohmann::json* json) {
  const ScoreModel& m = o.config.score;
  std::printf(
      "\n## Accuracy at the configured decision, %d queries\n\nthreshold "
      "%.3f; pair: bias %.3f, w_global %.3f, w_hue %.3f, "
      "w_inliers %.3f, w_area %.3f; accept: bias %.3f, pair %.3f, margin "
      "%.3f, hue margin %.3f, rival %.3f; rules: "
      "verified %d, colour %.2f margin %.2f\n",
      r.queries, o.config.accept_threshold, m.bias, m.w_global, m.w_hue,
      m.w_inliers, m.w_area, m.accept_bias, m.accept_pair, m.accept_margin,
      m.accept_hue_margin, m.accept_rival, m.verified_inliers, m.colour_min,
      m.colour_margin);
  for (Variant v : o.variants) {
    std::printf("\n### %s\n\n", VariantName(v));
    const std::vector<OffsetStats> iom =
        Summarize(r.methods.at("iom").outcomes.at(v));
    const std::vector<OffsetStats> hist =
        Summarize(r.methods.at("hsv-hist").outcomes.at(v));
    PrintCells(iom, &hist, VariantName(v), "accuracy", json);
  }
}

void PrintModel(const Calibration& c) {
  const ScoreModel& m = c.model;
  std::printf(
      "\nfitted on all objects (RecognizerConfig defaults):\n\n"
      "    bias = %.3f; w_global = %.3f; w_hue = %.3f;\n"
      "    w_inliers = %.3f; w_area = %.3f; accept_bias = %.3f;\n"
      "    accept_pair = %.3f; accept_margin = %.3f;\n"
      "    accept_hue_margin = %.3f;\n"
      "    accept_rival = %.3f; verified_inliers = %d; colour_min = %.2f;\n"
      "    colour_margin = %.2f; accept_threshold = %.3f;\n"
      "    shape_colour_min = %.2f; shape_min = %.2f; shape_margin = %.2f;\n",
      m.bias, m.w_global, m.w_hue, m.w_inliers, m.w_area, m.accept_bias,
      m.accept_pair, m.accept_margin, m.accept_hue_margin, m.accept_rival,
      m.verified_inliers, m.colour_min, m.colour_margin, c.threshold,
      m.shape_colour_min, m.shape_min, m.shape_margin);
}

// The evidence a previous --calibrate --out wrote ("evidence"), so the
// decision can be refitted without recomputing keys and verifications.
std::vector<QueryEvidence> LoadEvidence(const std::string& path) {
  std::vector<QueryEvidence> ev;
  std::ifstream in(path);
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  if (!j.is_object() || !j.contains("evidence")) return ev;
  for (const nlohmann::json& q : j["evidence"]) {
    QueryEvidence e{.variant = q["variant"],
                    .base = q["base"],
                    .object = q["object"],
                    .offset = q["offset"],
                    .candidates = {}};
    for (const nlohmann::json& c : q["candidates"]) {
      Candidate k;
      k.instance_id = c[0];
      k.global_similarity = c[1];
      k.inliers = c[2];
      k.inlier_area = c[3];
      k.hue_similarity = c[4];
      k.distinct_inliers = c[5];
      if (c.size() > 6) k.weak_inliers = c[6];
      if (c.size() > 7) k.coverage = c[7];
      if (c.size() > 8) k.shape_similarity = c[8];
      e.candidates.push_back(k);
    }
    ev.push_back(std::move(e));
  }
  return ev;
}

// Fits the decision on this run's frames (or on saved evidence) with
// objects held out and prints the model, its threshold and what it does on
// objects it never saw.
void RunCalibration(const Coil& coil, const AccuracyOptions& o,
                    const std::string& evidence_in, bool shape_rule,
                    nlohmann::json* json) {
  const std::vector<QueryEvidence> ev = evidence_in.empty()
                                            ? CollectEvidence(coil, o)
                                            : LoadEvidence(evidence_in);
  if (ev.empty()) {
    std::fprintf(stderr, "no evidence (--evidence %s)\n", evidence_in.c_str());
    return;
  }
  CalibrateOptions co;
  co.start = o.config.score;
  co.shape_rule = shape_rule;
  const Calibration c = Calibrate(ev, co);
  for (const QueryEvidence& q : ev) {
    nlohmann::json cands = nlohmann::json::array();
    for (const Candidate& k : q.candidates) {
      cands.push_back({k.instance_id, k.global_similarity, k.inliers,
                       k.inlier_area, k.hue_similarity, k.distinct_inliers,
                       k.weak_inliers, k.coverage, k.shape_similarity});
    }
    (*json)["evidence"].push_back({{"variant", q.variant},
                                   {"base", q.base},
                                   {"object", q.object},
                                   {"offset", q.offset},
                                   {"candidates", cands}});
  }
  std::printf("\n## Calibration (%zu query frames, objects held out)\n",
              ev.size());
  PrintModel(c);
  for (Variant v : o.variants) {
    std::printf("\n### held out: %s\n\n", VariantName(v));
    PrintCells(Summarize(c.held_out.at(static_cast<int>(v))), nullptr,
               VariantName(v), "calibration_held_out", json);
  }
  const ScoreModel& m = c.model;
  (*json)["calibration"]["model"] = {{"bias", m.bias},
                                     {"w_global", m.w_global},
                                     {"w_inliers", m.w_inliers},
                                     {"w_area", m.w_area},
                                     {"accept_bias", m.accept_bias},
                                     {"accept_pair", m.accept_pair},
                                     {"accept_margin", m.accept_margin},
                                     {"accept_hue_margin", m.accept_hue_margin},
                                     {"w_hue", m.w_hue},
                                     {"verified_inliers", m.verified_inliers},
                                     {"colour_min", m.colour_min},
                                     {"colour_margin", m.colour_margin},
                                     {"accept_rival", m.accept_rival},
                                     {"accept_threshold", c.threshold}};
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

void PrintSim(const std::vector<SimTaskResult>& rows, const SimOptions& o,
              nlohmann::json* json) {
  std::printf(
      "\n## Rendered instances (robot/sim/render), difficulty %.2f, %d "
      "registered + %d unknown per task, seed %d\n\n| task | known: right "
      "| missed | wrong instance | unknown: false hits |\n|---|---|---|---|"
      "---|\n",
      o.difficulty, o.instances, o.unknown, o.seed);
  for (const SimTaskResult& r : rows) {
    std::printf("| %s | %d/%d | %d | %d | %d/%d |\n", r.task.c_str(), r.right,
                r.known, r.missed, r.wrong, r.false_hits, r.unknown);
    for (const std::string& why : r.false_hit_reasons) {
      std::fprintf(stderr, "  false hit (%s): %s\n", r.task.c_str(),
                   why.c_str());
    }
    (*json)["sim"].push_back({{"task", r.task},
                              {"known", r.known},
                              {"right", r.right},
                              {"missed", r.missed},
                              {"wrong", r.wrong},
                              {"unknown", r.unknown},
                              {"false_hits", r.false_hits}});
  }
}

}  // namespace
}  // namespace iom::recog::bench

int main(int argc, char** argv) {
  using namespace iom::recog;
  using namespace iom::recog::bench;
  CLI::App app{"IOM recognition benchmark"};
  std::string data = std::string(IOM_SOURCE_DIR) + "/../shared/data/coil-dev";
  std::string out, local = "orb", onnx, evidence_in;
  std::string variants = "clean,light,clutter,inplace,views3,clutter+region";
  bool quick = false, calibrate = false, no_accuracy = false,
       no_latency = false, legacy = false, sim = false, shape_cue = false;
  SimOptions so;
  int threads = 1, max_features = 0, verified_inliers = -1, after_decisive = -1;
  app.add_option("--data", data, "COIL directory (objN__DEG.png)");
  app.add_option("--out", out, "write results as JSON here");
  app.add_flag("--quick", quick, "small run (well under a minute)");
  app.add_option("--local", local, "local features: orb, sift, akaze, none");
  app.add_option("--max-features", max_features, "local features per view");
  app.add_option("--onnx", onnx, "ONNX embedder model");
  app.add_option("--variants", variants, "comma-separated variants to run");
  app.add_flag("--calibrate", calibrate,
               "fit the decision on these frames (objects held out), print "
               "the model, its threshold and held-out figures");
  app.add_option("--evidence", evidence_in,
                 "with --calibrate: refit on the evidence a previous "
                 "--calibrate --out wrote instead of recomputing it");
  app.add_flag("--legacy-model", legacy,
               "the decision shipped until 2026-12-16 (for before/after)");
  app.add_flag("--no-accuracy", no_accuracy, "skip the accuracy part");
  app.add_flag("--shape-cue", shape_cue,
               "compute the edge-orientation cue; --calibrate may then choose "
               "the second-cue rule (with --evidence: evidence that has it)");
  app.add_flag("--sim", sim,
               "also recognise the simulator's rendered instances");
  app.add_option("--sim-instances", so.instances, "registered per task");
  app.add_option("--sim-unknown", so.unknown, "unknown per task");
  app.add_option("--sim-difficulty", so.difficulty, "view difficulty 0..1");
  app.add_option("--sim-seed", so.seed, "appearance and view seed");
  app.add_option("--sim-dump", so.dump_dir,
                 "evidence CSV on stderr, false-hit frames here");
  app.add_flag("--no-latency", no_latency, "skip the latency part");
  app.add_option("--verified-inliers", verified_inliers,
                 "ScoreModel::verified_inliers (0: the verified rule off)");
  app.add_option("--verify-after-decisive", after_decisive,
                 "RecognizerConfig::verify_after_decisive");
  app.add_option("--threads", threads, "OpenCV threads (default 1 = one core)");
  size_t index_size = 0;
  app.add_option("--index-size", index_size,
                 "vectors for the index-search row (default 10^6, quick 10^5)");
  bool scale = false;
  std::vector<size_t> scale_sizes;
  app.add_flag("--scale", scale,
               "only the scale benchmark (docs/recognition.md#scale)");
  app.add_option("--scale-sizes", scale_sizes,
                 "views per scale run (default 10000 100000 1000000)")
      ->delimiter(',');
  bool compact_views = false;
  size_t view_cache_mb = 256;
  app.add_flag("--compact-views", compact_views,
               "recognizers keep compact key views and load the verified "
               "ones' keys on demand, as iomd (docs/recognition.md#scale)");
  app.add_option("--view-cache-mb", view_cache_mb,
                 "with --compact-views: cache of full keys (default 256)");
  CLI11_PARSE(app, argc, argv);
  SetCompactViews(compact_views, view_cache_mb << 20);
  cv::setNumThreads(threads);
  std::setvbuf(stdout, nullptr, _IOLBF, 0);  // tables appear as they finish

  RecognizerConfig config;
  config.key.local_kind = ParseKind(local);
  if (max_features > 0) config.key.max_features = max_features;
  config.onnx_model_path = onnx;
  if (legacy) {
    // The fused score alone at 0.9, fitted on rendered views.
    config.score = ScoreModel{.bias = -7.601,
                              .w_global = 4.175,
                              .w_hue = 0,
                              .w_inliers = 2.985,
                              .w_area = 0.853,
                              .accept_bias = 0,
                              .accept_pair = 1,
                              .accept_margin = 0,
                              .accept_hue_margin = 0,
                              .accept_rival = 0,
                              .verified_inliers = 0,
                              .colour_min = 2.0};
    config.accept_threshold = 0.9;
  }
  config.shape_cue = shape_cue;
  if (verified_inliers >= 0) config.score.verified_inliers = verified_inliers;
  if (after_decisive >= 0) config.verify_after_decisive = after_decisive;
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
  std::printf("# iom-recog-bench: %zu objects, local features %s%s%s\n",
              coil.objects.size(), local.c_str(), quick ? ", quick" : "",
              compact_views ? ", compact views" : "");
  json["compact_views"] = compact_views;
  if (scale) {
    ScaleOptions sc;
    sc.config = config;
    sc.view_cache_bytes = view_cache_mb << 20;
    if (!scale_sizes.empty()) sc.sizes = scale_sizes;
    PrintScale(RunScale(coil, sc), &json);
    no_accuracy = no_latency = true;
  }
  if (!no_accuracy) {
    AccuracyOptions ao;
    ao.config = config;
    if (!quick) ao.bases = {0, 90, 180, 270};
    ao.variants.clear();
    for (Variant v : {Variant::kClean, Variant::kLight, Variant::kClutter,
                      Variant::kClutterLight, Variant::kInPlace,
                      Variant::kViews3, Variant::kClutterRegion}) {
      const std::string name = VariantName(v);
      if (("," + variants + ",").find("," + name + ",") != std::string::npos) {
        ao.variants.push_back(v);
      }
    }
    if (calibrate) {
      RunCalibration(coil, ao, evidence_in, shape_cue, &json);
    } else {
      PrintAccuracy(RunAccuracy(coil, ao), ao, &json);
    }
  }
  if (sim) {
    so.config = config;
    PrintSim(RunSim(so), so, &json);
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
