#include "server/index_keeper.h"

#include <spdlog/spdlog.h>

#include <chrono>

#include "server/recog/recognizer.h"
#include "server/store/store.h"

namespace iom::daemon {

IndexKeeper::IndexKeeper(store::Store* store, recog::Recognizer* recognizer,
                         std::string path, int interval_s)
    : store_(store),
      recognizer_(recognizer),
      path_(std::move(path)),
      interval_s_(interval_s) {}

IndexKeeper::~IndexKeeper() {
  {
    std::lock_guard lock(mu_);
    stopping_ = true;
  }
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
}

recog::KeyViewLoader IndexKeeper::StoreLoader(store::Store* store) {
  return
      [store](
          int64_t instance_id) -> StatusOr<std::vector<recog::LoadedKeyView>> {
        std::vector<recog::LoadedKeyView> out;
        IOM_RETURN_IF_ERROR(store->Read([&](store::ReadTxn& txn) -> Status {
          IOM_ASSIGN_OR_RETURN(std::vector<store::KeyViewRecord> records,
                               txn.ListKeyViews(instance_id));
          for (const store::KeyViewRecord& r : records) {
            StatusOr<recog::KeyView> key = recog::DecodeKeyView(r.descriptor);
            if (key.ok()) out.push_back({r.id, std::move(key).value()});
          }
          return Status::Ok();
        }));
        return out;
      };
}

StatusOr<uint64_t> IndexKeeper::StoreSeq() const {
  int64_t seq = 0;
  IOM_RETURN_IF_ERROR(store_->Read([&](store::ReadTxn& txn) -> Status {
    IOM_ASSIGN_OR_RETURN(seq, txn.KeyViewChangeSeq());
    return Status::Ok();
  }));
  return static_cast<uint64_t>(seq);
}

void IndexKeeper::SetReason(std::string reason) {
  std::lock_guard lock(mu_);
  reason_ = std::move(reason);
}

void IndexKeeper::BeforeLoad() {
  const auto start = std::chrono::steady_clock::now();
  StatusOr<uint64_t> seq = StoreSeq();
  Status loaded = seq.ok() ? recognizer_->LoadIndex(path_, *seq) : seq.status();
  if (loaded.ok()) {
    loaded_ = true;
    saved_seq_ = *seq;
    SetReason("recognition index: replaying the store's changes");
    spdlog::info("index: loaded path={} ms={}", path_,
                 std::chrono::duration_cast<std::chrono::milliseconds>(
                     std::chrono::steady_clock::now() - start)
                     .count());
    return;
  }
  if (loaded.code() == StatusCode::kNotFound) {
    spdlog::info("index: no saved index, building path={}", path_);
  } else {
    spdlog::warn("index: saved index unusable, rebuilding reason=\"{}\"",
                 loaded.ToString());
  }
  recognizer_->DeferIndexGraph();
  SetReason("recognition index: rebuilding (" + loaded.ToString() + ")");
}

void IndexKeeper::AfterLoad() {
  if (loaded_) {
    const size_t dropped = recognizer_->FinishIndexLoad();
    spdlog::info(
        "index: replayed views={} unchanged_since_save={} "
        "dropped_since_save={}",
        recognizer_->view_count(), recognizer_->views_unchanged_since_save(),
        dropped);
  }
  if (recognizer_->index_complete()) SetReason("");
  thread_ = std::thread([this] { Run(); });
}

void IndexKeeper::Run() {
  if (!recognizer_->index_complete()) {
    const auto start = std::chrono::steady_clock::now();
    Status built = recognizer_->BuildIndexGraph();
    const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(
                        std::chrono::steady_clock::now() - start)
                        .count();
    spdlog::info("index: graph built views={} ms={} status=\"{}\"",
                 recognizer_->view_count(), ms, built.ToString());
    SetReason("");
    if (Status s = Save(); !s.ok()) {
      spdlog::warn("index: save failed=\"{}\"", s.ToString());
    }
  }
  std::unique_lock lock(mu_);
  while (!stopping_) {
    if (interval_s_ <= 0) {
      wake_.wait(lock, [this] { return stopping_; });
      break;
    }
    wake_.wait_for(lock, std::chrono::seconds(interval_s_));
    if (stopping_) break;
    lock.unlock();
    StatusOr<uint64_t> seq = StoreSeq();
    if (seq.ok() && *seq != saved_seq_) {
      if (Status s = Save(); !s.ok()) {
        spdlog::warn("index: periodic save failed=\"{}\"", s.ToString());
      }
    }
    lock.lock();
  }
}

// The sequence is read before the index is copied: the file then holds at
// least the changes up to it, and the replay at the next start settles any
// made in between.
Status IndexKeeper::Save() {
  IOM_ASSIGN_OR_RETURN(uint64_t seq, StoreSeq());
  const auto start = std::chrono::steady_clock::now();
  IOM_RETURN_IF_ERROR(recognizer_->SaveIndex(path_, seq));
  saved_seq_ = seq;
  spdlog::info("index: saved path={} seq={} views={} ms={}", path_, seq,
               recognizer_->view_count(),
               std::chrono::duration_cast<std::chrono::milliseconds>(
                   std::chrono::steady_clock::now() - start)
                   .count());
  return Status::Ok();
}

void IndexKeeper::Stop() {
  {
    std::lock_guard lock(mu_);
    if (stopping_) return;
    stopping_ = true;
  }
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
  if (!recognizer_->index_complete()) return;  // a rebuild never finished
  if (Status s = Save(); !s.ok()) {
    spdlog::warn("index: save at shutdown failed=\"{}\"", s.ToString());
  }
}

bool IndexKeeper::complete() const { return recognizer_->index_complete(); }

std::string IndexKeeper::not_ready_reason() const {
  if (complete()) return "";
  std::lock_guard lock(mu_);
  return reason_;
}

}  // namespace iom::daemon
