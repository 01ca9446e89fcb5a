// Internal: evidence of one recall per instance, over the frames of the
// recall and the shortlisted stored views, with a verification budget.
#ifndef IOM_SERVER_RECOG_EVIDENCE_H_
#define IOM_SERVER_RECOG_EVIDENCE_H_

#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include "server/recog/recognizer.h"
#include "server/recog/verify.h"

namespace iom::recog {

struct ViewRef {
  int64_t instance_id = 0;
  const KeyView* key = nullptr;
};

struct EvidenceConfig {
  VerifyConfig verify;
  int max_verifications = 32;
  int decisive_inliers = 40;
  int verify_after_decisive = 3;
};

// Global (colour, optionally mixed with CNN) similarity of query and view.
using GlobalFn = std::function<double(const KeyView&, const KeyView&)>;

// `shortlists[f]` are the views shortlisted for frame f, most promising
// first. Every shortlisted instance gets its colour similarity in every
// frame (the best of its shortlisted views); views are verified round-robin
// over the frames in shortlist order until the budget is spent or one
// verification was decisive and verify_after_decisive more were run.
// Returns one fused candidate per instance (decision.h FuseFrames), in no
// particular order; `verified` (optional) gets the verification count.
std::vector<Candidate> GatherEvidence(
    std::span<const KeyView> queries,
    const std::vector<std::vector<ViewRef>>& shortlists, const GlobalFn& global,
    const EvidenceConfig& config, int* verified = nullptr);

}  // namespace iom::recog

#endif  // IOM_SERVER_RECOG_EVIDENCE_H_
