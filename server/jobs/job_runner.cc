#include "server/jobs/job_runner.h"

#include <spdlog/spdlog.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>

namespace iom::jobs {

JobRunner::JobRunner(store::Store* store, const Clock* clock,
                     JobRunnerOptions options)
    : store_(store), clock_(clock), options_(options) {}

JobRunner::~JobRunner() { Stop(); }

void JobRunner::Register(const std::string& kind,
                         std::unique_ptr<JobHandler> handler) {
  handlers_[kind] = std::move(handler);
}

Status JobRunner::Start() {
  int64_t requeued = 0;
  IOM_RETURN_IF_ERROR(store_->Write([&](store::WriteTxn& txn) -> Status {
    IOM_ASSIGN_OR_RETURN(requeued, txn.RequeueRunningJobs(options_.kinds));
    return Status::Ok();
  }));
  if (requeued > 0) {
    spdlog::info("jobs: requeued={} interrupted jobs resumed", requeued);
  }
  for (int i = 0; i < std::max(1, options_.workers); ++i) {
    workers_.emplace_back([this] { WorkerLoop(); });
  }
  return Status::Ok();
}

void JobRunner::Notify() {
  std::lock_guard<std::mutex> lock(mu_);
  notified_ = true;
  cv_.notify_one();
}

void JobRunner::Stop() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stopping_ = true;
  }
  cv_.notify_all();
  for (std::thread& t : workers_) t.join();
  workers_.clear();
}

StatusOr<bool> JobRunner::RunOnce() {
  std::optional<store::JobRecord> job;
  IOM_RETURN_IF_ERROR(store_->Write([&](store::WriteTxn& txn) -> Status {
    IOM_ASSIGN_OR_RETURN(
        job,
        txn.ClaimNextJob(clock_->NowMs() - options_.hold_ms, options_.kinds));
    return Status::Ok();
  }));
  if (!job) return false;
  auto handler = handlers_.find(job->kind);
  Status result =
      handler == handlers_.end()
          ? FailedPrecondition("no handler for job kind '" + job->kind + "'")
          : handler->second->Run(*job);
  IOM_RETURN_IF_ERROR(Settle(*job, result));
  return true;
}

Status JobRunner::Settle(const store::JobRecord& job, const Status& result) {
  if (result.ok()) {
    ++completed_;
    return WriteOutcome([&](store::WriteTxn& txn) {
      return txn.FinishJob(job.id, store::JobState::kDone, "");
    });
  }
  const bool retry =
      IsRetryable(result.code()) && job.attempts < options_.max_attempts;
  if (retry) {
    ++retried_;
    const int shift = static_cast<int>(std::min<int64_t>(job.attempts - 1, 20));
    const int64_t delay =
        std::min(options_.backoff_max_ms, options_.backoff_initial_ms << shift);
    spdlog::warn("jobs: job={} kind={} attempt={} retry_in_ms={} error=\"{}\"",
                 job.id, job.kind, job.attempts, delay, result.ToString());
    return WriteOutcome([&](store::WriteTxn& txn) {
      return txn.RescheduleJob(job.id, clock_->NowMs() + delay,
                               result.ToString());
    });
  }
  ++given_up_;
  spdlog::error("jobs: job={} kind={} attempts={} gave_up error=\"{}\"", job.id,
                job.kind, job.attempts, result.ToString());
  IOM_RETURN_IF_ERROR(WriteOutcome([&](store::WriteTxn& txn) {
    return txn.FinishJob(job.id, store::JobState::kFailed, result.ToString());
  }));
  if (auto handler = handlers_.find(job.kind); handler != handlers_.end()) {
    handler->second->GiveUp(job, result);
  }
  return Status::Ok();
}

Status JobRunner::WriteOutcome(
    const std::function<Status(store::WriteTxn&)>& fn) {
  // A job whose outcome is never written stays "running" in the store, and
  // only a restart (RequeueRunningJobs) would pick it up again.
  for (;;) {
    Status written = store_->Write(fn);
    if (written.ok() || !IsRetryable(written.code())) return written;
    spdlog::warn("jobs: cannot record a job outcome, retrying error=\"{}\"",
                 written.ToString());
    std::unique_lock<std::mutex> lock(mu_);
    if (cv_.wait_for(lock, std::chrono::milliseconds(options_.poll_interval_ms),
                     [&] { return stopping_; })) {
      return written;
    }
  }
}

void JobRunner::WorkerLoop() {
  if (options_.nice != 0) {
    // On Linux a thread's niceness is its own (setpriority on its tid).
    const auto tid = static_cast<id_t>(::syscall(SYS_gettid));
    if (::setpriority(PRIO_PROCESS, tid,
                      ::getpriority(PRIO_PROCESS, tid) + options_.nice) != 0) {
      spdlog::warn("jobs: cannot lower the workers' priority (nice {})",
                   options_.nice);
    }
  }
  while (true) {
    {
      std::lock_guard<std::mutex> lock(mu_);
      if (stopping_) return;
      notified_ = false;
    }
    StatusOr<bool> ran = RunOnce();
    if (!ran.ok()) {
      spdlog::error("jobs: queue error=\"{}\"", ran.status().ToString());
    }
    if (ran.ok() && *ran) continue;  // drain what is due
    std::unique_lock<std::mutex> lock(mu_);
    cv_.wait_for(lock, std::chrono::milliseconds(options_.poll_interval_ms),
                 [&] { return stopping_ || notified_; });
  }
}

}  // namespace iom::jobs
