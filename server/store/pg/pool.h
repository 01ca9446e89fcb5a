// Pool: a bounded set of PostgreSQL connections shared by the threads of
// one PgStore.
//
// At most `size` connections exist; Acquire waits up to `wait_ms` for one
// to be free and then fails with kUnavailable (the API answers 503 with
// Retry-After rather than queueing without bound). Connections are opened
// lazily, so a store can start while the server is briefly away, and a
// connection found broken when it is returned is closed and its slot freed:
// the next Acquire opens a fresh one (reconnect).
//
// Ownership: the Pool owns its connections; a Lease borrows one and must
// not outlive the Pool. Thread-safety: Acquire and Lease destruction are
// safe from any thread; a leased Conn belongs to its holder.
#ifndef IOM_SERVER_STORE_PG_POOL_H_
#define IOM_SERVER_STORE_PG_POOL_H_

#include <condition_variable>
#include <memory>
#include <mutex>
#include <vector>

#include "proto/status.h"
#include "server/store/pg/conn.h"

namespace iom::store::pg {

struct PoolOptions {
  ConnOptions conn = {};
  int size = 8;        // at least 1
  int wait_ms = 5000;  // how long Acquire waits for a free connection
};

class Pool {
 public:
  class Lease {
   public:
    Lease(Lease&& other) noexcept
        : pool_(other.pool_), conn_(std::move(other.conn_)) {
      other.pool_ = nullptr;
    }
    Lease& operator=(Lease&&) = delete;
    ~Lease();
    Conn& conn() { return *conn_; }
    Conn* operator->() { return conn_.get(); }

   private:
    friend class Pool;
    Lease(Pool* pool, std::unique_ptr<Conn> conn)
        : pool_(pool), conn_(std::move(conn)) {}
    Pool* pool_;
    std::unique_ptr<Conn> conn_;
  };

  explicit Pool(PoolOptions options);
  Pool(const Pool&) = delete;
  Pool& operator=(const Pool&) = delete;

  // A healthy connection, or kUnavailable (server down, pool exhausted for
  // wait_ms), kUnauthenticated (credentials refused).
  StatusOr<Lease> Acquire();
  // Closes every idle connection: after one was found broken (the server
  // restarted) the others are most likely broken too, and each would fail
  // one more request.
  void DropIdle();
  // Connections currently open (idle or leased); for tests and /metrics.
  int open_connections();

 private:
  void Release(std::unique_ptr<Conn> conn);

  const PoolOptions options_;
  std::mutex mu_;
  std::condition_variable cv_;
  std::vector<std::unique_ptr<Conn>> idle_;  // guarded by mu_
  int open_ = 0;                             // guarded by mu_; idle + leased
};

}  // namespace iom::store::pg

#endif  // IOM_SERVER_STORE_PG_POOL_H_
