#include "bench/recog/accuracy.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "bench/recog/gallery.h"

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

// Registered angles of one trial: views3 registers 3 sides 120° apart.
std::vector<int> RegisteredAngles(Variant v, int base) {
  if (v != Variant::kViews3) return {base};
  return {base, (base + 120) % 360, (base + 240) % 360};
}

// Distance in degrees from `deg` to the nearest registered angle.
int OffsetFrom(const std::vector<int>& registered, int deg) {
  int best = 360;
  for (int r : registered) {
    const int d = std::abs(deg - r) % 360;
    best = std::min(best, std::min(d, 360 - d));
  }
  return best;
}

Frame MakePrepared(const Recognizer& rec, const cv::Mat& image, Variant v,
                   uint64_t scene_seed, uint64_t view_seed) {
  const Variant photo = v == Variant::kViews3 ? Variant::kClean : v;
  const std::string bytes = v == Variant::kInPlace
                                ? MakeInPlaceFrame(image, scene_seed, view_seed)
                                : MakeFrame(image, photo, view_seed);
  Frame f;
  PrepareOptions options;
  options.key_view_jpeg = false;
  if (v == Variant::kClutterRegion) {
    // The box a detector would give: where the object was pasted.
    cv::Rect box;
    PasteOnClutter(image, cv::Size(320, 240), view_seed, &box);
    options.region =
        Region{.box = RegionBox{box.x, box.y, box.width, box.height}};
  }
  StatusOr<PreparedImage> p = rec.Prepare(bytes, options);
  if (p.ok()) f.key = std::move(p->key);
  if (!p.ok())
    std::fprintf(stderr, "prepare: %s\n", p.status().ToString().c_str());
  f.hsv = HsvHistogram(bytes);
  return f;
}

using FrameMap = std::map<std::tuple<int, int, int>, Frame>;

// Registration frames at the registered angles, query frames at every
// offset either side of each. In place, every frame of an object shares
// the scene of its registration at `base`.
FrameMap PrepareFrames(const Recognizer& rec, const Coil& coil, Variant v,
                       int base, const std::vector<int>& offsets) {
  FrameMap frames;
  const std::vector<int> regs = RegisteredAngles(v, base);
  for (const auto& [obj, views] : coil.objects) {
    const uint64_t scene = Seed(obj, base, kRegister, v);
    for (int r : regs) {
      if (!views.count(r)) continue;
      frames[{obj, r, kRegister}] =
          MakePrepared(rec, views.at(r), v, scene, Seed(obj, r, kRegister, v));
      for (int off : offsets) {
        for (int deg : {(r + off) % 360, (r - off + 360) % 360}) {
          if (frames.count({obj, deg, kQuery}) || !views.count(deg)) continue;
          frames[{obj, deg, kQuery}] = MakePrepared(
              rec, views.at(deg), v, scene, Seed(obj, deg, kQuery, v));
        }
      }
    }
  }
  return frames;
}

std::unique_ptr<Recognizer> Register(
    const RecognizerConfig& base_config, const FrameMap& frames,
    const std::vector<int>& objects,
    std::map<int, std::vector<const Frame*>>* registered) {
  RecognizerConfig config = base_config;
  config.max_candidates = 1000;  // every registered object
  std::unique_ptr<Recognizer> rec = MakeRecognizer(config);
  int64_t view_id = 1;
  for (const auto& [k, f] : frames) {
    const auto [obj, deg, role] = k;
    if (role != kRegister ||
        std::find(objects.begin(), objects.end(), obj) == objects.end()) {
      continue;
    }
    if (!AddStoredView(*rec, obj, view_id++, f.key).ok()) continue;
    (*registered)[obj].push_back(&f);
  }
  return rec;
}

