// JobRunner: works the store's durable job queue (the VLM distillation jobs
// of encounters posted without usable outcomes).
//
// Several runners may share the queue, each working its own kinds.
// A job is claimed inside a write transaction (state running, attempts+1),
// run outside any transaction, then finished, rescheduled with exponential
// backoff, or given up after `max_attempts`. Jobs left running by a crash are
// requeued at Start(), so a job is never lost; it may run more than once, so
// handlers must be idempotent (a distillation is: it writes the same K̂).
//
// Ownership: borrows the Store and Clock, which must outlive the runner.
// Thread-safety: Register before Start; Notify/Stop from any thread.
#ifndef IOM_SERVER_JOBS_JOB_RUNNER_H_
#define IOM_SERVER_JOBS_JOB_RUNNER_H_

#include <atomic>
#include <condition_variable>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "proto/clock.h"
#include "proto/status.h"
#include "server/store/store.h"

namespace iom::jobs {

class JobHandler {
 public:
  virtual ~JobHandler() = default;
  // OK: done. A retryable code (IsRetryable): try again later. Any other
  // code: the job cannot succeed and is given up at once.
  virtual Status Run(const store::JobRecord& job) = 0;
  // Called once when the job is given up, with the last error, so the
  // handler can mark what the job was for (the encounter's distillation).
  virtual void GiveUp(const store::JobRecord& job, const Status& last) = 0;
};

struct JobRunnerOptions {
  int workers = 1;
  int max_attempts = 5;
  int64_t backoff_initial_ms = 2000;
  int64_t backoff_max_ms = 5 * 60 * 1000;
  int64_t poll_interval_ms = 1000;  // also catches jobs enqueued elsewhere
  // Only jobs of these kinds are claimed and, at Start, requeued; empty:
  // every kind. Runners with disjoint kinds share one queue, so a slow kind
  // (VLM distillation) does not hold up a fast one (key views).
  std::vector<std::string> kinds = {};
  // A job is claimed only once it has been due this long. For holding
  // background work back behind bursts of posts (and, in tests, for
  // killing the daemon while a job is certainly still queued).
  int64_t hold_ms = 0;
  // Niceness added to the worker threads (Linux: per thread). Background
  // work then takes the CPU the request threads leave, so a queue of it
  // does not lengthen the answers' latency; 0: the daemon's priority.
  int nice = 0;
};

class JobRunner {
 public:
  JobRunner(store::Store* store, const Clock* clock, JobRunnerOptions options);
  ~JobRunner();
  JobRunner(const JobRunner&) = delete;
  JobRunner& operator=(const JobRunner&) = delete;

  // Takes ownership of the handler for jobs of `kind`.
  void Register(const std::string& kind, std::unique_ptr<JobHandler> handler);
  // Requeues interrupted jobs and starts the worker threads.
  Status Start();
  // Wakes a worker: a job was just enqueued.
  void Notify();
  // Lets running jobs finish, then joins the workers.
  void Stop();
  // Claims and runs one due job on the calling thread; false if none was
  // due. For tests and tools.
  StatusOr<bool> RunOnce();

  int64_t completed() const { return completed_; }
  int64_t retried() const { return retried_; }
  int64_t given_up() const { return given_up_; }

 private:
  void WorkerLoop();
  Status Settle(const store::JobRecord& job, const Status& result);
  // Writes a job's outcome, retrying every poll interval while the store
  // fails for a passing reason (disk full, I/O error) and the runner runs.
  Status WriteOutcome(const std::function<Status(store::WriteTxn&)>& fn);

  store::Store* store_;
  const Clock* clock_;
  JobRunnerOptions options_;
  std::map<std::string, std::unique_ptr<JobHandler>> handlers_;
  std::mutex mu_;
  std::condition_variable cv_;
  bool stopping_ = false;  // guarded by mu_
  bool notified_ = false;  // guarded by mu_
  std::vector<std::thread> workers_;
  std::atomic<int64_t> completed_{0};
  std::atomic<int64_t> retried_{0};
  std::atomic<int64_t> given_up_{0};
};

}  // namespace iom::jobs

#endif  // IOM_SERVER_JOBS_JOB_RUNNER_H_
