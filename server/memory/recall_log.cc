#include "server/memory/recall_log.h"

namespace iom::memory {

using json = nlohmann::json;

json RecallEvidenceJson(const std::string& key_source,
                        const recog::Recognition& recognition,
                        const json& verifier, size_t frames, bool ambiguous) {
  json candidates = json::array();
  for (const recog::Candidate& c : recognition.candidates) {
    candidates.push_back({{"instance_id", c.instance_id},
                          {"score", c.score},
                          {"global_similarity", c.global_similarity},
                          {"inliers", c.inliers},
                          {"inlier_area", c.inlier_area},
                          {"hue_similarity", c.hue_similarity}});
  }
  json out = {{"key_source", key_source},
              {"frames", frames},
              {"ambiguous", ambiguous},
              {"candidates", candidates}};
  if (!verifier.is_null()) out["verifier"] = verifier;
  return out;
}

}  // namespace iom::memory
