// The recognition decision on real photographs (tests/data/coil): recall on
// appearance when local features are scarce, rejection of an unknown
// object of similar colour, look-alikes told apart by local features,
// multi-frame recall, and the decision rules on hand-made evidence.
#include "server/recog/decision.h"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "server/recog/recognizer.h"
#include "server/recog/test/test_images.h"

namespace iom::recog {
namespace {

using testing::CoilBytes;

class DecisionTest : public ::testing::Test {
 protected:
  void SetUp() override { rec_ = std::move(Recognizer::Create({})).value(); }
  KeyView Key(const std::string& bytes) const {
    auto p = rec_->Prepare(bytes);
    EXPECT_TRUE(p.ok()) << p.status().ToString();
    return p.ok() ? p->key : KeyView{};
  }
  KeyView Coil(const std::string& name) const { return Key(CoilBytes(name)); }
  // The photograph mirrored left-right: the same colours (a look-alike to
  // a colour key), other local features.
  KeyView Mirrored(const std::string& name) const {
    const std::string bytes = CoilBytes(name);
    cv::Mat img = cv::imdecode(cv::Mat(1, static_cast<int>(bytes.size()), CV_8U,
                                       const_cast<char*>(bytes.data())),
                               cv::IMREAD_COLOR);
    cv::flip(img, img, 1);
    return Key(testing::Encode(img, ".png"));
  }
  void Register(int obj, const KeyView& key) {
    ASSERT_TRUE(rec_->AddView(obj, next_view_++, key).ok());
  }
  std::unique_ptr<Recognizer> rec_;
  int64_t next_view_ = 1;
};

// A verification reports how much of the stored object its inliers span
// and its inliers below the verified floor too: a textured object turned
// 10° spans much of its stored keypoint extent; a weakly textured object
// turned 30° verifies nothing.
TEST_F(DecisionTest, VerificationReportsCoverageAndWeakInliers) {
  Register(1, Coil("obj1__0"));
  Register(2, Coil("obj2__0"));
  const Recognition r = rec_->Recognize(Coil("obj1__10"));
  ASSERT_FALSE(r.candidates.empty());
  const Candidate& c = r.candidates[0];
  ASSERT_EQ(c.instance_id, 1);
  ASSERT_GE(c.inliers, 10);
  EXPECT_GT(c.coverage, 0.3);
  EXPECT_LE(c.coverage, 1.0);
  EXPECT_EQ(c.weak_inliers, c.inliers);
  for (const Candidate& k : rec_->Recognize(Coil("obj2__30")).candidates) {
    EXPECT_EQ(k.inliers, 0) << k.instance_id;
    EXPECT_EQ(k.coverage, 0) << k.instance_id;
  }
}

// Object 2 (a small, weakly textured object) never reaches the verified
// inlier count turned by 30°: it is recalled on its colour evidence.
TEST_F(DecisionTest, TurnedWeaklyTexturedObjectRecalledOnAppearance) {
  for (int obj : {1, 2, 5, 7, 14}) {
    Register(obj, Coil("obj" + std::to_string(obj) + "__0"));
  }
  for (const char* name : {"obj2__30", "obj2__330"}) {
    const Recognition r = rec_->Recognize(Coil(name));
    EXPECT_TRUE(r.hit) << name << ": " << r.reason;
    EXPECT_EQ(r.instance_id.value_or(-1), 2) << r.reason;
    ASSERT_FALSE(r.candidates.empty());
    // Verification counts no inliers below 10 (random pairs reach 4-9).
    EXPECT_LT(r.candidates[0].inliers, 10)
        << "expected an appearance-only recall: " << r.reason;
  }
}

// The pairs 4/19 and 10/14 are the most alike in colour of the
// development set; with 19 and 14 registered, 4 and 10 must be misses.
TEST_F(DecisionTest, UnknownObjectOfSimilarColourRejected) {
  for (int obj : {1, 5, 7, 14, 19}) {
    Register(obj, Coil("obj" + std::to_string(obj) + "__0"));
  }
  for (const char* name : {"obj4__0", "obj4__10", "obj10__0", "obj10__10"}) {
    const Recognition r = rec_->Recognize(Coil(name));
    EXPECT_FALSE(r.hit) << name << ": " << r.reason;
    ASSERT_FALSE(r.candidates.empty());
    EXPECT_GT(r.candidates[0].global_similarity, 0.45) << r.reason;
  }
}

// A mirrored copy has the same colours: only local verification can tell
// the two instances apart, and it must.
TEST_F(DecisionTest, LookAlikeToldApartByLocalFeatures) {
  Register(5, Coil("obj5__0"));
  Register(55, Mirrored("obj5__0"));
  Register(7, Coil("obj7__0"));
  const Recognition r = rec_->Recognize(Coil("obj5__10"));
  EXPECT_TRUE(r.hit) << r.reason;
  EXPECT_EQ(r.instance_id.value_or(-1), 5) << r.reason;
  const Recognition m = rec_->Recognize(Mirrored("obj5__10"));
  EXPECT_TRUE(m.hit) << m.reason;
  EXPECT_EQ(m.instance_id.value_or(-1), 55) << m.reason;
  ASSERT_GE(r.candidates.size(), 2u);
  EXPECT_GT(r.candidates[0].inliers, 2 * r.candidates[1].inliers);
}

TEST_F(DecisionTest, MultiFrameRecallFusesTheFrames) {
  for (int obj : {1, 2, 5, 7, 14}) {
    Register(obj, Coil("obj" + std::to_string(obj) + "__0"));
  }
  // Frames of one approach to a known object: fused, a hit on it.
  const std::vector<KeyView> known = {Coil("obj5__10"), Coil("obj5__45"),
                                      Coil("obj5__350")};
  const Recognition r = rec_->Recognize(known);
  EXPECT_TRUE(r.hit) << r.reason;
  EXPECT_EQ(r.instance_id.value_or(-1), 5);
  EXPECT_NE(r.reason.find("3 frame(s)"), std::string::npos) << r.reason;
  // Every single frame agrees with the fused answer when it is a hit.
  for (const KeyView& k : known) {
    const Recognition one = rec_->Recognize(k);
    if (one.hit) {
      EXPECT_EQ(one.instance_id.value_or(-1), 5);
    }
  }
  // Frames of an unknown object stay a miss when fused.
  const std::vector<KeyView> unknown = {Coil("obj10__0"), Coil("obj10__10"),
                                        Coil("obj19__0")};
  EXPECT_FALSE(rec_->Recognize(unknown).hit);
  // The single-frame overload is the one-frame span.
  const Recognition a = rec_->Recognize(known[0]);
  const Recognition b = rec_->Recognize(std::span<const KeyView>(&known[0], 1));
  EXPECT_EQ(a.hit, b.hit);
  EXPECT_EQ(a.confidence, b.confidence);
}

Candidate Evidence(int64_t id, double g, int n, double area = 0.3) {
  Candidate c;
  c.instance_id = id;
  c.global_similarity = g;
  c.hue_similarity = g;
  c.inliers = n;
  c.distinct_inliers = n;
  c.inlier_area = n > 0 ? area : 0.0;
  return c;
}

TEST(DecisionRuleTest, RanksAndAcceptsOnEitherKindOfEvidence) {
  const ScoreModel m;
  const double t = RecognizerConfig{}.accept_threshold;
  // Strong, distinctive colour without inliers: a hit.
  std::vector<Candidate> colour = {Evidence(1, 0.40, 0), Evidence(2, 0.93, 0)};
  const double pc = DecideBest(m, &colour);
  EXPECT_EQ(colour[0].instance_id, 2);
  EXPECT_TRUE(Accept(m, colour, pc, t));
  // The same colour shared with a runner-up: no margin, a miss.
  std::vector<Candidate> crowded = {Evidence(1, 0.91, 0), Evidence(2, 0.93, 0)};
  EXPECT_FALSE(Accept(m, crowded, DecideBest(m, &crowded), t));
  // Verified geometry outranks colour and is a hit on its own.
  std::vector<Candidate> verified = {Evidence(1, 0.60, 0),
                                     Evidence(2, 0.50, 80)};
  const double pv = DecideBest(m, &verified);
  EXPECT_EQ(verified[0].instance_id, 2);
  EXPECT_TRUE(Accept(m, verified, pv, t));
  // A look-alike that verifies as well is not told apart.
  std::vector<Candidate> both = {Evidence(1, 0.60, 0), Evidence(2, 0.50, 20),
                                 Evidence(3, 0.50, 18)};
  DecideBest(m, &both);
  EXPECT_FALSE(Accept(m, both, 0, t));
  // The look-alike ranked third (behind a colour-similar instance without
  // inliers) still counts: the best is judged against the strongest rival.
  std::vector<Candidate> third = {Evidence(1, 0.30, 20), Evidence(2, 0.80, 0),
                                  Evidence(3, 0.30, 18)};
  third[0].global_similarity = third[0].hue_similarity = 0.9;
  DecideBest(m, &third);
  ASSERT_EQ(third[0].instance_id, 1);
  EXPECT_FALSE(Accept(m, third, 0, t));
  // Inliers on structure other instances match as well (few distinct):
  // not decisive, however many they are.
  std::vector<Candidate> shared = {Evidence(1, 0.10, 0), Evidence(2, 0.10, 30)};
  shared[1].distinct_inliers = 4;
  DecideBest(m, &shared);
  ASSERT_EQ(shared[0].instance_id, 2);
  EXPECT_FALSE(Accept(m, shared, 0, t));
  shared[0].distinct_inliers = 30;
  EXPECT_TRUE(Accept(m, shared, 0, t));
  // Ranked first on a few inliers (what unrelated pairs reach) while
  // another instance looks more alike: even a high confidence is a miss,
  // the evidence does not agree. The same inliers with the colour ahead
  // of every rival, or enough distinct inliers to verify, are a hit.
  std::vector<Candidate> spurious = {Evidence(1, 0.50, 0),
                                     Evidence(2, 0.40, 11)};
  DecideBest(m, &spurious);
  ASSERT_EQ(spurious[0].instance_id, 2);
  EXPECT_FALSE(Accept(m, spurious, 0.999, t));
  spurious[0].global_similarity = 0.55;
  EXPECT_TRUE(Accept(m, spurious, 0.999, t));
  spurious[0].global_similarity = 0.40;
  // Hue alone does not agree: unrelated objects share hues.
  spurious[0].hue_similarity = 0.90;
  EXPECT_FALSE(Accept(m, spurious, 0.999, t));
  spurious[0].hue_similarity = 0.40;
  spurious[0].inliers = spurious[0].distinct_inliers = m.verified_inliers;
  EXPECT_TRUE(Accept(m, spurious, 0.999, t));
  // Weak evidence everywhere: a miss.
  std::vector<Candidate> weak = {Evidence(1, 0.45, 0), Evidence(2, 0.40, 0)};
  EXPECT_FALSE(Accept(m, weak, DecideBest(m, &weak), t));
  // Frames fused: mean colour, best verification.
  const Candidate f = FuseFrames(7, {Evidence(7, 0.8, 0), Evidence(7, 0.6, 0)},
                                 {Evidence(7, 0, 30, 0.2)});
  EXPECT_DOUBLE_EQ(f.global_similarity, 0.7);
  EXPECT_EQ(f.inliers, 30);
  EXPECT_DOUBLE_EQ(f.inlier_area, 0.2);
}

}  // namespace
}  // namespace iom::recog
