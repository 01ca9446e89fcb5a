#!/usr/bin/env python3
"""Check (4): the container's start command works with the built iomd.

  check_start.py SOURCE_DIR BIN_DIR

Runs build/bin/iomd the way the runtime image and the compose service do:
the Dockerfile's ENV (IOM_LISTEN=0.0.0.0:<free port>, IOM_DATA_DIR a temp
directory), the settings of docker/iomd.env.example, the compose
entrypoint, no other arguments, and then:
- without the example's tokens iomd refuses 0.0.0.0 (the reason the compose
  file sets them);
- with them /readyz answers 200; the Dockerfile's HEALTHCHECK command and
  the compose healthcheck (port adapted) both pass; /healthz is open and
  the API answers 401 (the placeholder hashes match no token);
- the STOPSIGNAL (SIGTERM) stops it with exit 0 within compose's
  stop_grace_period, after a WAL checkpoint; a second start on the same
  data directory (the volume) is ready again, this time as PID 1 of its
  own PID namespace when `unshare --pid` is permitted (a container's
  PID 1 only gets signals it handles).
"""

import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import deploy_common as dc  # noqa: E402

try:
    import yaml
except ImportError:
    dc.skip("python3-yaml is not installed (scripts/install-deps all)")

READY_TIMEOUT_S = 90  # a loaded CI machine, or a sanitizer build


def dockerfile_env(instructions):
    env = {}
    for ins in dc.in_stage(instructions, "runtime"):
        if ins.keyword == "ENV":
            for m in re.finditer(r"(\w+)=(\S+)", ins.args):
                env[m.group(1)] = m.group(2)
    return env


def last(instructions, keyword):
    found = [i for i in dc.in_stage(instructions, "runtime") if i.keyword == keyword]
    return found[-1] if found else None


def parse_duration(text, default):
    m = re.fullmatch(r"(\d+)s", str(text or ""))
    return int(m.group(1)) if m else default


def start(argv, env, cwd, log_path):
    log = open(log_path, "w", encoding="utf-8")
    return subprocess.Popen(argv, env=env, cwd=cwd, stdout=log,
                            stderr=subprocess.STDOUT), log


def pid1_wrapper():
    """unshare's argv to run iomd as PID 1 of a new PID namespace (as in a
    container, where only signals with a handler reach PID 1), or None when
    this machine does not allow it."""
    if not shutil.which("unshare"):
        return None
    wrapper = ["unshare", "--pid", "--fork", "--kill-child"]
    ok = subprocess.run(wrapper + ["true"], capture_output=True, check=False)
    return wrapper if ok.returncode == 0 else None


def child_of(pid):
    try:
        with open(f"/proc/{pid}/task/{pid}/children", encoding="utf-8") as fh:
            children = fh.read().split()
        return int(children[0]) if children else None
    except OSError:
        return None


def stop(proc, sig, grace_s, target=None):
    if target:
        os.kill(target, sig)
    else:
        proc.send_signal(sig)
    try:
        return proc.wait(grace_s)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait()
        return None


