#include "bench/recog/accuracy.h"

#include <algorithm>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace iom::recog::bench {
namespace {

enum Role { kRegister = 0, kQuery = 1 };

struct Frame {
  KeyView key;
  std::vector<float> hsv;  // baseline histogram
};

// The baseline: one 16×4×4 HSV histogram of the whole frame, compared by
// histogram intersection (Swain & Ballard), score in [0, 1].
std::vector<float> HsvHistogram(const std::string& bytes) {
  const cv::Mat buf(1, static_cast<int>(bytes.size()), CV_8U,
                    const_cast<char*>(bytes.data()));
  cv::Mat bgr = cv::imdecode(buf, cv::IMREAD_COLOR), hsv;
  cv::cvtColor(bgr, hsv, cv::COLOR_BGR2HSV);
  std::vector<float> h(16 * 4 * 4, 0.0f);
  for (int y = 0; y < hsv.rows; ++y) {
    for (int x = 0; x < hsv.cols; ++x) {
      const cv::Vec3b p = hsv.at<cv::Vec3b>(y, x);
      h[(p[0] * 16 / 180) * 16 + (p[1] / 64) * 4 + p[2] / 64] += 1.0f;
    }
  }
  const float n = static_cast<float>(hsv.total());
  for (float& v : h) v /= n;
  return h;
}

double Intersection(const std::vector<float>& a, const std::vector<float>& b) {
  double s = 0;
  for (size_t i = 0; i < a.size(); ++i) s += std::min(a[i], b[i]);
  return s;
}

uint64_t Seed(int obj, int deg, Role role, Variant v) {
  return 1000003ull * obj + 7919ull * deg + 104729ull * role +
         15485863ull * static_cast<uint64_t>(v) + 12345;
}

Frame MakePrepared(const Recognizer& rec, const cv::Mat& image, Variant v,
                   uint64_t seed) {
  const std::string bytes = MakeFrame(image, v, seed);
  Frame f;
  StatusOr<PreparedImage> p = rec.Prepare(bytes, {.key_view_jpeg = false});
  if (p.ok()) f.key = std::move(p->key);
  if (!p.ok())
    std::fprintf(stderr, "prepare: %s\n", p.status().ToString().c_str());
  f.hsv = HsvHistogram(bytes);
  return f;
}

using FrameMap = std::map<std::tuple<int, int, int>, Frame>;

FrameMap PrepareFrames(const Recognizer& rec, const Coil& coil, Variant v,
                       int base, const std::vector<int>& offsets) {
  FrameMap frames;
  for (const auto& [obj, views] : coil.objects) {
    frames[{obj, base, kRegister}] =
        MakePrepared(rec, views.at(base), v, Seed(obj, base, kRegister, v));
    for (int off : offsets) {
      for (int deg : {(base + off) % 360, (base - off + 360) % 360}) {
        if (frames.count({obj, deg, kQuery}) || !views.count(deg)) continue;
        frames[{obj, deg, kQuery}] =
            MakePrepared(rec, views.at(deg), v, Seed(obj, deg, kQuery, v));
      }
    }
  }
  return frames;
}

// Appends the outcome of one query for every method.
void Record(const Recognition& r, const Frame& q,
            const std::map<int, const Frame*>& registered, QueryOutcome base,
            Variant v, AccuracyResult* out) {
  QueryOutcome fused = base, global = base, local = base, hist = base;
  if (!r.candidates.empty()) {
    fused.top = r.candidates[0].instance_id;
    fused.top_score = r.candidates[0].score;
  }
  double best_g = -1, best_l = -1;
  for (const Candidate& c : r.candidates) {
    out->pairs.push_back({c.global_similarity, c.inliers,
                          c.instance_id == base.truth, out->queries,
                          base.known});
    if (c.global_similarity > best_g) {
      best_g = c.global_similarity;
      global.top = c.instance_id;
      global.top_score = best_g;
    }
    const double l = c.inliers + 1e-3 * c.global_similarity;  // tie-break
    if (l > best_l) {
      best_l = l;
      local.top = c.instance_id;
      local.top_score = l;
    }
  }
  double best_h = -1;
  for (const auto& [id, f] : registered) {
    const double s = Intersection(q.hsv, f->hsv);
    if (s > best_h) {
      best_h = s;
      hist.top = id;
      hist.top_score = s;
    }
  }
  out->methods["iom"].outcomes[v].push_back(fused);
  out->methods["iom-global"].outcomes[v].push_back(global);
  out->methods["iom-local"].outcomes[v].push_back(local);
  out->methods["hsv-hist"].outcomes[v].push_back(hist);
  ++out->queries;
}

void RunFold(const Coil& coil, const FrameMap& frames,
             const std::vector<int>& held, int base, Variant v,
             const AccuracyOptions& o, AccuracyResult* out) {
  RecognizerConfig config = o.config;
  config.max_candidates = 1000;  // every registered object, for the ablations
  config.shortlist_size = 1000;
  std::unique_ptr<Recognizer> rec =
      std::move(Recognizer::Create(config)).value();
  std::map<int, const Frame*> registered;
  for (const auto& [obj, views] : coil.objects) {
    if (std::find(held.begin(), held.end(), obj) != held.end()) continue;
    const Frame& f = frames.at({obj, base, kRegister});
    if (!rec->AddView(obj, obj, f.key).ok()) continue;
    registered[obj] = &f;
  }
  for (const auto& [obj, views] : coil.objects) {
    const bool known = registered.count(obj) > 0;
    for (int off : o.offsets) {
      for (int deg : {(base + off) % 360, (base - off + 360) % 360}) {
        auto it = frames.find({obj, deg, kQuery});
        if (it == frames.end()) continue;
        QueryOutcome q{.offset = off, .known = known, .truth = obj};
        Record(rec->Recognize(it->second.key), it->second, registered, q, v,
               out);
      }
    }
  }
}

}  // namespace

AccuracyResult RunAccuracy(const Coil& coil, const AccuracyOptions& o) {
  AccuracyResult out;
  std::unique_ptr<Recognizer> prep =
      std::move(Recognizer::Create(o.config)).value();
  std::vector<int> objs;
  for (const auto& [obj, views] : coil.objects) objs.push_back(obj);
  for (Variant v : o.variants) {
    for (int base : o.bases) {
      const FrameMap frames = PrepareFrames(*prep, coil, v, base, o.offsets);
      // Rotate which objects are unknown: fold f holds out objects
      // [f*holdout, (f+1)*holdout).
      for (size_t f = 0; f * o.holdout < objs.size(); ++f) {
        std::vector<int> held;
        for (size_t i = f * o.holdout;
             i < std::min(objs.size(), (f + 1) * o.holdout); ++i) {
          held.push_back(objs[i]);
        }
        RunFold(coil, frames, held, base, v, o, &out);
      }
      std::fprintf(stderr, "  %s base %d: done\n", VariantName(v), base);
    }
  }
  return out;
}

}  // namespace iom::recog::bench
