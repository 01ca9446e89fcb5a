// The calibration protocol on hand-made evidence: which verified floor it
// may choose. The evidence stands for what --calibrate collects (one
// candidate per object for every query frame).
#include "bench/recog/calibrate.h"

#include <gtest/gtest.h>

#include <vector>

namespace iom::recog::bench {
namespace {

constexpr int kObjects = 5;
// 5 x 42 queries: 210 unknown decisions, so the grid tolerates one false
// accept (0.5%), which is how a floor of 10 passed it.
constexpr int kQueries = 42;
constexpr int kOffsets[] = {5, 10, 20, 30, 45};

// Every fourth query of an object verifies on 11 inliers at a dull colour
// (what only a verified floor of 10 accepts); the others verify clearly.
// Other objects look unrelated and verify nothing, except that object 1's
// first query matches object 2 on `unrelated_inliers` inliers.
std::vector<QueryEvidence> Evidence(int unrelated_inliers) {
  std::vector<QueryEvidence> ev;
  for (int o = 1; o <= kObjects; ++o) {
    for (int k = 0; k < kQueries; ++k) {
      QueryEvidence q{.variant = 0,
                      .base = 0,
                      .object = o,
                      .offset = kOffsets[k % 5],
                      .candidates = {}};
      for (int j = 1; j <= kObjects; ++j) {
        Candidate c;
        c.instance_id = j;
        if (j == o) {
          const bool weak = k % 4 == 0;
          c.global_similarity = weak ? 0.40 : 0.90;
          c.hue_similarity = weak ? 0.50 : 0.90;
          c.inliers = weak ? 11 : 60;
          c.inlier_area = weak ? 0.10 : 0.30;
        } else {
          c.global_similarity = 0.30 + 0.02 * ((o * 7 + j * 3 + k) % 10);
          // One unrelated pair alike in colour puts the colour floor at 1:
          // the appearance rule is out of the way (and the grid small).
          if (o == 3 && j == 4 && k == 1) c.global_similarity = 0.93;
          c.hue_similarity = 0.40;
          if (o == 1 && j == 2 && k == 0) {
            c.inliers = unrelated_inliers;
            c.inlier_area = unrelated_inliers > 0 ? 0.05 : 0.0;
          }
        }
        c.distinct_inliers = c.inliers;
        q.candidates.push_back(c);
      }
      ev.push_back(q);
    }
  }
  return ev;
}

TEST(CalibrateTest, VerifiedFloorStaysAboveWhatUnrelatedObjectsReached) {
  const Calibration c = Calibrate(Evidence(12), CalibrateOptions{});
  // An unknown object may verify against a registered one as well as two
  // different training objects did: 12 inliers must not be decisive.
  EXPECT_GT(c.model.verified_inliers, 12);
  // The clear verifications (60 inliers) are still decisive.
  EXPECT_GT(c.model.verified_inliers, 0);
  EXPECT_LE(c.model.verified_inliers, 30);
}

TEST(CalibrateTest, VerifiedFloorFollowsTheEvidenceWhenUnrelatedNeverVerify) {
  // No unrelated pair verifies: the 11-inlier hits are worth the lowest
  // floor, so the protocol is not simply stuck at a high one.
  const Calibration c = Calibrate(Evidence(0), CalibrateOptions{});
  EXPECT_EQ(c.model.verified_inliers, 10);
}

// For the second-cue rule: every fourth query of an object is turned (no
// inliers, colour 0.70, its shape alike); every fourth other query (k % 4
// == 2) shows the next object a colour look-alike (0.70) of another shape.
// Colour alone cannot accept the turned queries without accepting the
// look-alikes when their object is unknown; shape can. `shape_twin` adds
// one unrelated pair alike on both cues (colour 0.70, shape 0.99).
std::vector<QueryEvidence> ShapeEvidence(bool shape_twin) {
  std::vector<QueryEvidence> ev;
  for (int o = 1; o <= kObjects; ++o) {
    for (int k = 0; k < kQueries; ++k) {
      QueryEvidence q{.variant = 0,
                      .base = 0,
                      .object = o,
                      .offset = kOffsets[k % 5],
                      .candidates = {}};
      for (int j = 1; j <= kObjects; ++j) {
        Candidate c;
        c.instance_id = j;
        if (j == o) {
          const bool turned = k % 4 == 0;
          c.global_similarity = turned ? 0.70 : 0.90;
          c.inliers = turned ? 0 : 60;
          c.inlier_area = turned ? 0.0 : 0.30;
          c.shape_similarity = 0.97;
        } else {
          c.global_similarity = 0.30 + 0.02 * ((o * 7 + j * 3 + k) % 10);
          c.shape_similarity = 0.60 + 0.02 * ((o + j * 5 + k) % 10);
          if (k % 4 == 2 && j == o % kObjects + 1) {
            c.global_similarity = 0.70;
            c.shape_similarity = 0.60;
          }
          // Puts the colour-only floor at 1 (out of the way).
          if (o == 3 && j == 4 && k == 1) c.global_similarity = 0.93;
          if (shape_twin && o == 5 && j == 1 && k == 1) {
            c.global_similarity = 0.70;
            c.shape_similarity = 0.99;
          }
        }
        c.hue_similarity = c.global_similarity;
        c.distinct_inliers = c.inliers;
        q.candidates.push_back(c);
      }
      ev.push_back(q);
    }
  }
  return ev;
}

TEST(CalibrateTest, ShapeRuleAcceptsTurnedObjectsTheColourCannot) {
  CalibrateOptions o;
  o.shape_rule = true;
  const Calibration c = Calibrate(ShapeEvidence(false), o);
  EXPECT_LE(c.model.shape_colour_min, 0.70);
  EXPECT_GT(c.model.shape_min, 0.60);  // above the look-alikes' shape
  EXPECT_LE(c.model.shape_min, 0.97);
  // Off unless asked for: the same evidence without the rule.
  EXPECT_GT(Calibrate(ShapeEvidence(false), {}).model.shape_colour_min, 1.0);
}

TEST(CalibrateTest, ShapeRuleNeverAcceptsWhatAnUnrelatedPairReachedOnBoth) {
  CalibrateOptions o;
  o.shape_rule = true;
  // Two different training objects alike in colour and shape: an unknown
  // object may be as alike to a registered one, so 0.70 cannot accept.
  const Calibration c = Calibrate(ShapeEvidence(true), o);
  EXPECT_GT(c.model.shape_colour_min, 0.70);
}

}  // namespace
}  // namespace iom::recog::bench
