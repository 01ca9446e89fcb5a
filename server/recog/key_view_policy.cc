#include "server/recog/key_view_policy.h"

#include <algorithm>
#include <cstdio>
#include <string>

namespace iom::recog {
namespace {

std::string Fixed(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.4f", v);
  return buf;
}

double Nearest(const std::vector<StoredViewSimilarity>& views) {
  double best = 0;
  for (const StoredViewSimilarity& v : views) best = std::max(best, v.to_new);
  return best;
}

// More redundant first: nearest sibling, then mean similarity.
bool MoreRedundant(const StoredViewSimilarity& a,
                   const StoredViewSimilarity& b) {
  if (a.nearest_sibling != b.nearest_sibling) {
    return a.nearest_sibling > b.nearest_sibling;
  }
  return a.mean_sibling > b.mean_sibling;
}

}  // namespace

bool NeedsSiblings(const std::vector<StoredViewSimilarity>& views,
                   int max_views, double novelty_threshold) {
  return views.size() >= static_cast<size_t>(max_views) &&
         Nearest(views) < novelty_threshold;
}

KeyViewDecision ChooseKeyView(const std::vector<StoredViewSimilarity>& views,
                              int max_views, double novelty_threshold) {
  KeyViewDecision d;
  d.nearest = Nearest(views);
  if (!views.empty() && d.nearest >= novelty_threshold) {
    d.action = KeyViewDecision::Action::kSkip;
    d.reason = "skip: as similar as " + Fixed(d.nearest) +
               " to a stored view (novelty threshold " +
               Fixed(novelty_threshold) + ")";
    return d;
  }
  if (views.size() < static_cast<size_t>(max_views)) {
    d.action = KeyViewDecision::Action::kAdd;
    d.reason = "add: view " + std::to_string(views.size() + 1) + " of at most " +
               std::to_string(max_views) + ", nearest stored view " +
               Fixed(d.nearest);
    return d;
  }
  int64_t first = views.front().view_id;
  for (const StoredViewSimilarity& v : views) first = std::min(first, v.view_id);
  const StoredViewSimilarity* victim = nullptr;
  for (const StoredViewSimilarity& v : views) {
    if (v.view_id == first) continue;
    if (victim == nullptr || MoreRedundant(v, *victim)) victim = &v;
  }
  if (victim == nullptr || victim->nearest_sibling <= d.nearest) {
    d.action = KeyViewDecision::Action::kSkip;
    d.reason = "skip: at the cap of " + std::to_string(max_views) +
               " views and the new view (nearest " + Fixed(d.nearest) +
               ") is the most redundant";
    return d;
  }
  d.action = KeyViewDecision::Action::kReplace;
  d.replace_view_id = victim->view_id;
  d.reason = "replace view " + std::to_string(victim->view_id) +
             ": at the cap of " + std::to_string(max_views) +
             " views, it is the most redundant (nearest sibling " +
             Fixed(victim->nearest_sibling) + " > new view's nearest " +
             Fixed(d.nearest) + ")";
  return d;
}

}  // namespace iom::recog
