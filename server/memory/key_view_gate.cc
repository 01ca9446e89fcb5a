#include "server/memory/key_view_gate.h"

#include "server/memory/frames.h"
#include "server/recog/image.h"

namespace iom::memory {

KeyViewDecision KeyViewGate::Decide(int64_t instance_id,
                                    const recog::KeyView& key) const {
  StatusOr<recog::KeyViewDecision> d =
      recognizer_->DecideKeyView(instance_id, key);
  if (!d.ok()) return {KeyViewDecision::kSkip, 0};  // another key format
  switch (d->action) {
    case recog::KeyViewDecision::Action::kAdd:
      return {KeyViewDecision::kAdd, 0};
    case recog::KeyViewDecision::Action::kReplace:
      return {KeyViewDecision::kReplace, d->replace_view_id};
    case recog::KeyViewDecision::Action::kSkip:
      break;
  }
  return {KeyViewDecision::kSkip, 0};
}

std::unique_lock<std::mutex> KeyViewGate::Lock(int64_t instance_id) {
  const size_t stripe = static_cast<uint64_t>(instance_id) % locks_.size();
  return std::unique_lock<std::mutex>(locks_[stripe]);
}

StatusOr<std::string> KeyViewGate::Jpeg(
    std::string_view frame, const std::optional<FrameRegion>& region) const {
  if (region) {
    // What the key describes: the region's bounding box. Encoded only for
    // the frames that become views, not for every frame keyed.
    IOM_ASSIGN_OR_RETURN(
        recog::PreparedImage prepared,
        recognizer_->Prepare(frame, PrepareOptionsFor(region, QrMode::kNever,
                                                      /*key_view_jpeg=*/true)));
    return std::move(prepared.key_view_jpeg);
  }
  const recog::RecognizerConfig& c = recognizer_->config();
  return recog::NormalizeToJpeg(frame, c.key_view_jpeg_max_side,
                                c.key_view_jpeg_quality, c.limits);
}

}  // namespace iom::memory
