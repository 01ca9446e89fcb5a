#include "bench/recog/calibrate.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>

#include "server/recog/decision.h"

namespace iom::recog::bench {
namespace {

bool In(const std::vector<int>& s, int x) {
  return std::find(s.begin(), s.end(), x) != s.end();
}

std::vector<int> Without(const std::vector<int>& s,
                         const std::vector<int>& out) {
  std::vector<int> r;
  for (int x : s) {
    if (!In(out, x)) r.push_back(x);
  }
  return r;
}

std::vector<Candidate> Filter(const QueryEvidence& q,
                              const std::vector<int>& gallery) {
  std::vector<Candidate> c;
  for (const Candidate& x : q.candidates) {
    if (In(gallery, static_cast<int>(x.instance_id))) c.push_back(x);
  }
  return c;
}

// Pair model: does this instance's evidence say "same object"?
void FitPair(const std::vector<QueryEvidence>& ev, const std::vector<int>& objs,
             ScoreModel* m) {
  std::vector<std::vector<double>> x;
  std::vector<bool> y;
  for (const QueryEvidence& q : ev) {
    if (!In(objs, q.object)) continue;
    for (const Candidate& c : Filter(q, objs)) {
      x.push_back({c.global_similarity, c.hue_similarity,
                   std::log1p(c.distinct_inliers),
                   std::log(c.inlier_area + m->area_floor)});
      y.push_back(c.instance_id == q.object);
    }
  }
  const std::vector<double> b = FitLogistic(x, y);
  if (b.size() != 5) return;
  m->bias = b[0];
  m->w_global = b[1];
  m->w_hue = b[2];
  m->w_inliers = b[3];
  m->w_area = b[4];
}

// Decision features of the best instance, as DecideBest computes them.
std::vector<double> DecisionFeatures(const ScoreModel& m,
                                     std::vector<Candidate> c) {
  ScoreModel rank = m;
  DecideBest(rank, &c);
  const Rivals r = StrongestRivals(c);
  const double g2 = std::max(m.runner_up_floor, r.global);
  const double h2 = std::max(m.runner_up_floor, r.hue);
  return {PairLogit(m, c[0]), c[0].global_similarity - g2,
          c[0].hue_similarity - h2, std::log1p(r.inliers)};
}

// Decision model on galleries of all objects but one (the one left out
// is the unknown), given the pair model.
void FitDecision(const std::vector<QueryEvidence>& ev,
                 const std::vector<int>& objs, ScoreModel* m) {
  std::vector<std::vector<double>> x;
  std::vector<bool> y;
  for (int h : objs) {
    const std::vector<int> gallery = Without(objs, {h});
    for (const QueryEvidence& q : ev) {
      if (!In(objs, q.object)) continue;
      std::vector<Candidate> c = Filter(q, gallery);
      if (c.empty()) continue;
      x.push_back(DecisionFeatures(*m, c));
      DecideBest(*m, &c);
      y.push_back(q.object != h && c[0].instance_id == q.object);
    }
  }
  const std::vector<double> b = FitLogistic(x, y);
  if (b.size() != 5) return;
  m->accept_bias = b[0];
  m->accept_pair = b[1];
  m->accept_margin = b[2];
  m->accept_hue_margin = b[3];
  m->accept_rival = b[4];
}

ScoreModel Fit(const std::vector<QueryEvidence>& ev,
               const std::vector<int>& objs, const ScoreModel& start) {
  ScoreModel m = start;
  FitPair(ev, objs, &m);
  FitDecision(ev, objs, &m);
  return m;
}

// One held-out decision: the ranked candidates and the confidence.
struct Held {
  int variant = 0;
  bool known = false;
  bool right = false;  // known and ranked first
  std::vector<Candidate> ranked;
  double confidence = 0;
};

Held MakeHeld(const QueryEvidence& q, const std::vector<int>& gallery,
              const ScoreModel& m) {
  Held h;
  h.variant = q.variant;
  h.known = In(gallery, q.object);
  std::vector<Candidate> c = Filter(q, gallery);
  if (c.empty()) return h;
  h.confidence = DecideBest(m, &c);
  h.right = h.known && c[0].instance_id == q.object;
  h.ranked = std::move(c);
  return h;
}

// Out-of-sample decisions for every query of `objs`: the queries of
// object o are decided by a model fitted without o, o unknown (gallery
// the others) and o known (gallery all but one other).
std::vector<Held> HeldOutDecisions(const std::vector<QueryEvidence>& ev,
                                   const std::vector<int>& objs,
                                   const ScoreModel& start) {
  std::vector<Held> out;
  for (int o : objs) {
    const std::vector<int> rest = Without(objs, {o});
    const ScoreModel m = Fit(ev, rest, start);
    for (const QueryEvidence& q : ev) {
      if (q.object != o) continue;
      out.push_back(MakeHeld(q, rest, m));
      for (int h : rest) out.push_back(MakeHeld(q, Without(objs, {h}), m));
    }
  }
  return out;
}

struct Rule {
  int verified_inliers;
  double colour_min, colour_margin, threshold;
  // The second-cue appearance rule (ScoreModel); 2 / 1: off.
  double shape_colour_min = 2.0, shape_min = 1.0, shape_margin = 0.0;
};

// Known accepted and right over all decisions, or -1 when in some variant
// more than `rate` of the unknown (or of the known: wrong instance)
// queries are accepted.
double Score(const std::vector<Held>& d, const Rule& r, double rate) {
  ScoreModel m;
  m.verified_inliers = r.verified_inliers;
  m.colour_min = r.colour_min;
  m.colour_margin = r.colour_margin;
  m.shape_colour_min = r.shape_colour_min;
  m.shape_min = r.shape_min;
  m.shape_margin = r.shape_margin;
  std::map<int, std::array<int, 4>> n;  // unknown, fa, known, wrong
  int right = 0, known = 0;
  for (const Held& h : d) {
    const bool hit = Accept(m, h.ranked, h.confidence, r.threshold);
    std::array<int, 4>& c = n[h.variant];
    if (!h.known) {
      ++c[0];
      c[1] += hit;
      continue;
    }
    ++c[2];
    ++known;
    if (hit) (h.right ? right : c[3]) += 1;
  }
  for (const auto& [v, c] : n) {
    if (c[1] > rate * c[0] || c[3] > rate * c[2]) return -1;
  }
  return static_cast<double>(right) / std::max(1, known);
}

// The rule (verified floor, colour floor and margin, confidence
// threshold) with the most known accepted under the false-accept bound,
// by grid search over plausible values.
// A held-out object may resemble a registered one more than any two
// training objects do, and nothing in the gallery then gives a margin
// against it: the colour floor stays this far above the most similar pair
// of different training objects (a grid search alone chose floors that
// accepted 2-5% of unknown objects held out of it).
constexpr double kColourSafety = 0.05;

double MostSimilarUnrelated(const std::vector<QueryEvidence>& ev,
                            const std::vector<int>& objs) {
  double g = 0;
  for (const QueryEvidence& q : ev) {
    if (!In(objs, q.object)) continue;
    for (const Candidate& c : q.candidates) {
      if (c.instance_id != q.object && In(objs, c.instance_id)) {
        g = std::max(g, c.global_similarity);
      }
    }
  }
  return g;
}

// The verified floor's counterpart of the colour safety: a held-out
// object may also match a registered one with as many inliers as any two
// different training objects reached (up to 14 raw inliers on COIL), so
// the verified rule never accepts what an unrelated training pair
// reached. Folds that chose 10 (the verification's own floor) accepted
// unknown objects on 10-13 inliers at colour 0.2-0.5.
int MostInliersUnrelated(const std::vector<QueryEvidence>& ev,
                         const std::vector<int>& objs) {
  int n = 0;
  for (const QueryEvidence& q : ev) {
    if (!In(objs, q.object)) continue;
    for (const Candidate& c : q.candidates) {
      if (c.instance_id != q.object && In(objs, c.instance_id)) {
        n = std::max(n, c.distinct_inliers);
      }
    }
  }
  return n;
}

// Colour and shape similarity of every pair of different objects of
// `objs` (a query of one against the other's views).
std::vector<std::pair<double, double>> UnrelatedPairs(
    const std::vector<QueryEvidence>& ev, const std::vector<int>& objs) {
  std::vector<std::pair<double, double>> out;
  for (const QueryEvidence& q : ev) {
    if (!In(objs, q.object)) continue;
    for (const Candidate& c : q.candidates) {
      if (c.instance_id != q.object && In(objs, c.instance_id)) {
        out.emplace_back(c.global_similarity, c.shape_similarity);
      }
    }
  }
  return out;
}

// Confidence thresholds the grid tries. The confidence is a logistic fit,
// not a promise: on COIL its unknown queries topped out near 0.8 while
// most turned known objects scored 0.8-0.95, so a grid that started at 0.9
// could only reject them. Which one ships is chosen with objects held out.
constexpr double kThresholds[] = {0.5, 0.6,  0.7,  0.75, 0.8,  0.85,
                                  0.9, 0.95, 0.98, 0.99, 0.999};

// The colour safety on both cues at once: the lower colour floor of the
// second-cue rule stays kColourSafety above the most colour-similar pair of
// different training objects whose shapes are at least as alike as the
// shape floor (on COIL objects 5 and 7: shape up to 0.96 at colour 0.61).
double JointColourFloor(const std::vector<std::pair<double, double>>& pairs,
                        double shape_min) {
  double g = 0;
  for (const auto& [colour, shape] : pairs) {
    if (shape >= shape_min) g = std::max(g, colour);
  }
  return g + kColourSafety;
}

// And the other way round: the shape floor stays kShapeSafety above the
// most shape-similar pair of different training objects whose colours come
// within kColourSafety of the lower colour floor.
constexpr double kShapeSafety = 0.02;

double JointShapeFloor(const std::vector<std::pair<double, double>>& pairs,
                       double colour_min) {
  double s = 0;
  for (const auto& [colour, shape] : pairs) {
    if (colour >= colour_min - kColourSafety) s = std::max(s, shape);
  }
  return s + kShapeSafety;
}

// With the rest of the rule fixed, the lower colour floor and the shape
// floor of the second-cue rule with the most known accepted under the same
// bound; left off when none gains.
void ChooseShapeRule(const std::vector<Held>& d, double rate, double score,
                     const std::vector<std::pair<double, double>>& unrelated,
                     Rule* best) {
  const Rule base = *best;
  // Shape similarities sit near 1 (on COIL a turned view of the same
  // object 0.88-0.99 on average): a fine grid there.
  for (double s = 0.80; s <= 0.9951; s += 0.01) {
    const double floor = JointColourFloor(unrelated, s);
    for (double g = std::max(0.5, std::ceil(floor * 20) / 20);
         g < base.colour_min - 0.001; g += 0.05) {
      if (s < JointShapeFloor(unrelated, g)) continue;
      for (double mg : {0.0, 0.01, 0.02, 0.04}) {
        Rule r = base;
        r.shape_colour_min = g;
        r.shape_min = s;
        r.shape_margin = mg;
        const double x = Score(d, r, rate);
        if (x > score) {
          score = x;
          *best = r;
        }
      }
    }
  }
}

Rule ChooseRule(const std::vector<Held>& d, double rate, double colour_floor,
                int inlier_floor,
                const std::vector<std::pair<double, double>>* unrelated) {
  Rule best{0, 2.0, 1.0, 0.999};
  double best_score = Score(d, best, rate);
  for (int n : {10, 12, 15, 20, 30}) {
    if (n <= inlier_floor) continue;
    for (double g = std::ceil(colour_floor * 20) / 20; g <= 1.001; g += 0.05) {
      for (double mg = 0.05; mg <= 0.401; mg += 0.05) {
        for (double t : kThresholds) {
          const Rule r{n, g, mg, t};
          const double s = Score(d, r, rate);
          if (s > best_score) {
            best_score = s;
            best = r;
          }
        }
      }
    }
  }
  if (unrelated != nullptr) {
    ChooseShapeRule(d, rate, best_score, *unrelated, &best);
  }
  return best;
}

ScoreModel WithRule(ScoreModel m, const Rule& r) {
  m.verified_inliers = r.verified_inliers;
  m.colour_min = r.colour_min;
  m.colour_margin = r.colour_margin;
  m.shape_colour_min = r.shape_colour_min;
  m.shape_min = r.shape_min;
  m.shape_margin = r.shape_margin;
  return m;
}

// What a reader needs to see why a held-out decision went wrong.
void PrintFalseAccept(const QueryEvidence& q, const QueryOutcome& o) {
  for (const Candidate& c : q.candidates) {
    if (c.instance_id != o.accepted_id) continue;
    std::fprintf(stderr,
                 "  held-out false accept: variant %d base %d object %d "
                 "offset %d as %lld (%s): g %.3f h %.3f s %.3f inliers %d "
                 "confidence %.3f\n",
                 q.variant, q.base, q.object, q.offset,
                 static_cast<long long>(o.accepted_id),
                 o.known ? "wrong instance" : "unknown", c.global_similarity,
                 c.hue_similarity, c.shape_similarity, c.inliers, o.top_score);
  }
}

}  // namespace

QueryOutcome Decide(const QueryEvidence& q, const std::vector<int>& gallery,
                    const ScoreModel& model, double threshold) {
  QueryOutcome o{
      .offset = q.offset, .known = In(gallery, q.object), .truth = q.object};
  std::vector<Candidate> c = Filter(q, gallery);
  if (c.empty()) return o;
  o.top_score = DecideBest(model, &c);
  o.top = c[0].instance_id;
  o.accepted = Accept(model, c, o.top_score, threshold);
  if (o.accepted) o.accepted_id = o.top;
  return o;
}

Calibration Calibrate(const std::vector<QueryEvidence>& ev,
                      const CalibrateOptions& opt) {
  std::vector<int> objs;
  for (const QueryEvidence& q : ev) {
    if (!In(objs, q.object)) objs.push_back(q.object);
  }
  std::sort(objs.begin(), objs.end());
  Calibration cal;
  const std::vector<std::pair<double, double>> all_pairs =
      UnrelatedPairs(ev, objs);
  const Rule rule = ChooseRule(
      HeldOutDecisions(ev, objs, opt.start), opt.max_false_rate,
      MostSimilarUnrelated(ev, objs) + kColourSafety,
      MostInliersUnrelated(ev, objs), opt.shape_rule ? &all_pairs : nullptr);
  cal.model = WithRule(Fit(ev, objs, opt.start), rule);
  cal.threshold = rule.threshold;
  // Outer folds: pairs of objects as in the benchmark.
  for (size_t p = 0; p + 1 < objs.size() + 1; p += 2) {
    const std::vector<int> pair(objs.begin() + p,
                                objs.begin() + std::min(objs.size(), p + 2));
    const std::vector<int> train = Without(objs, pair);
    const std::vector<std::pair<double, double>> train_pairs =
        UnrelatedPairs(ev, train);
    const Rule r =
        ChooseRule(HeldOutDecisions(ev, train, opt.start), opt.max_false_rate,
                   MostSimilarUnrelated(ev, train) + kColourSafety,
                   MostInliersUnrelated(ev, train),
                   opt.shape_rule ? &train_pairs : nullptr);
    const ScoreModel m = WithRule(Fit(ev, train, opt.start), r);
    const double t = r.threshold;
    std::fprintf(stderr,
                 "  outer fold %zu: inliers %d, colour %.2f margin %.2f, "
                 "threshold %.3f, shape rule colour %.2f shape %.2f "
                 "margin %.2f\n",
                 p / 2, r.verified_inliers, r.colour_min, r.colour_margin, t,
                 r.shape_colour_min, r.shape_min, r.shape_margin);
    for (const QueryEvidence& q : ev) {
      if (!In(pair, q.object)) continue;
      std::vector<QueryOutcome>& out = cal.held_out[q.variant];
      const size_t first = out.size();
      out.push_back(Decide(q, train, m, t));
      for (size_t h = 0; h + 1 < train.size() + 1; h += 2) {
        const std::vector<int> held(
            train.begin() + h, train.begin() + std::min(train.size(), h + 2));
        out.push_back(Decide(q, Without(objs, held), m, t));
      }
      for (size_t i = first; i < out.size(); ++i) {
        if (out[i].accepted && out[i].accepted_id != out[i].truth) {
          PrintFalseAccept(q, out[i]);
        }
      }
    }
  }
  return cal;
}

}  // namespace iom::recog::bench
