// `iomctl migrate ...`: the store copy of docs/operations.md#migrate. It
// needs the server's store code, which iomctl (a REST client) must not
// link, so it runs `iomd migrate ...` in its place: the iomd beside this
// iomctl, else the first on PATH. Arguments, output and exit code are
// iomd's (0 verified, 1 mismatch or error, 2 usage).
#ifndef IOM_CLIENT_IOMCTL_MIGRATE_H_
#define IOM_CLIENT_IOMCTL_MIGRATE_H_

namespace iom::ctl {

// `argv[0]` is "migrate". Returns only when iomd could not be run (after
// printing why): then 1.
int ExecIomdMigrate(int argc, char** argv);

}  // namespace iom::ctl

#endif  // IOM_CLIENT_IOMCTL_MIGRATE_H_
