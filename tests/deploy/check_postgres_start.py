#!/usr/bin/env python3
"""Check (8): docker/postgres-start, the fleet's postgres entrypoint, run on
this host as the container runs it, and iomd connecting the way the fleet
replicas do (TCP, role iom, password from a file).

  check_postgres_start.py SOURCE_DIR BIN_DIR

- on an empty PGDATA it creates the cluster, the role iom and the database
  iom with the password file's first line (one with a space and a quote),
  then serves in the foreground on 127.0.0.1 (as root: as `postgres`);
- iomd with IOM_DATABASE_URL=postgresql://iom@127.0.0.1:PORT/iom and
  IOM_DATABASE_PASSWORD_FILE becomes ready and stores an encounter; with a
  wrong password it never becomes ready, and says why without the
  password;
- neither password is on postgres-start's or the server's command line;
- SIGINT (the compose stop signal) stops the server, exit 0; started again
  on the same PGDATA it does not re-create the cluster, and iomd finds the
  encounter again;
- with no password file on an empty PGDATA it refuses to start.
Missing PostgreSQL binaries fail (postgres-start exits 1).
IOM_FLEET_PORT_BASE, when set, picks the ports from base+10.
"""

import http.client
import json
import os
import signal
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import deploy_common as dc  # noqa: E402

PASSWORD = "fleet check's pw"
TOKEN = "pg-start-check-token"


def start_pg(source, tmp, port, pwfile):
    env = dict(os.environ, PGDATA=os.path.join(tmp, "data"),
               IOM_PG_PASSWORD_FILE=pwfile, IOM_PG_LISTEN="127.0.0.1",
               IOM_PG_PORT=str(port), IOM_PG_SOCKET_DIR=os.path.join(tmp, "sock"))
    log = open(os.path.join(tmp, "postgres.log"), "a", encoding="utf-8")
    return subprocess.Popen([os.path.join(source, "docker", "postgres-start")],
                            env=env, stdout=log, stderr=subprocess.STDOUT)


def pg_ready(port, proc):
    isready = "/usr/lib/postgresql/15/bin/pg_isready"
    def ok():
        if proc.poll() is not None:
            return True
        return subprocess.run([isready, "-q", "-h", "127.0.0.1", "-p", str(port),
                               "-U", "iom", "-d", "iom"], check=False).returncode == 0
    return dc.wait_for(ok, 60, 0.3) and proc.poll() is None


def run_iomd(bin_dir, tmp, pg_port, iomd_port, pwfile, log_name):
    env = {"PATH": os.environ.get("PATH", "/usr/bin:/bin"), "HOME": tmp,
           "IOM_LISTEN": f"127.0.0.1:{iomd_port}",
           "IOM_DATA_DIR": os.path.join(tmp, "iomd"),
           "IOM_DATABASE_URL": f"postgresql://iom@127.0.0.1:{pg_port}/iom",
           "IOM_DATABASE_PASSWORD_FILE": pwfile,
           "IOM_TOKENS": f"check:write:{TOKEN}", "IOM_LOG_LEVEL": "info"}
    for k in ("ASAN_OPTIONS", "UBSAN_OPTIONS", "LSAN_OPTIONS"):
        if k in os.environ:
            env[k] = os.environ[k]
    log = open(os.path.join(tmp, log_name), "w", encoding="utf-8")
    return subprocess.Popen([os.path.join(bin_dir, "iomd")], env=env, stdout=log,
                            stderr=subprocess.STDOUT)


def stop(proc, sig=signal.SIGTERM):
    if proc.poll() is None:
        proc.send_signal(sig)
        try:
            return proc.wait(30)
        except subprocess.TimeoutExpired:
            proc.kill()
    return proc.wait()


def post(port, body):
    """POST /v1/encounters with body, or GET /v1/instances without one."""
    try:
        conn = http.client.HTTPConnection("127.0.0.1", port, timeout=15)
        conn.request("POST" if body else "GET",
                     "/v1/encounters" if body else "/v1/instances",
                     body=json.dumps(body) if body else None,
                     headers={"Authorization": f"Bearer {TOKEN}",
                              "Content-Type": "application/json"})
        response = conn.getresponse()
        out = response.status, json.loads(response.read() or b"null")
        conn.close()
        return out
    except (OSError, ValueError):
        return 0, None


def command_lines():
    """The command lines of every process (/proc)."""
    lines = []
    for pid in filter(str.isdigit, os.listdir("/proc")):
        try:
            with open(f"/proc/{pid}/cmdline", "rb") as fh:
                lines.append(fh.read().replace(b"\0", b" ").decode("utf-8", "replace"))
        except OSError:
            pass
    return lines


