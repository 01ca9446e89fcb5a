// Internal: which key views of an instance to keep (Recognizer::
// DecideKeyView), as a pure function of the views' similarities.
//
// Policy: a new view is skipped when a stored view of the instance is as
// similar as novelty_threshold (about the same viewpoint: it adds nothing).
// Otherwise it is added while the instance has fewer than max_views views.
// At the cap, the most redundant view goes: each stored view's redundancy
// is its similarity to its nearest sibling (ties: mean similarity to the
// others), the new view's is its similarity to its nearest stored view. If
// the new view is the most redundant it is skipped, else it replaces the
// most redundant stored view. The instance's first view (lowest view id,
// the registration view a user chose) is never replaced.
#ifndef IOM_SERVER_RECOG_KEY_VIEW_POLICY_H_
#define IOM_SERVER_RECOG_KEY_VIEW_POLICY_H_

#include <cstdint>
#include <vector>

#include "server/recog/recognizer.h"

namespace iom::recog {

struct StoredViewSimilarity {
  int64_t view_id = 0;
  double to_new = 0;  // fused pair score of the new view against this one
  // Against the other stored views (filled at the cap only).
  double nearest_sibling = 0;
  double mean_sibling = 0;
};

// True when the siblings' similarities are needed (the cap is reached and
// the new view is not a near duplicate).
bool NeedsSiblings(const std::vector<StoredViewSimilarity>& views,
                   int max_views, double novelty_threshold);

KeyViewDecision ChooseKeyView(const std::vector<StoredViewSimilarity>& views,
                              int max_views, double novelty_threshold);

}  // namespace iom::recog

#endif  // IOM_SERVER_RECOG_KEY_VIEW_POLICY_H_
