#!/usr/bin/env bash
# A throwaway PostgreSQL 15 cluster for the tests (the ctest fixture
# iom_pg_cluster, server/store/pg/CMakeLists.txt).
#   pg_cluster.sh start STATE_DIR   initdb + start; writes STATE_DIR/url
#   pg_cluster.sh stop STATE_DIR    stop and delete the cluster
#   pg_cluster.sh pause STATE_DIR   stop the server, keep its data
#   pg_cluster.sh resume STATE_DIR  start the paused server again
# The cluster lives in a fresh /tmp/iom-pg-XXXXXX (not the build tree: CI
# clones under /root, which the unprivileged server user cannot enter) and
# listens on a unix socket there only (listen_addresses=''), so parallel
# runs never collide on a port. initdb refuses root: as root the cluster is
# created and run by the `postgres` user of Debian's package. The admin role
# `iom` is trusted on the socket; any other role needs its password (scram),
# which the credential tests rely on. fsync is off: a test cluster need not
# survive power loss. Missing binaries fail loudly (exit 1), never skip.
set -euo pipefail
cmd=${1:?usage: pg_cluster.sh start|stop|pause|resume STATE_DIR}
state=${2:?usage: pg_cluster.sh start|stop|pause|resume STATE_DIR}

bindir=${IOM_PG_BINDIR:-/usr/lib/postgresql/15/bin}
for tool in initdb pg_ctl postgres; do
  if [ ! -x "$bindir/$tool" ]; then
    echo "pg_cluster: FAIL: $bindir/$tool missing; install postgresql-15" \
      "(scripts/install-deps) or set IOM_PG_BINDIR" >&2
    exit 1
  fi
done

as_owner() {
  if [ "$(id -u)" -eq 0 ]; then
    setpriv --reuid=postgres --regid=postgres --clear-groups \
      --reset-env -- env PATH=/usr/bin:/bin "$@"
  else
    "$@"
  fi
}

stop_cluster() {
  [ -f "$state/base" ] || return 0
  local base
  base=$(cat "$state/base")
  if [ -d "$base/data" ]; then
    as_owner "$bindir/pg_ctl" -D "$base/data" -m immediate -w -t 30 stop \
      >/dev/null 2>&1 || true
  fi
  case "$base" in /tmp/iom-pg-*) rm -rf "$base" ;; esac
  rm -f "$state/base" "$state/url"
}

case "$cmd" in
  start)
    mkdir -p "$state"
    stop_cluster  # a cluster left by an interrupted run
    base=$(mktemp -d /tmp/iom-pg-XXXXXX)
    echo "$base" >"$state/base"
    chmod 700 "$base"
    if [ "$(id -u)" -eq 0 ]; then chown postgres:postgres "$base"; fi
    if ! as_owner "$bindir/initdb" -D "$base/data" -U iom -A trust -E UTF8 \
        --locale=C --no-sync --no-instructions >"$base/initdb.log" 2>&1; then
      cat "$base/initdb.log" >&2
      echo "pg_cluster: FAIL: initdb" >&2
      exit 1
    fi
    printf 'local all iom trust\nlocal all all scram-sha-256\n' |
      as_owner tee "$base/data/pg_hba.conf" >/dev/null
    # In the cluster's own configuration, so that resume restarts it alike.
    printf "%s\n" "listen_addresses = ''" "unix_socket_directories = '$base'" \
      "port = 5432" "fsync = off" "synchronous_commit = off" \
      "full_page_writes = off" "max_connections = 300" |
      as_owner tee -a "$base/data/postgresql.conf" >/dev/null
    if ! as_owner "$bindir/pg_ctl" -D "$base/data" -l "$base/server.log" \
        -w -t 60 start >/dev/null; then
      cat "$base/server.log" >&2 || true
      echo "pg_cluster: FAIL: pg_ctl start" >&2
      exit 1
    fi
    url="postgresql://iom@/postgres?host=$base&port=5432"
    echo "$url" >"$state/url"
    echo "pg_cluster: started $url"
    ;;
  pause | resume)
    base=$(cat "$state/base")
    if [ "$cmd" = pause ]; then
      as_owner "$bindir/pg_ctl" -D "$base/data" -m fast -w -t 30 stop >/dev/null
    else
      as_owner "$bindir/pg_ctl" -D "$base/data" -l "$base/server.log" -w -t 60 \
        start >/dev/null
    fi
    echo "pg_cluster: $cmd done"
    ;;
  stop)
    stop_cluster
    echo "pg_cluster: stopped"
    ;;
  *)
    echo "usage: pg_cluster.sh start|stop|pause|resume STATE_DIR" >&2
    exit 2
    ;;
esac
