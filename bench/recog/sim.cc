#include "bench/recog/sim.h"

#include <cstdio>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "robot/sim/render/appearance.h"
#include "robot/sim/render/render.h"
#include "server/recog/decision.h"

namespace iom::recog::bench {
namespace {

int64_t InstanceId(size_t task, int i) {
  return static_cast<int64_t>(1000 * task + i + 1);
}

struct Frame {
  size_t task = 0;
  int instance = 0;
  bool known = false;
  KeyView key;
  std::string jpeg;
};

void Dump(const SimOptions& o, const Frame& q, const Recognition& r,
          const std::map<int64_t, std::string>& registered) {
  if (o.dump_dir.empty() || r.candidates.empty()) return;
  const Candidate& b = r.candidates[0];
  const Rivals v = StrongestRivals(r.candidates);
  const int64_t truth = InstanceId(q.task, q.instance);
  std::fprintf(
      stderr, "sim,%s,%d,%d,%d,%.3f,%.3f,%d,%d,%.3f,%.3f,%.3f,%d,%.3f,%.3f\n",
      o.tasks[q.task].c_str(), q.known, b.instance_id == truth, r.hit,
      b.global_similarity, b.hue_similarity, b.inliers, b.distinct_inliers,
      b.inlier_area, v.global, v.hue, v.inliers, r.confidence, b.coverage);
  if (!r.hit || (q.known && b.instance_id == truth)) return;
  const std::string stem = o.dump_dir + "/" + std::to_string(truth) + "_" +
                           std::to_string(b.instance_id);
  auto decode = [](const std::string& bytes) {
    return cv::imdecode(cv::Mat(1, static_cast<int>(bytes.size()), CV_8U,
                                const_cast<char*>(bytes.data())),
                        cv::IMREAD_COLOR);
  };
  auto it = registered.find(b.instance_id);
  if (it == registered.end()) return;
  // Query beside the instance it was taken for, half size.
  cv::Mat pair;
  cv::hconcat(decode(q.jpeg), decode(it->second), pair);
  cv::resize(pair, pair, cv::Size(), 0.5, 0.5, cv::INTER_AREA);
  cv::imwrite(stem + ".png", pair);
}

std::string RenderJpeg(const sim::Appearance& app, uint64_t view_seed,
                       double difficulty) {
  const sim::ViewConditions view = sim::RandomView(view_seed, difficulty);
  return sim::EncodeJpeg(sim::Render(app, view, {}), view.jpeg_quality);
}

}  // namespace

std::vector<SimTaskResult> RunSim(const SimOptions& o) {
  std::unique_ptr<Recognizer> rec =
      std::move(Recognizer::Create(o.config)).value();
  std::vector<SimTaskResult> out(o.tasks.size());
  std::vector<Frame> queries;
  std::map<int64_t, std::string> registered;
  int64_t view_id = 1;
  const uint64_t s = 100000ull * o.seed;
  for (size_t t = 0; t < o.tasks.size(); ++t) {
    out[t].task = o.tasks[t];
    for (int i = 0; i < o.instances + o.unknown; ++i) {
      const sim::Appearance app =
          sim::RandomAppearance(o.tasks[t], 1000 * t + i + s);
      const bool known = i < o.instances;
      for (int e = known ? 0 : 1; e <= o.encounters; ++e) {
        const uint64_t view_seed = 7777 + 100000 * t + 100 * i + e + 10 * s;
        std::string jpeg = RenderJpeg(app, view_seed, o.difficulty);
        auto p = rec->Prepare(jpeg, {.key_view_jpeg = false});
        if (!p.ok()) continue;
        if (e == 0) {
          (void)rec->AddView(InstanceId(t, i), view_id++, p->key);
          if (!o.dump_dir.empty()) registered[InstanceId(t, i)] = jpeg;
        } else {
          queries.push_back({t, i, known, std::move(p->key),
                             o.dump_dir.empty() ? "" : std::move(jpeg)});
        }
      }
    }
  }
  for (const Frame& q : queries) {
    const Recognition r = rec->Recognize(q.key);
    Dump(o, q, r, registered);
    SimTaskResult& res = out[q.task];
    if (!q.known) {
      ++res.unknown;
      if (r.hit) {
        ++res.false_hits;
        res.false_hit_reasons.push_back(r.reason);
      }
      continue;
    }
    ++res.known;
    if (!r.hit) {
      ++res.missed;
    } else if (*r.instance_id == InstanceId(q.task, q.instance)) {
      ++res.right;
    } else {
      ++res.wrong;
    }
  }
  return out;
}

}  // namespace iom::recog::bench