void RunFold(const FrameMap& frames, const std::vector<int>& objs,
             const std::vector<int>& held, int base, Variant v,
             const AccuracyOptions& o, AccuracyResult* out) {
  std::vector<int> gallery;
  for (int obj : objs) {
    if (std::find(held.begin(), held.end(), obj) == held.end()) {
      gallery.push_back(obj);
    }
  }
  std::map<int, std::vector<const Frame*>> registered;
  std::unique_ptr<Recognizer> rec =
      Register(o.config, frames, gallery, &registered);
  const std::vector<int> regs = RegisteredAngles(v, base);
  for (const auto& [k, q] : frames) {
    const auto [obj, deg, role] = k;
    if (role != kQuery) continue;
    const int off = OffsetFrom(regs, deg);
    if (std::find(o.offsets.begin(), o.offsets.end(), off) == o.offsets.end())
      continue;
    QueryOutcome base_q{
        .offset = off, .known = registered.count(obj) > 0, .truth = obj};
    QueryOutcome fused = base_q, hist = base_q;
    const Recognition r = rec->Recognize(q.key);
    if (!r.candidates.empty()) {
      fused.top = r.candidates[0].instance_id;
      fused.top_score = r.confidence;
    }
    fused.accepted = r.hit;
    fused.accepted_id = r.instance_id.value_or(-1);
    double best_h = -1;
    for (const auto& [id, fs] : registered) {
      for (const Frame* f : fs) {
        const double s = Intersection(q.hsv, f->hsv);
        if (s > best_h) {
          best_h = s;
          hist.top = id;
          hist.top_score = s;
        }
      }
    }
    out->methods["iom"].outcomes[v].push_back(fused);
    out->methods["hsv-hist"].outcomes[v].push_back(hist);
    ++out->queries;
  }
}

std::vector<int> Objects(const Coil& coil) {
  std::vector<int> objs;
  for (const auto& [obj, views] : coil.objects) objs.push_back(obj);
  return objs;
}

}  // namespace

AccuracyResult RunAccuracy(const Coil& coil, const AccuracyOptions& o) {
  AccuracyResult out;
  std::unique_ptr<Recognizer> prep =
      std::move(Recognizer::Create(o.config)).value();
  const std::vector<int> objs = Objects(coil);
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
        RunFold(frames, objs, held, base, v, o, &out);
      }
      std::fprintf(stderr, "  %s base %d: done\n", VariantName(v), base);
    }
  }
  return out;
}

std::vector<QueryEvidence> CollectEvidence(const Coil& coil,
                                           const AccuracyOptions& o) {
  std::vector<QueryEvidence> out;
  std::unique_ptr<Recognizer> prep =
      std::move(Recognizer::Create(o.config)).value();
  const std::vector<int> objs = Objects(coil);
  // Every view verified: the evidence must not depend on the shortlist
  // or the budget of the gallery it was collected in.
  RecognizerConfig all = o.config;
  all.shortlist_size = 1000;
  all.max_verifications = 100000;
  all.verify_after_decisive = 100000;
  for (Variant v : o.variants) {
    for (int base : o.bases) {
      const FrameMap frames = PrepareFrames(*prep, coil, v, base, o.offsets);
      std::map<int, std::vector<const Frame*>> registered;
      std::unique_ptr<Recognizer> rec =
          Register(all, frames, objs, &registered);
      const std::vector<int> regs = RegisteredAngles(v, base);
      for (const auto& [k, q] : frames) {
        const auto [obj, deg, role] = k;
        if (role != kQuery) continue;
        const int off = OffsetFrom(regs, deg);
        if (std::find(o.offsets.begin(), o.offsets.end(), off) ==
            o.offsets.end())
          continue;
        std::vector<Candidate> c = rec->Recognize(q.key).candidates;
        // Distinct inliers were judged against every object, the query's
        // own included even where it is held out as unknown: that would
        // flatter the held-out estimate, so the gallery-wide ratio test is
        // left out of it (every inlier counts as distinct).
        for (Candidate& k : c) k.distinct_inliers = k.inliers;
        out.push_back({.variant = static_cast<int>(v),
                       .base = base,
                       .object = obj,
                       .offset = off,
                       .candidates = std::move(c)});
      }
      std::fprintf(stderr, "  evidence %s base %d: done\n", VariantName(v),
                   base);
    }
  }
  return out;
}

}  // namespace iom::recog::bench
