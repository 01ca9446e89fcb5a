"""The fleet profile's part of check (1), called by check_compose.py:
docker/docker-compose.yml's services postgres, iomd-a, iomd-b, nginx-fleet
(and mock-vlm) fit together and fit the binaries of this build.

- the four are in profile fleet, and mock-vlm is in it too;
- postgres is built from the Dockerfile's postgres stage, which installs
  `scripts/install-deps postgres` (Debian's postgresql-15) and starts
  docker/postgres-start; its healthcheck is that version's pg_isready; its
  volume is the stage's PGDATA;
- each replica: IOM_DATABASE_URL is postgresql:// to the postgres service
  with no password in it, the password comes from a file under
  /run/secrets of a secret the replica mounts and the compose file
  declares; every IOM_* variable it sets is one the built iomd reads
  (`iomd --help` lists it, or the binary holds the name); the VLM is the
  mock-vlm service on its listen port; its data volume and its
  IOM_REPLICA_ID (job leases) are its own; it carries the network alias
  nginx-fleet.conf proxies to;
- nginx-fleet mounts docker/nginx-fleet.conf, which is docker/nginx.conf
  but for the upstream line (and comments), naming that alias on
  IOM_LISTEN's port;
- no service sets a *PASSWORD* variable other than a *_FILE;
- secret files exist or live in an operator directory (secrets/) that
  docker/README.md explains, which git and the build context ignore.
"""

import os
import re
import subprocess
from urllib.parse import urlsplit

import deploy_common as dc

FLEET = ("postgres", "iomd-a", "iomd-b", "nginx-fleet")
REPLICAS = ("iomd-a", "iomd-b")
PG_BINDIR = "/usr/lib/postgresql/15/bin"


def known_iomd_env(bin_dir):
    """IOM_* names the built iomd reads: its --help's Env: entries and the
    names getenv() looks up (string literals in the binary)."""
    iomd = os.path.join(bin_dir, "iomd")
    names = set()
    run = subprocess.run([iomd, "--help"], capture_output=True, text=True,
                         check=False)
    names |= set(re.findall(r"Env:(IOM_[A-Z0-9_]+)", run.stdout))
    with open(iomd, "rb") as fh:
        data = fh.read()
    names |= {m.decode() for m in
              re.findall(rb"(?<![A-Z0-9_])(IOM_[A-Z0-9_]+)\x00", data)}
    return names


def env_of(svc):
    env = svc.get("environment") or {}
    if isinstance(env, list):
        env = dict(e.split("=", 1) if "=" in e else (e, "") for e in env)
    return {str(k): str(v) for k, v in env.items()}


def strip_comments(text):
    return [line for line in (re.sub(r"#.*", "", l).rstrip()
                              for l in text.split("\n")) if line.strip()]


def check_postgres(f, svc, dockerfile, source):
    build = svc.get("build") or {}
    f.check(build.get("target") == "postgres",
            "postgres: built from the Dockerfile's postgres stage")
    stage = dc.in_stage(dockerfile, "postgres")
    entry = [i.exec_form() for i in stage if i.keyword == "ENTRYPOINT"]
    start = os.path.join(source, "docker", "postgres-start")
    f.check(entry and entry[-1] == ["postgres-start"] and os.access(start, os.X_OK)
            and any(i.keyword == "COPY" and "docker/postgres-start" in i.args
                    for i in stage),
            "postgres: the stage runs docker/postgres-start (executable, copied in)")
    packages = dc.package_set(source, "postgres")
    f.check("postgresql-15" in packages,
            f"postgres: scripts/install-deps postgres installs postgresql-15 {packages}")
    test = [str(t) for t in (svc.get("healthcheck") or {}).get("test") or []]
    f.check(len(test) > 1 and test[1] == f"{PG_BINDIR}/pg_isready",
            f"postgres: healthcheck is postgresql-15's pg_isready {test[:2]}")
    if os.path.isdir(PG_BINDIR):
        f.check(os.access(f"{PG_BINDIR}/pg_isready", os.X_OK),
                f"postgres: {PG_BINDIR}/pg_isready exists where postgresql-15 "
                "installs it (this host)")
    env_text = " ".join(i.args for i in stage if i.keyword == "ENV")
    m = re.search(r"PGDATA=(\S+)", env_text)
    pgdata = m.group(1) if m else None
    mounts = [str(v).split(":")[1] for v in svc.get("volumes") or []]
    f.check(pgdata is not None and mounts == [pgdata],
            f"postgres: its volume is the stage's PGDATA ({pgdata}, {mounts})")
    for var in env_of(svc):
        f.check(var.startswith("IOM_PG_"), f"postgres: {var} is postgres-start's")
        with open(start, encoding="utf-8") as fh:
            f.check(var in fh.read(), f"postgres: postgres-start reads {var}")