def main():
    source, bin_dir = (os.path.abspath(a) for a in sys.argv[1:3])
    f = dc.Failures("check_postgres_start")
    base = os.environ.get("IOM_FLEET_PORT_BASE")
    pg_port = int(base) + 10 if base else dc.free_port()
    iomd_port = int(base) + 11 if base else dc.free_port()
    with tempfile.TemporaryDirectory(prefix="iom-pgstart-") as tmp:
        os.chmod(tmp, 0o755)  # as root the server runs as postgres
        pwfile, wrong = os.path.join(tmp, "pw"), os.path.join(tmp, "wrong")
        for path, text in ((pwfile, PASSWORD), (wrong, "not it")):
            with open(path, "w", encoding="utf-8") as fh:
                fh.write(text + "\n")
            os.chmod(path, 0o644)
        procs = []
        try:
            pg = start_pg(source, tmp, pg_port, os.path.join(tmp, "missing"))
            f.check(pg.wait(30) != 0, "no password file on an empty PGDATA: refused")
            pg = start_pg(source, tmp, pg_port, pwfile)
            procs.append((pg, signal.SIGINT))
            if not f.check(pg_ready(pg_port, pg), "postgres-start creates the cluster "
                           "and serves on 127.0.0.1"):
                f.finish()
            f.check(not any(PASSWORD in c or "not it" in c for c in command_lines()),
                    "no password on any command line")
            iomd = run_iomd(bin_dir, tmp, pg_port, iomd_port, wrong, "iomd-wrong.log")
            procs.append((iomd, signal.SIGTERM))
            dc.wait_for(lambda: iomd.poll() is not None, 10)
            ready = dc.http_get(f"http://127.0.0.1:{iomd_port}/readyz")[0] == 200
            stop(iomd)
            with open(os.path.join(tmp, "iomd-wrong.log"), encoding="utf-8") as fh:
                text = fh.read()
            f.check(not ready and "not it" not in text and "password" in text,
                    f"a wrong password: iomd is not ready and says why, without "
                    f"the password ({text.strip().splitlines()[-1:] if text else ''})")
            iomd = run_iomd(bin_dir, tmp, pg_port, iomd_port, pwfile, "iomd.log")
            procs.append((iomd, signal.SIGTERM))
            f.check(dc.wait_for(lambda: iomd.poll() is not None or dc.http_get(
                f"http://127.0.0.1:{iomd_port}/readyz")[0] == 200, 60) and
                iomd.poll() is None,
                "iomd is ready on it (TCP, role iom, IOM_DATABASE_PASSWORD_FILE)")
            body = {"task": "microwave", "success": True, "object_key": "pg-start-1",
                    "operations": [{"op": "open-door", "outcome": "succeeded"}]}
            status, answer = post(iomd_port, body)
            f.check(status == 201, f"iomd stores an encounter: {status} {answer}")
            stop(iomd)
            f.check(stop(pg, signal.SIGINT) == 0, "SIGINT stops PostgreSQL, exit 0")
            with open(os.path.join(tmp, "postgres.log"), encoding="utf-8") as fh:
                first = fh.read().count("first start")
            pg = start_pg(source, tmp, pg_port, pwfile)
            procs.append((pg, signal.SIGINT))
            f.check(pg_ready(pg_port, pg), "started again on the same PGDATA")
            with open(os.path.join(tmp, "postgres.log"), encoding="utf-8") as fh:
                f.check(fh.read().count("first start") == first == 1,
                        "the second start does not re-create the cluster")
            iomd = run_iomd(bin_dir, tmp, pg_port, iomd_port, pwfile, "iomd2.log")
            procs.append((iomd, signal.SIGTERM))
            dc.wait_for(lambda: iomd.poll() is not None or dc.http_get(
                f"http://127.0.0.1:{iomd_port}/readyz")[0] == 200, 60)
            status, page = post(iomd_port, None)
            f.check(status == 200 and len((page or {}).get("data", [])) == 1,
                    f"iomd finds the instance again after the restart: {status}")
        finally:
            # iomd first (SIGTERM), then PostgreSQL (SIGINT, fast shutdown).
            for proc, sig in reversed(procs):
                stop(proc, sig)
            if f.items:
                for name in sorted(os.listdir(tmp)):
                    if name.endswith(".log"):
                        with open(os.path.join(tmp, name), encoding="utf-8",
                                  errors="replace") as fh:
                            print(f"--- {name}\n{fh.read()[-1500:]}")
    f.finish()


if __name__ == "__main__":
    main()
