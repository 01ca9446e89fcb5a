// RecallFlow: one POST /v1/recall (docs/design.md#recall): identify the
// instance (explicit key, QR code, then appearance with an optional VLM
// verifier), answer its procedure or the task's uncovering probe, and log
// the recall.
//
// Thread-safety: one flow per request; the parts it borrows are shared.
#ifndef IOM_SERVER_MEMORY_RECALL_FLOW_H_
#define IOM_SERVER_MEMORY_RECALL_FLOW_H_

#include <optional>
#include <string>
#include <vector>

#include "proto/api.h"
#include "server/memory/flow_deps.h"
#include "server/memory/replies.h"

namespace iom::memory {

class RecallFlow {
 public:
  explicit RecallFlow(FlowDeps deps) : d_(deps) {}
  StatusOr<RecallReply> Run(const RecallRequest& request);

 private:
  struct Key;
  StatusOr<Key> Identify(const RecallRequest& request, const Task& task);
  StatusOr<std::vector<recog::KeyView>> PrepareFrames(
      const RecallRequest& request, std::optional<std::string>* qr_payload);
  recog::Recognition RecognizeFrames(
      const std::vector<recog::KeyView>& keys) const;
  void VerifyWithVlm(const RecallRequest& request, const Task& task, Key& key);

  FlowDeps d_;
};

}  // namespace iom::memory

#endif  // IOM_SERVER_MEMORY_RECALL_FLOW_H_