def check_replica(f, name, svc, services, secrets, known, alias):
    env = env_of(svc)
    url = urlsplit(env.get("IOM_DATABASE_URL", ""))
    f.check(url.scheme in ("postgresql", "postgres") and url.hostname in services
            and url.password is None,
            f"{name}: IOM_DATABASE_URL is postgresql:// to a service, no password "
            f"in it ({url.scheme}://{url.hostname})")
    pw = env.get("IOM_DATABASE_PASSWORD_FILE", "")
    mounted = [s if isinstance(s, str) else s.get("source")
               for s in svc.get("secrets") or []]
    f.check(pw.startswith("/run/secrets/") and pw.rsplit("/", 1)[1] in mounted
            and pw.rsplit("/", 1)[1] in secrets,
            f"{name}: the database password is a mounted, declared secret ({pw})")
    for var in sorted(env):
        if var.startswith("IOM_"):
            f.check(var in known, f"{name}: iomd reads {var}")
    vlm = urlsplit(env.get("IOM_VLM_BASE_URL", ""))
    mock = services.get("mock-vlm") or {}
    command = [str(c) for c in mock.get("command") or []]
    listen = command[command.index("--listen") + 1] if "--listen" in command else ""
    f.check(vlm.hostname == "mock-vlm" and listen.endswith(f":{vlm.port}"),
            f"{name}: the VLM is mock-vlm on its listen port ({vlm.netloc}, {listen})")
    nets = svc.get("networks") or {}
    aliases = (nets.get("default") or {}).get("aliases") if isinstance(nets, dict) else []
    f.check(alias in (aliases or []), f"{name}: carries the alias {alias} {aliases}")
    depends = svc.get("depends_on") or {}
    f.check(isinstance(depends, dict) and
            (depends.get(url.hostname) or {}).get("condition") == "service_healthy",
            f"{name}: starts after {url.hostname} is healthy")


def check(f, source, bin_dir, base, dockerfile, readme, listen_port):
    docker = os.path.join(source, "docker")
    services = base["services"]
    for name in FLEET:
        f.check(services.get(name, {}).get("profiles") == ["fleet"],
                f"{name} exists, in profile fleet")
    f.check("fleet" in (services.get("mock-vlm", {}).get("profiles") or []),
            "mock-vlm is in profile fleet")
    if any(n not in services for n in FLEET):
        return
    secrets = base.get("secrets") or {}
    with open(os.path.join(docker, ".gitignore"), encoding="utf-8") as fh:
        ignored = {line.strip() for line in fh if line.strip()}
    with open(os.path.join(docker, "Dockerfile.dockerignore"), encoding="utf-8") as fh:
        context_ignored = {line.strip() for line in fh if line.strip()}
    f.check("secrets/" in ignored and "docker/secrets" in context_ignored,
            "docker/secrets/ is kept out of git and out of the build context")
    for secret, spec in secrets.items():
        path = str((spec or {}).get("file", ""))
        rel = os.path.relpath(os.path.normpath(os.path.join(docker, path)), docker)
        top = rel.split(os.sep)[0]
        f.check(os.path.isfile(os.path.join(docker, rel)) or
                (top == "secrets" and "secrets/" in readme),
                f"secret {secret}: {path} exists or is an operator file "
                "docker/README.md explains")
    check_postgres(f, services["postgres"], dockerfile, source)

    with open(os.path.join(docker, "nginx.conf"), encoding="utf-8") as fh:
        single = strip_comments(fh.read())
    with open(os.path.join(docker, "nginx-fleet.conf"), encoding="utf-8") as fh:
        fleet = strip_comments(fh.read())
    differ = [(a.strip(), b.strip()) for a, b in zip(single, fleet) if a != b]
    f.check(len(single) == len(fleet) and len(differ) == 1 and
            differ[0][0] == f"default iomd:{listen_port};",
            f"nginx-fleet.conf is nginx.conf but for the upstream line {differ}")
    m = re.fullmatch(r"default ([a-z0-9-]+):(\d+);", differ[0][1]) if differ else None
    alias = m.group(1) if m else "?"
    f.check(m is not None and m.group(2) == listen_port,
            f"nginx-fleet.conf's upstream is an alias on IOM_LISTEN's port "
            f"({differ[0][1] if differ else None})")
    mounts = [str(v) for v in services["nginx-fleet"].get("volumes") or []]
    f.check("./nginx-fleet.conf:/etc/nginx/nginx.conf:ro" in mounts,
            f"nginx-fleet mounts nginx-fleet.conf as nginx.conf {mounts}")

    known = known_iomd_env(bin_dir)
    volumes = []
    for name in REPLICAS:
        svc = services[name]
        check_replica(f, name, svc, services, secrets, known, alias)
        volumes.append([str(v).split(":")[0] for v in svc.get("volumes") or []])
        f.check(svc.get("entrypoint") == ["iomd"], f"{name}: runs iomd")
    f.check(len({tuple(v) for v in volumes}) == len(volumes) and all(volumes),
            f"each replica has its own data volume {volumes}")
    ids = [env_of(services[n]).get("IOM_REPLICA_ID") for n in REPLICAS]
    f.check(all(ids) and len(set(ids)) == len(ids),
            f"each replica claims jobs under its own IOM_REPLICA_ID {ids}")
    for name, svc in services.items():
        bad = [k for k in env_of(svc) if "PASSWORD" in k and not k.endswith("_FILE")]
        f.check(not bad, f"{name}: no password in the compose file {bad}")
