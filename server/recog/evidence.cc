#include "server/recog/evidence.h"

#include <algorithm>
#include <map>
#include <set>

#include "server/recog/decision.h"
#include "server/recog/shape_cue.h"

namespace iom::recog {
namespace {

struct PerInstance {
  std::vector<Candidate> appearance;  // best colour similarities per frame
  std::vector<Candidate> verified;
};

// A query keypoint is distinctive for an instance when its match there is
// clearly closer than its nearest descriptor in any other verified
// instance (Lowe's ratio, across the gallery instead of within one view).
constexpr double kGalleryRatio = 0.8;

// One verification that counted inliers, kept until every instance's
// nearest distances are known.
struct Verified {
  size_t frame;
  int64_t instance_id;
  LocalMatch match;
};

// Per frame and instance: each query keypoint's nearest stored descriptor
// over the instance's verified views.
using NearestByInstance =
    std::map<std::pair<size_t, int64_t>, std::vector<int>>;

void KeepNearest(size_t frame, int64_t id, const std::vector<int>& nearest,
                 NearestByInstance* out) {
  std::vector<int>& n = (*out)[{frame, id}];
  if (n.empty()) n.assign(nearest.size(), 1 << 30);
  for (size_t k = 0; k < n.size() && k < nearest.size(); ++k) {
    n[k] = std::min(n[k], nearest[k]);
  }
}

int DistinctInliers(const Verified& v, const NearestByInstance& nearest) {
  int distinct = 0;
  for (int k : v.match.inlier_queries) {
    int rival = 1 << 30;
    for (const auto& [key, n] : nearest) {
      if (key.first != v.frame || key.second == v.instance_id) continue;
      if (static_cast<size_t>(k) < n.size()) rival = std::min(rival, n[k]);
    }
    distinct += v.match.nearest[k] < kGalleryRatio * rival;
  }
  return distinct;
}

// Colour of every shortlisted instance in every frame: cheap (216 floats
// per view), and a fused recall must judge each frame's view of each
// candidate, not only the frames that shortlisted it.
std::map<int64_t, PerInstance> ColourOfEveryFrame(
    std::span<const KeyView> queries,
    const std::vector<std::vector<ViewRef>>& shortlists,
    const GlobalFn& global) {
  std::map<int64_t, PerInstance> out;
  std::set<const KeyView*> seen;
  for (const std::vector<ViewRef>& list : shortlists) {
    for (const ViewRef& v : list) {
      if (!seen.insert(v.key).second) continue;
      PerInstance& p = out[v.instance_id];
      p.appearance.resize(queries.size());
      for (size_t f = 0; f < queries.size(); ++f) {
        Candidate& a = p.appearance[f];
        a.global_similarity =
            std::max(a.global_similarity, global(queries[f], *v.key));
        a.hue_similarity = std::max(
            a.hue_similarity, HueSimilarity(queries[f].global, v.key->global));
        a.shape_similarity =
            std::max(a.shape_similarity,
                     ShapeSimilarity(queries[f].shape, v.key->shape));
      }
    }
  }
  return out;
}

}  // namespace

std::vector<Candidate> GatherEvidence(
    std::span<const KeyView> queries,
    const std::vector<std::vector<ViewRef>>& shortlists, const GlobalFn& global,
    const EvidenceConfig& config, int* verified) {
  std::map<int64_t, PerInstance> by_instance =
      ColourOfEveryFrame(queries, shortlists, global);
  size_t longest = 0;
  for (const auto& list : shortlists) longest = std::max(longest, list.size());
  int done = 0, after_decisive = -1;
  std::set<std::pair<size_t, const KeyView*>> tried;
  std::vector<Verified> found;
  NearestByInstance nearest;
  for (size_t rank = 0; rank < longest; ++rank) {
    for (size_t f = 0; f < shortlists.size() && f < queries.size(); ++f) {
      if (rank >= shortlists[f].size()) continue;
      if (done >= config.max_verifications ||
          after_decisive >= config.verify_after_decisive) {
        break;
      }
      const ViewRef& v = shortlists[f][rank];
      if (!tried.insert({f, v.key}).second) continue;
      LocalMatch m = VerifyLocal(queries[f], *v.key, config.verify);
      if (!m.nearest.empty())
        KeepNearest(f, v.instance_id, m.nearest, &nearest);
      ++done;
      if (after_decisive >= 0) ++after_decisive;
      if (m.inliers >= config.decisive_inliers && after_decisive < 0) {
        after_decisive = 0;
      }
      if (m.weak_inliers > 0) found.push_back({f, v.instance_id, std::move(m)});
    }
  }
  for (const Verified& v : found) {
    Candidate c{v.instance_id, 0, 0, v.match.inliers, v.match.inlier_area};
    c.distinct_inliers = DistinctInliers(v, nearest);
    c.weak_inliers = v.match.weak_inliers;
    c.coverage = v.match.coverage;
    by_instance[v.instance_id].verified.push_back(c);
  }
  if (verified != nullptr) *verified = done;
  std::vector<Candidate> out;
  out.reserve(by_instance.size());
  for (const auto& [id, p] : by_instance) {
    out.push_back(FuseFrames(id, p.appearance, p.verified));
  }
  return out;
}

}  // namespace iom::recog
