#include "server/memory/key_view_gate.h"

#include <cstdlib>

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

StatusOr<std::string> KeyViewGate::Thumbnail(std::string_view frame) const {
  return recog::FrameThumbnail(frame, kThumbWidth, kThumbHeight,
                               recognizer_->config().limits);
}

double KeyViewGate::ThumbnailDistance(std::string_view a, std::string_view b) {
  if (a.size() != b.size() || a.empty()) return 255.0;
  int64_t sum = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    sum += std::abs(static_cast<int>(static_cast<unsigned char>(a[i])) -
                    static_cast<int>(static_cast<unsigned char>(b[i])));
  }
  return static_cast<double>(sum) / static_cast<double>(a.size());
}

bool KeyViewGate::JudgedAlike(int64_t instance_id,
                              std::string_view thumbnail) const {
  std::lock_guard<std::mutex> lock(thumbs_mu_);
  auto it = thumbs_.find(instance_id);
  if (it == thumbs_.end()) return false;
  for (const std::string& seen : it->second) {
    if (ThumbnailDistance(seen, thumbnail) <= kNearDuplicate) return true;
  }
  return false;
}

void KeyViewGate::RememberJudged(int64_t instance_id, std::string thumbnail) {
  std::lock_guard<std::mutex> lock(thumbs_mu_);
  auto [it, inserted] = thumbs_.try_emplace(instance_id);
  if (inserted) {
    thumb_order_.push_back(instance_id);
    if (thumb_order_.size() > kThumbInstances) {
      thumbs_.erase(thumb_order_.front());
      thumb_order_.pop_front();
    }
  }
  it->second.push_back(std::move(thumbnail));
  if (it->second.size() > kThumbsPerInstance) it->second.pop_front();
}

}  // namespace iom::memory
