// OpenPgStore: the PostgreSQL branch of OpenStore (server/store/
// open_store.h), with the backend's settings taken from the environment
// (docs/operations.md#postgresql-backend):
//   IOM_DATABASE_PASSWORD_FILE        a file holding the password
//   IOM_DATABASE_POOL_SIZE            connections per iomd (default 8)
//   IOM_DATABASE_POOL_WAIT_MS         wait for a free one (default 5000)
//   IOM_DATABASE_STATEMENT_TIMEOUT_MS per statement (default 10000)
//   IOM_DATABASE_CONNECT_TIMEOUT_S    per connect (default 5)
//   IOM_REPLICA_ID                    who claims jobs (default: host name)
// libpq's own PGPASSWORD / PGPASSFILE and the URL's connect_timeout=
// and options= parameters work as libpq documents (the URL wins over the
// defaults above).
//
// Thread-safety: reads the environment; call it before starting threads
// that change it.
#ifndef IOM_SERVER_STORE_PG_OPEN_H_
#define IOM_SERVER_STORE_PG_OPEN_H_

#include <memory>
#include <string>

#include "proto/clock.h"
#include "proto/status.h"
#include "server/store/pg/store.h"

namespace iom::store::pg {

// kInvalidArgument for a malformed setting (naming it).
StatusOr<PgStoreOptions> PgStoreOptionsFromEnv(const std::string& url,
                                               const Clock* clock);

StatusOr<std::unique_ptr<Store>> OpenPgStore(const std::string& url,
                                             const Clock* clock);

}  // namespace iom::store::pg

#endif  // IOM_SERVER_STORE_PG_OPEN_H_
