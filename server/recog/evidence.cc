#include "server/recog/evidence.h"

#include <algorithm>
#include <map>
#include <set>

#include "server/recog/decision.h"

namespace iom::recog {
namespace {

struct PerInstance {
  std::vector<Candidate> appearance;  // best colour similarities per frame
  std::vector<Candidate> verified;
};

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
  for (size_t rank = 0; rank < longest; ++rank) {
    for (size_t f = 0; f < shortlists.size() && f < queries.size(); ++f) {
      if (rank >= shortlists[f].size()) continue;
      if (done >= config.max_verifications ||
          after_decisive >= config.verify_after_decisive) {
        break;
      }
      const ViewRef& v = shortlists[f][rank];
      if (!tried.insert({f, v.key}).second) continue;
      const LocalMatch m = VerifyLocal(queries[f], *v.key, config.verify);
      ++done;
      if (after_decisive >= 0) ++after_decisive;
      if (m.inliers >= config.decisive_inliers && after_decisive < 0) {
        after_decisive = 0;
      }
      if (m.inliers > 0) {
        by_instance[v.instance_id].verified.push_back(
            Candidate{v.instance_id, 0, 0, m.inliers, m.inlier_area});
      }
    }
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
