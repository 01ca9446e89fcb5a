#!/usr/bin/env python3
"""Check (1): docker/docker-compose.yml (and docker-compose.dev.yml) parse,
everything they reference exists, and every service runs a binary the
build produces and the image contains.

  check_compose.py SOURCE_DIR BIN_DIR BUILD_DIR

- both files are YAML mappings with known top-level keys;
- build contexts, Dockerfiles and targets (stages) exist;
- env files exist, or are operator copies of a committed `<file>.example`;
- bind-mounted files exist; bind-mounted directories the operator creates
  (certs, out) are explained in docker/README.md; named volumes are declared;
- depends_on names services; a service outside any profile depends on none
  inside one;
- each service's executable (entrypoint, else command, else the image's
  ENTRYPOINT/CMD) is, for the iom image, in BIN_DIR and installed into the
  image (cmake --install of BUILD_DIR, or copied from build/bin by the
  Dockerfile); for nginx, the nginx stage's command and the proxy set;
- iom-mock-vlm's command really starts and answers /v1/models; iom-sim's
  options are ones `iom-sim eval --help` lists;
- healthcheck commands are in the image's package set;
- nginx.conf's upstream is the iomd service on IOM_LISTEN's port, looked up
  at run time: every proxy_pass goes through the variable, the resolver
  comes from the file docker/nginx-start writes;
- limits are portable: no `ulimits` in docker-compose.yml; the optional
  docker-compose.ulimits.yml sets only iomd's, and docker/README.md
  explains it;
- the fleet profile (postgres, iomd-a, iomd-b, nginx-fleet): compose_fleet.py.
"""

import os
import re
import signal
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import deploy_common as dc  # noqa: E402
import compose_fleet  # noqa: E402

try:
    import yaml
except ImportError:
    dc.skip("python3-yaml is not installed (scripts/install-deps all)")

TOP_LEVEL = {"name", "services", "volumes", "networks", "secrets", "configs",
             "include"}
# Directories the operator provides; docker/README.md must explain each.
OPERATOR_DIRS = {"certs", "out"}
# Keys of the Compose specification (services, healthcheck, depends_on,
# build), so that a misspelt key fails here rather than on a deploy host.
SERVICE_KEYS = set("""
attach build blkio_config cap_add cap_drop cgroup cgroup_parent command configs
container_name cpu_count cpu_percent cpu_period cpu_quota cpu_rt_period
cpu_rt_runtime cpu_shares cpus cpuset credential_spec depends_on deploy develop
device_cgroup_rules devices dns dns_opt dns_search domainname entrypoint env_file
environment expose extends external_links extra_hosts group_add healthcheck
hostname image init ipc isolation labels links logging mac_address mem_limit
mem_reservation mem_swappiness memswap_limit network_mode networks
oom_kill_disable oom_score_adj pid pids_limit platform ports privileged profiles
pull_policy read_only restart runtime scale secrets security_opt shm_size
stdin_open stop_grace_period stop_signal storage_opt sysctls tmpfs tty ulimits
user userns_mode uts volumes volumes_from working_dir
""".split())
HEALTHCHECK_KEYS = {"test", "interval", "timeout", "retries", "start_period",
                    "start_interval", "disable"}
DEPENDS_KEYS = {"condition", "restart", "required"}
CONDITIONS = {"service_started", "service_healthy", "service_completed_successfully"}
BUILD_KEYS = {"context", "dockerfile", "dockerfile_inline", "target", "args",
              "ssh", "cache_from", "cache_to", "extra_hosts", "isolation",
              "labels", "network", "shm_size", "platforms", "secrets", "tags",
              "pull", "no_cache", "additional_contexts", "privileged"}
RESTART = {"no", "always", "on-failure", "unless-stopped"}
DURATION = re.compile(r"^(\d+(\.\d+)?(us|ms|s|m|h))+$")


def check_keys(f, label, name, svc):
    bad = sorted(k for k in svc if k not in SERVICE_KEYS)
    f.check(not bad, f"{label}: service {name} uses Compose keys only {bad}")
    health = svc.get("healthcheck") or {}
    bad = sorted(k for k in health if k not in HEALTHCHECK_KEYS)
    f.check(not bad, f"{label}: {name}.healthcheck keys {bad}")
    durations = [health.get(k) for k in ("interval", "timeout", "start_period")
                 if k in health] + ([svc["stop_grace_period"]]
                                    if "stop_grace_period" in svc else [])
    bad = [d for d in durations if not DURATION.match(str(d))]
    f.check(not bad, f"{label}: {name} durations are Compose durations {bad}")
    build = svc.get("build")
    if isinstance(build, dict):
        bad = sorted(k for k in build if k not in BUILD_KEYS)
        f.check(not bad, f"{label}: {name}.build keys {bad}")
    depends = svc.get("depends_on") or {}
    if isinstance(depends, dict):
        for dep, spec in depends.items():
            spec = spec or {}
            bad = sorted(k for k in spec if k not in DEPENDS_KEYS)
            f.check(not bad and spec.get("condition", "service_started") in CONDITIONS,
                    f"{label}: {name}.depends_on.{dep} is valid {spec}")
    if "restart" in svc:
        f.check(str(svc["restart"]).split(":")[0] in RESTART,
                f"{label}: {name}.restart is a policy ({svc['restart']})")


