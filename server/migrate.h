// `iomd migrate`: copies one store into another (typically the SQLite
// memory of a single iomd into PostgreSQL) and verifies it, table by table
// (server/store/copy.h; docs/operations.md#migrate).
//
//   iomd migrate --from URL [--to URL] [--verify-only] [--batch-rows N]
//
// --to defaults to $IOM_DATABASE_URL, so a password need not appear on a
// command line. Both stores are opened as iomd opens them (migrated to
// this binary's schema; a newer one is refused). Stop every iomd using the
// target first.
//
// Exit codes: 0 copied and verified; 1 a verification mismatch or an error
// (store unavailable, schema too new, unique clash); 2 usage.
#ifndef IOM_SERVER_MIGRATE_H_
#define IOM_SERVER_MIGRATE_H_

#include <ostream>

namespace iom::daemon {

// `argv[0]` is "migrate". The report goes to `out`, errors to `err`. URLs
// are printed redacted.
int RunMigrate(int argc, char** argv, std::ostream& out, std::ostream& err);

}  // namespace iom::daemon

#endif  // IOM_SERVER_MIGRATE_H_
