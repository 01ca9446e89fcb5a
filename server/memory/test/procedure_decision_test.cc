#include "server/memory/procedure_decision.h"

#include <gtest/gtest.h>

namespace iom::memory {
namespace {

const Procedure kOpen = {"open-door"};
const Procedure kRelease = {"release-latch", "open-door"};

DistilledProcedure Revealed(const Procedure& k) {
  DistilledProcedure d;
  d.procedure = k;
  d.optimal = {k};
  d.reason = "revealed";
  return d;
}

store::ProcedureRecord Stored(const Procedure& k, int contradictions = 0,
                              bool ambiguous = false) {
  store::ProcedureRecord r;
  r.task = "microwave";
  r.procedure = k;
  r.version = 1;
  r.contradictions = contradictions;
  r.ambiguous = ambiguous;
  return r;
}

TEST(ProcedureDecisionTest, FirstRevelationIsStored) {
  const auto d = DecideProcedure("microwave", std::nullopt, std::nullopt,
                                 Revealed(kRelease), 2, 7);
  EXPECT_EQ(d.kind, ProcedureDecision::Kind::kSet);
  EXPECT_EQ(d.change.procedure, kRelease);
  EXPECT_EQ(d.change.encounter_id, 7);
  EXPECT_FALSE(d.self_correction);
}

TEST(ProcedureDecisionTest, AgreementKeepsTheProcedure) {
  const auto d =
      DecideProcedure("microwave", Stored(kOpen), kOpen, Revealed(kOpen), 2, 8);
  EXPECT_EQ(d.kind, ProcedureDecision::Kind::kFlagsOnly);
  EXPECT_EQ(d.flags.contradictions, 0);
}

TEST(ProcedureDecisionTest, ContradictionSelfCorrects) {
  const auto d = DecideProcedure("microwave", Stored(kOpen), kOpen,
                                 Revealed(kRelease), 2, 9);
  EXPECT_EQ(d.kind, ProcedureDecision::Kind::kSet);
  EXPECT_TRUE(d.self_correction);
  EXPECT_EQ(d.change.procedure, kRelease);
  EXPECT_EQ(d.flags.contradictions, 1);
  ASSERT_TRUE(d.previous);
  EXPECT_EQ(*d.previous, kOpen);
  EXPECT_NE(d.reason.find("self-correction"), std::string::npos);
}

TEST(ProcedureDecisionTest, RepeatedContradictionMarksAmbiguousWithoutFlip) {
  const auto d = DecideProcedure("microwave", Stored(kRelease, 1), kRelease,
                                 Revealed(kOpen), 2, 10);
  EXPECT_EQ(d.kind, ProcedureDecision::Kind::kFlagsOnly);
  EXPECT_TRUE(d.marked_ambiguous);
  EXPECT_TRUE(d.flags.ambiguous);
  EXPECT_EQ(d.flags.contradictions, 2);
  // Already ambiguous: counted, not flipped, not re-marked.
  const auto again = DecideProcedure("microwave", Stored(kRelease, 2, true),
                                     kRelease, Revealed(kOpen), 2, 11);
  EXPECT_EQ(again.kind, ProcedureDecision::Kind::kFlagsOnly);
  EXPECT_FALSE(again.marked_ambiguous);
  EXPECT_EQ(again.flags.contradictions, 3);
}

TEST(ProcedureDecisionTest, ProbeOnAKnownInstanceJudgesTheStoredProcedure) {
  // The robot did not run the memory's procedure; the revelation still
  // shows the stored one is wrong.
  const auto d = DecideProcedure("microwave", Stored(kOpen), std::nullopt,
                                 Revealed(kRelease), 2, 12);
  EXPECT_EQ(d.kind, ProcedureDecision::Kind::kSet);
  EXPECT_EQ(d.change.procedure, kRelease);
}

}  // namespace
}  // namespace iom::memory