def as_list(value):
    if value is None:
        return []
    if isinstance(value, str):
        return value.split()
    return list(value)


def load(f, path):
    try:
        with open(path, encoding="utf-8") as fh:
            doc = yaml.safe_load(fh)
    except (OSError, yaml.YAMLError) as e:
        f.fail(f"{os.path.basename(path)} parses: {e}")
        return None
    f.check(isinstance(doc, dict) and isinstance(doc.get("services"), dict),
            f"{os.path.basename(path)} parses to a mapping with services")
    unknown = [k for k in doc if k not in TOP_LEVEL and not str(k).startswith("x-")]
    f.check(not unknown, f"{os.path.basename(path)}: known top-level keys {unknown}")
    return doc


def image_binaries(f, source, build_dir, dockerfile):
    """Executables the runtime image gets: cmake --install's bin/ plus the
    files the build stage copies from /build/bin."""
    names = set()
    with tempfile.TemporaryDirectory() as prefix:
        run = subprocess.run(["cmake", "--install", build_dir, "--prefix", prefix],
                             capture_output=True, text=True, check=False)
        if f.check(run.returncode == 0,
                   f"cmake --install {os.path.basename(build_dir)} succeeds "
                   f"{run.stderr.strip()[-300:]}"):
            bindir = os.path.join(prefix, "bin")
            if os.path.isdir(bindir):
                names |= set(os.listdir(bindir))
    for ins in dc.in_stage(dockerfile, "build"):
        if ins.keyword != "RUN":
            continue
        for words in dc.shell_commands(ins.args):
            if os.path.basename(words[0]) in ("install", "cp"):
                names |= {os.path.basename(w) for w in words[1:]
                          if w.startswith("/build/bin/")}
    return names


def stage_command(dockerfile, stage):
    """ENTRYPOINT (else CMD) exec form of a stage."""
    ins = dc.in_stage(dockerfile, stage)
    for keyword in ("ENTRYPOINT", "CMD"):
        found = [i for i in ins if i.keyword == keyword]
        if found and found[-1].exec_form():
            return found[-1].exec_form()
    return None


def executable(service, dockerfile):
    entry = as_list(service.get("entrypoint"))
    command = as_list(service.get("command"))
    if entry:
        return entry
    if command:
        return command
    target = (service.get("build") or {}).get("target", "runtime")
    return stage_command(dockerfile, target) or []


def check_mock_vlm(f, bin_dir, argv):
    """Starts the mock VLM with the compose command (on a loopback port)."""
    args = list(argv[1:])
    if "--listen" in args:
        args[args.index("--listen") + 1] = f"127.0.0.1:{dc.free_port()}"
    proc = subprocess.Popen([os.path.join(bin_dir, argv[0])] + args,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            text=True)
    port = None
    try:
        line = proc.stdout.readline()
        m = re.search(r"listening on (\d+)", line)
        port = m.group(1) if m else None
        status = 0
        if port:
            status = dc.wait_for(
                lambda: dc.http_get(f"http://127.0.0.1:{port}/v1/models")[0] == 200,
                10)
        f.check(bool(status), f"mock-vlm: the compose command starts and "
                f"answers /v1/models ({line.strip()!r})")
    finally:
        proc.send_signal(signal.SIGTERM)
        try:
            proc.wait(10)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()


def check_sim(f, bin_dir, argv):
    """The compose command's subcommand and options are iom-sim's."""
    sub = argv[1] if len(argv) > 1 else ""
    run = subprocess.run([os.path.join(bin_dir, argv[0]), sub, "--help"],
                         capture_output=True, text=True, check=False)
    f.check(run.returncode == 0, f"sim: `{argv[0]} {sub} --help` succeeds")
    for option in [a for a in argv[2:] if a.startswith("--")]:
        f.check(re.search(r"(^|\s|,)" + re.escape(option) + r"\b", run.stdout) is not None,
                f"sim: {argv[0]} {sub} has option {option}")


