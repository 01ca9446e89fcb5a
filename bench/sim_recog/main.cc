// iom-sim-recog-bench: recognition on the simulator's rendered instances
// (robot/sim/render), the case COIL does not cover: many instances of one
// object class (shared keypads, handles, labels) seen against a changing
// room. Per task, `instances` instances are registered from their first
// encounter and queried in two later encounters; `unknown` more instances of
// the same class are never registered and must come back as misses.
//
//   iom-sim-recog-bench [--difficulty 0.5] [--instances 30] [--seed 0]
//                       [--calibrate]
//
// Prints, per threshold, known queries recalled / missed / recalled as the
// wrong instance and unknown queries rejected / falsely accepted; with
// --calibrate, a logistic fit of the score model on this run's evidence.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "robot/sim/render/appearance.h"
#include "robot/sim/render/render.h"
#include "server/recog/recognizer.h"

namespace {

using namespace iom;

struct Query {
  bool known = false;
  int64_t truth = 0;
  recog::Candidate best;  // instance_id 0 when nothing verified
};

struct Options {
  double difficulty = 0.5;
  int instances = 30;
  int unknown = 10;
  int seed = 0;
  bool calibrate = false;
};

std::vector<Query> Run(const Options& o, recog::Recognizer& rec) {
  const std::vector<std::string> tasks = {"microwave", "door", "bottle",
                                          "cabinet"};
  std::vector<Query> queries;
  int64_t view_id = 1;
  for (size_t t = 0; t < tasks.size(); ++t) {
    std::vector<sim::Appearance> apps;
    for (int i = 0; i < o.instances + o.unknown; ++i) {
      apps.push_back(
          sim::RandomAppearance(tasks[t], 1000 * t + i + 100000ull * o.seed));
    }
    for (int e = 0; e < 3; ++e) {
      for (int i = 0; i < o.instances + o.unknown; ++i) {
        const bool known = i < o.instances;
        if (e == 0 && !known) continue;
        const sim::ViewConditions view = sim::RandomView(
            7777 + 100000 * t + 100 * i + e + 1000000ull * o.seed,
            o.difficulty);
        const std::string jpeg =
            sim::EncodeJpeg(sim::Render(apps[i], view, {}), view.jpeg_quality);
        auto prepared = rec.Prepare(jpeg, {.key_view_jpeg = false});
        if (!prepared.ok()) continue;
        const int64_t id = static_cast<int64_t>(1000 * t + i + 1);
        if (e == 0) {
          (void)rec.AddView(id, view_id++, prepared->key);
          continue;
        }
        const recog::Recognition r = rec.Recognize(prepared->key);
        Query q;
        q.known = known;
        q.truth = id;
        if (!r.candidates.empty()) q.best = r.candidates.front();
        queries.push_back(q);
      }
    }
  }
  return queries;
}

void PrintThresholds(const std::vector<Query>& queries) {
  std::printf(
      "| threshold | known: recalled | missed | wrong instance | "
      "unknown: rejected | false accepts |\n|---|---|---|---|---|---|\n");
  for (double th : {0.5, 0.7, 0.8, 0.9, 0.95, 0.99}) {
    int hit = 0, miss = 0, wrong = 0, reject = 0, fa = 0;
    for (const Query& q : queries) {
      const bool accepted = q.best.instance_id != 0 && q.best.score >= th;
      if (q.known) {
        ++(!accepted ? miss : q.best.instance_id == q.truth ? hit : wrong);
      } else {
        ++(accepted ? fa : reject);
      }
    }
    std::printf("| %.2f | %d | %d | %d | %d | %d |\n", th, hit, miss, wrong,
                reject, fa);
  }
}

// Logistic regression of "the best candidate is right" on its evidence: the
// fit the default ScoreModel came from.
void Calibrate(const std::vector<Query>& queries) {
  struct Sample {
    double f[3];
    int y;
  };
  std::vector<Sample> data;
  for (const Query& q : queries) {
    if (q.best.instance_id == 0 || q.best.inliers <= 0) continue;
    data.push_back({{q.best.global_similarity, std::log1p(q.best.inliers),
                     std::log(q.best.inlier_area + 0.005)},
                    q.known && q.best.instance_id == q.truth ? 1 : 0});
  }
  double w[4] = {0, 0, 0, 0};
  for (int it = 0; it < 20000 && !data.empty(); ++it) {
    double grad[4] = {0, 0, 0, 0};
    for (const Sample& d : data) {
      const double z = w[0] + w[1] * d.f[0] + w[2] * d.f[1] + w[3] * d.f[2];
      const double err = 1 / (1 + std::exp(-z)) - d.y;
      grad[0] += err;
      for (int k = 0; k < 3; ++k) grad[k + 1] += err * d.f[k];
    }
    for (int k = 0; k < 4; ++k) w[k] -= 0.05 * grad[k] / data.size();
  }
  std::printf(
      "\nfit (%zu samples): bias=%.3f w_global=%.3f w_inliers=%.3f "
      "w_area=%.3f\n",
      data.size(), w[0], w[1], w[2], w[3]);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"recognition on simulated object instances"};
  Options o;
  app.add_option("--difficulty", o.difficulty)->capture_default_str();
  app.add_option("--instances", o.instances, "registered per task")
      ->capture_default_str();
  app.add_option("--unknown", o.unknown, "never registered, per task")
      ->capture_default_str();
  app.add_option("--seed", o.seed)->capture_default_str();
  app.add_flag("--calibrate", o.calibrate, "fit the score model");
  CLI11_PARSE(app, argc, argv);
  recog::RecognizerConfig config;
  config.max_candidates = 50;
  auto rec = recog::Recognizer::Create(config);
  if (!rec.ok()) {
    std::fprintf(stderr, "%s\n", rec.status().ToString().c_str());
    return 1;
  }
  const std::vector<Query> queries = Run(o, **rec);
  int top1 = 0, known = 0;
  for (const Query& q : queries) {
    if (!q.known) continue;
    ++known;
    top1 += q.best.instance_id == q.truth;
  }
  std::printf(
      "# sim recognition: difficulty %.2f, %d registered + %d unknown "
      "instances per task, seed %d\n\ntop-1 among known: %d/%d\n\n",
      o.difficulty, o.instances, o.unknown, o.seed, top1, known);
  PrintThresholds(queries);
  if (o.calibrate) Calibrate(queries);
  return 0;
}
