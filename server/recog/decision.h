// Internal: the recognition decision. Per-instance evidence (colour
// similarity g, verified inliers n and their area a) is ranked by a pair
// score, then the best instance is judged against the gallery: accepted
// on a logistic of its own evidence, its colour margin over the runner-up
// instance and the runner-up's own evidence (a look-alike that also
// verifies makes the best one less certain). See docs/recognition.md.
#ifndef IOM_SERVER_RECOG_DECISION_H_
#define IOM_SERVER_RECOG_DECISION_H_

#include <vector>

#include "server/recog/recognizer.h"

namespace iom::recog {

// Colour similarity that tolerates lighting: the histogram intersection of
// the chromatic hue marginals (18 hue bins over saturated, not dark
// pixels, plus one bin of bright grey) behind two global descriptors.
// Brightness, contrast and gamma move mass between value and saturation
// bins but hardly change hue; dark pixels (a black background, shadows)
// are left out, as their hue is noise. 0 when either has no such pixels.
double HueSimilarity(const std::vector<float>& a, const std::vector<float>& b);

// The strongest evidence of any instance but the best (ranked[0]), each
// kind on its own: the gallery the best instance is judged against.
struct Rivals {
  double global = 0, hue = 0, shape = 0;
  int inliers = 0;
};
Rivals StrongestRivals(const std::vector<Candidate>& ranked);

// The pair logit of one instance's evidence: how much it looks like the
// query on its own, bias + w_global*g + w_hue*h +
// w_inliers*ln(1+n) + w_area*ln(a + area_floor).
double PairLogit(const ScoreModel& m, const Candidate& c);

// Ranks `candidates` (one per instance) best first by pair logit, sets
// every candidate's `score` to its pair probability and returns the
// calibrated probability that the best one is the query's instance. Empty
// input: 0.
double DecideBest(const ScoreModel& m, std::vector<Candidate>* candidates);

// The hit decision on ranked candidates (DecideBest) and their
// confidence: confidence >= threshold, or the verified rule, or the
// appearance rule (ScoreModel).
bool Accept(const ScoreModel& m, const std::vector<Candidate>& ranked,
            double confidence, double threshold);

// Fuses per-frame evidence of one instance over the frames of one recall:
// the mean colour similarities over the frames, and the best verification of
// any frame (geometry verified in one frame is evidence whatever the others
// saw). `per_frame` holds one candidate per frame that verified it.
// `appearance_of_frame[f]` holds the frame's global, hue and shape
// similarity in a Candidate's global_similarity, hue_similarity and
// shape_similarity.
Candidate FuseFrames(int64_t instance_id,
                     const std::vector<Candidate>& appearance_of_frame,
                     const std::vector<Candidate>& per_frame);

}  // namespace iom::recog

#endif  // IOM_SERVER_RECOG_DECISION_H_