def main():
    source, bin_dir = (os.path.abspath(a) for a in sys.argv[1:3])
    f = dc.Failures("check_start")
    docker = os.path.join(source, "docker")
    instructions = dc.parse_dockerfile(os.path.join(docker, "Dockerfile"))
    with open(os.path.join(docker, "docker-compose.yml"), encoding="utf-8") as fh:
        service = yaml.safe_load(fh)["services"]["iomd"]

    image_env = dockerfile_env(instructions)
    entry = service.get("entrypoint") or last(instructions, "ENTRYPOINT").exec_form()
    command = service.get("command") or []
    argv = list(entry) + list(command)
    f.check(argv[:1] == ["iomd"], f"the container runs {argv}")
    argv[0] = os.path.join(bin_dir, argv[0])

    example_env = {}
    for env_file in service.get("env_file") or []:
        path = os.path.join(docker, env_file)
        if not os.path.exists(path):
            path += ".example"
        example_env.update(dc.read_env_file(path))
        print(f"info  env file {os.path.relpath(path, source)}: "
              f"{sorted(example_env)}")
    example_env.update({k: str(v) for k, v in (service.get("environment") or {}).items()})
    f.check(any(k in example_env for k in ("IOM_TOKENS", "IOM_TOKENS_FILE",
                                           "IOM_ALLOW_UNAUTHENTICATED_REMOTE")),
            "the env file configures tokens (or says to serve without them)")

    with tempfile.TemporaryDirectory(prefix="iom-deploy-") as tmp:
        data_dir = os.path.join(tmp, "var", "lib", "iom")
        os.makedirs(data_dir)
        port = dc.free_port()
        host = image_env["IOM_LISTEN"].rsplit(":", 1)[0]
        f.check(host == "0.0.0.0", f"the image listens on {host}")
        env = {"PATH": os.environ.get("PATH", "/usr/bin:/bin"), "HOME": tmp}
        env.update(image_env)
        env["IOM_LISTEN"] = f"{host}:{port}"
        env["IOM_DATA_DIR"] = data_dir
        # Sanitizer options of the CI run, if any, pass through.
        for key in ("ASAN_OPTIONS", "UBSAN_OPTIONS", "LSAN_OPTIONS"):
            if key in os.environ:
                env[key] = os.environ[key]

        # Without tokens: refused.
        bare = {k: v for k, v in env.items()}
        proc, log = start(argv, bare, data_dir, os.path.join(tmp, "bare.log"))
        try:
            code = proc.wait(60)
        except subprocess.TimeoutExpired:
            code = stop(proc, signal.SIGKILL, 5)
        log.close()
        with open(os.path.join(tmp, "bare.log"), encoding="utf-8") as fh:
            text = fh.read()
        f.check(code not in (0, None) and "refusing to serve" in text,
                f"without tokens iomd refuses {host} (exit {code})")

        env.update(example_env)
        grace = parse_duration(service.get("stop_grace_period"), 10)
        sig = getattr(signal, last(instructions, "STOPSIGNAL").args)
        wrapper = pid1_wrapper()
        for round_ in (1, 2):
            log_path = os.path.join(tmp, f"iomd-{round_}.log")
            as_pid1 = round_ == 2 and wrapper is not None
            if round_ == 2 and not as_pid1:
                print("info  unshare --pid not permitted here: start 2 is not PID 1")
            proc, log = start((wrapper if as_pid1 else []) + argv, env, data_dir,
                              log_path)
            base = f"http://127.0.0.1:{port}"
            began = time.monotonic()
            ready = dc.wait_for(lambda: proc.poll() is not None or
                                dc.http_get(base + "/readyz")[0] == 200,
                                READY_TIMEOUT_S)
            ok = ready and proc.poll() is None
            f.check(ok, f"start {round_}: /readyz 200 after "
                    f"{time.monotonic() - began:.1f}s")
            if ok and round_ == 1:
                health = last(instructions, "HEALTHCHECK").args
                cmd = health.split(" CMD ", 1)[1] if " CMD " in health else ""
                run = subprocess.run(["sh", "-c", cmd], env=env,
                                     capture_output=True, text=True, check=False)
                f.check(run.returncode == 0,
                        f"the Dockerfile HEALTHCHECK passes ({cmd.strip()[:70]})")
                test = [t.replace(":8080/", f":{port}/")
                        for t in service["healthcheck"]["test"][1:]]
                run = subprocess.run(test, env=env, capture_output=True, check=False)
                f.check(run.returncode == 0, "the compose healthcheck passes")
                f.check(dc.http_get(base + "/healthz")[0] == 200, "/healthz is open")
                status = dc.http_get(base + "/v1/tasks")[0]
                f.check(status == 401,
                        f"/v1/tasks needs a token ({status}): the example opens nothing")
                status = dc.http_get(base + "/v1/tasks",
                                     {"Authorization": "Bearer guess"})[0]
                f.check(status == 401, f"a guessed token is refused ({status})")
            target = dc.wait_for(lambda: child_of(proc.pid), 5) if as_pid1 else None
            if as_pid1:
                print(f"info  start 2: iomd runs as PID 1 of its own PID namespace")
            code = stop(proc, sig, grace, target)
            log.close()
            with open(log_path, encoding="utf-8") as fh:
                text = fh.read()
            f.check(code == 0, f"start {round_}: {sig.name} -> exit {code} "
                    f"within {grace}s")
            f.check("checkpoint=ok" in text, f"start {round_}: WAL checkpointed on stop")
            if f.items:
                print("---- iomd log ----\n" + text[-3000:])
                break
        f.check(os.path.isfile(os.path.join(data_dir, "iom.db")),
                "the store is in IOM_DATA_DIR (the volume)")
    f.finish()


if __name__ == "__main__":
    main()