def main():
    source, bin_dir, build_dir = (os.path.abspath(a) for a in sys.argv[1:4])
    f = dc.Failures("check_compose")
    docker = os.path.join(source, "docker")
    base = load(f, os.path.join(docker, "docker-compose.yml"))
    dev_path = os.path.join(docker, "docker-compose.dev.yml")
    dev = load(f, dev_path) if os.path.exists(dev_path) else None
    if base is None:
        f.finish()
    services = base["services"]
    with open(os.path.join(docker, "README.md"), encoding="utf-8") as fh:
        readme = fh.read()
    dockerfiles = {}
    declared_volumes = set((base.get("volumes") or {}).keys())

    for name, svc in services.items():
        build = svc.get("build")
        if build is not None:
            if isinstance(build, str):
                build = {"context": build}
            context = os.path.normpath(os.path.join(docker, build.get("context", ".")))
            dockerfile = os.path.join(context, build.get("dockerfile", "Dockerfile"))
            if f.check(os.path.isfile(dockerfile),
                       f"{name}: build dockerfile {os.path.relpath(dockerfile, source)} exists"):
                parsed = dockerfiles.setdefault(dockerfile, dc.parse_dockerfile(dockerfile))
                target = build.get("target")
                stage_names = [s for s, _ in dc.stages(parsed)]
                f.check(target is None or target in stage_names,
                        f"{name}: build target {target} is a stage {stage_names}")
        f.check(build is not None or "image" in svc, f"{name}: has build or image")

    # Files and directories.
    for doc, label in ((base, "docker-compose.yml"), (dev, "docker-compose.dev.yml")):
        if doc is None:
            continue
        for name, svc in doc["services"].items():
            f.check(name in services, f"{label}: service {name} is in docker-compose.yml")
            check_keys(f, label, name, svc)
            for env_file in as_list(svc.get("env_file")):
                path = env_file if isinstance(env_file, str) else env_file.get("path")
                full = os.path.join(docker, path)
                f.check(os.path.isfile(full) or os.path.isfile(full + ".example"),
                        f"{name}: env_file {path} (or {path}.example) exists")
            for volume in as_list(svc.get("volumes")):
                spec = volume if isinstance(volume, str) else \
                    f"{volume.get('source')}:{volume.get('target')}"
                src = spec.split(":")[0]
                if src.startswith((".", "/")):
                    full = os.path.normpath(os.path.join(docker, src))
                    rel = os.path.relpath(full, docker)
                    if rel in OPERATOR_DIRS:
                        f.check(f"{rel}/" in readme,
                                f"{name}: operator directory ./{rel} is explained in docker/README.md")
                    else:
                        f.check(os.path.exists(full), f"{name}: bind mount {src} exists")
                else:
                    f.check(src in declared_volumes, f"{name}: volume {src} is declared")
            depends = svc.get("depends_on") or {}
            for dep in (depends if isinstance(depends, (list, dict)) else []):
                f.check(dep in services, f"{name}: depends_on {dep} is a service")
                if doc is base and not services[name].get("profiles"):
                    f.check(not services.get(dep, {}).get("profiles"),
                            f"{name} (no profile) does not depend on profiled {dep}")
    f.check("iomd" in services and not services["iomd"].get("profiles"),
            "service iomd exists outside any profile")
    env_files = as_list(services.get("iomd", {}).get("env_file"))
    f.check(bool(env_files) or "IOM_TOKENS" in str(services.get("iomd", {}).get("environment"))
            or "IOM_ALLOW_UNAUTHENTICATED_REMOTE" in str(services.get("iomd", {}).get("environment")),
            "iomd: tokens come from an env file or the environment (0.0.0.0 needs them)")
    f.check("dev" in (services.get("mock-vlm", {}).get("profiles") or []),
            "mock-vlm is in profile dev")
    f.check(services.get("sim", {}).get("profiles") == ["sim"], "sim is in profile sim")
    if dev is not None:
        env = (dev["services"].get("iomd") or {}).get("environment") or {}
        f.check(str(env.get("IOM_VLM_BASE_URL", "")).startswith("http://mock-vlm:"),
                "docker-compose.dev.yml points iomd at mock-vlm")

    # Executables.
    main_dockerfile = os.path.join(docker, "Dockerfile")
    parsed_main = dockerfiles.get(main_dockerfile) or dc.parse_dockerfile(main_dockerfile)
    in_image = image_binaries(f, source, build_dir, parsed_main)
    runtime_set = set(dc.package_set(source, "runtime"))
    proxy_set = set(dc.package_set(source, "proxy"))
    for name, svc in services.items():
        argv = executable(svc, parsed_main)
        target = (svc.get("build") or {}).get("target", "runtime")
        if not f.check(bool(argv), f"{name}: has an executable"):
            continue
        if target == "nginx":
            command = [i.exec_form() for i in dc.in_stage(parsed_main, "nginx")
                       if i.keyword == "CMD"]
            f.check(argv[0] == "nginx-start" and command and command[-1][0] == "nginx"
                    and "nginx" in proxy_set,
                    f"{name}: runs nginx (after nginx-start) from the proxy package "
                    f"set ({argv[0]})")
            packages = proxy_set
        elif target == "postgres":
            # compose_fleet checks the stage's entrypoint and package set.
            packages = set(dc.package_set(source, "postgres"))
        else:
            binary = os.path.join(bin_dir, argv[0])
            f.check(os.access(binary, os.X_OK),
                    f"{name}: {argv[0]} is built (build/bin/{argv[0]})")
            f.check(argv[0] in in_image,
                    f"{name}: {argv[0]} is installed into the image {sorted(in_image)}")
            packages = runtime_set
            if argv[0] == "iom-mock-vlm" and os.access(binary, os.X_OK):
                check_mock_vlm(f, bin_dir, argv)
            if argv[0] == "iom-sim" and os.access(binary, os.X_OK):
                check_sim(f, bin_dir, argv)
        test = as_list((svc.get("healthcheck") or {}).get("test"))
        if test:
            tool = test[1] if test[0] in ("CMD", "CMD-SHELL") else test[0]
            tool = tool.split()[0]
            if target == "postgres":
                # pg_isready of postgresql-15 (checked in compose_fleet).
                f.check(os.path.basename(tool) == "pg_isready" and
                        "postgresql-15" in packages,
                        f"{name}: healthcheck is pg_isready of postgresql-15")
            else:
                f.check(tool in packages,
                        f"{name}: healthcheck tool {tool} is in the image's package set")
                f.check(any("/readyz" in t or "/v1/models" in t for t in test),
                        f"{name}: healthcheck probes a readiness route")

    # nginx's upstream is the iomd service on IOM_LISTEN's port.
    with open(os.path.join(docker, "nginx.conf"), encoding="utf-8") as fh:
        nginx = fh.read()
    listen = [ins.args for ins in dc.in_stage(parsed_main, "runtime") if ins.keyword == "ENV"]
    m = re.search(r"IOM_LISTEN=[^\s:]+:(\d+)", " ".join(listen))
    port = m.group(1) if m else "?"
    f.check(re.search(r"default\s+iomd:" + port + r";", nginx) is not None,
            f"nginx.conf's upstream ($iomd_upstream) is iomd:{port}")
    passes = re.findall(r"proxy_pass\s+([^;]+);", re.sub(r"#[^\n]*", "", nginx))
    f.check(passes and all(p == "http://$iomd_upstream" for p in passes),
            f"every proxy_pass uses the variable (resolved per request) {passes}")
    f.check(not re.search(r"^\s*upstream\s", nginx, re.M),
            "no upstream block (nginx 1.22 would resolve its servers once)")
    with open(os.path.join(docker, "nginx-start"), encoding="utf-8") as fh:
        start = fh.read()
    inc = re.search(r"include\s+(/etc/nginx/iom-resolver\.conf);", nginx)
    f.check(inc is not None and inc.group(1) in start,
            "nginx.conf includes the resolver file docker/nginx-start writes")
    compose_fleet.check(f, source, bin_dir, base, parsed_main, readme, port)

    # Limits: portable by default, raised by an optional override.
    f.check(all("ulimits" not in svc for svc in services.values()),
            "docker-compose.yml sets no ulimits (hosts that refuse rlimits run it)")
    ulimits_path = os.path.join(docker, "docker-compose.ulimits.yml")
    ulimits = load(f, ulimits_path) if f.check(
        os.path.isfile(ulimits_path), "docker-compose.ulimits.yml exists") else None
    if ulimits is not None:
        over = ulimits["services"]
        nofile = (over.get("iomd") or {}).get("ulimits", {}).get("nofile", {})
        f.check(list(over) == ["iomd"] and list(over["iomd"]) == ["ulimits"]
                and int(nofile.get("soft", 0)) > 0,
                f"docker-compose.ulimits.yml sets iomd's ulimits only {over}")
        check_keys(f, "docker-compose.ulimits.yml", "iomd", over.get("iomd") or {})
    f.check("docker-compose.ulimits.yml" in readme,
            "docker/README.md explains docker-compose.ulimits.yml")
    f.finish()


if __name__ == "__main__":
    main()
