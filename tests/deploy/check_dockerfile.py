#!/usr/bin/env python3
"""Check (2): docker/Dockerfile installs and builds with exactly the scripts
CI runs, and its runtime stage is the container docs/operations.md describes.

  check_dockerfile.py SOURCE_DIR

- every stage is FROM debian:12, an earlier stage or scratch; the runtime
  stage is the last (default);
- packages come only from scripts/install-deps (build | runtime | proxy |
  postgres): no apt-get, apt or dpkg -i of its own;
- the build stage runs `scripts/install-deps build` and `scripts/build` with
  tests and benchmarks off in Release, then `cmake --install`;
- CI runs the same scripts: .ci/run -> scripts/test -> scripts/install-deps
  all + scripts/build, and the `all` set contains the `build` set;
- every COPY source exists in the repository (the prebuilt-root stage's
  bin/ excepted: scripts/compose-test assembles that context);
- runtime: non-root USER, VOLUME /var/lib/iom, IOM_LISTEN=0.0.0.0:8080,
  IOM_DATA_DIR=/var/lib/iom, a HEALTHCHECK on /readyz, STOPSIGNAL SIGTERM,
  ENTRYPOINT iomd; its file system is docker/iom-rootfs's (the ldd closure
  of binaries copied from the build stage), and the healthcheck's curl is
  among the tools iom-rootfs copies;
- prebuilt (scripts/compose-test's image) has the same instructions as
  runtime but for the stage its file system comes from;
- nginx: ENTRYPOINT docker/nginx-start, CMD nginx in the foreground, a
  default resolver file for nginx.conf's include;
- docker/Dockerfile.dockerignore keeps build trees and .git out of the
  context.
"""

import os
import re
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import deploy_common as dc  # noqa: E402


def script_calls(instructions, script):
    """(instruction, argv) for every call of scripts/<script> in RUN lines."""
    calls = []
    for ins in instructions:
        if ins.keyword != "RUN":
            continue
        for words in dc.shell_commands(ins.args):
            if re.search(r"(^|/)scripts/" + re.escape(script) + r"$", words[0]):
                calls.append((ins, words))
    return calls


def main():
    source = os.path.abspath(sys.argv[1])
    f = dc.Failures("check_dockerfile")
    path = os.path.join(source, "docker", "Dockerfile")
    if not f.check(os.path.isfile(path), "docker/Dockerfile exists"):
        f.finish()
    instructions = dc.parse_dockerfile(path)
    stage_list = dc.stages(instructions)
    names = [name for name, _ in stage_list]
    for i, (name, image) in enumerate(stage_list):
        earlier = [n for n, _ in stage_list[:i]]
        f.check(image in ("debian:12", "scratch") or image in earlier,
                f"stage {name}: FROM debian:12, scratch or an earlier stage "
                f"(is {image})")
    f.check(names and names[-1] == "runtime",
            f"the last stage (the default target) is 'runtime' (stages: {names})")
    for wanted in ("build", "runtime", "nginx"):
        f.check(wanted in names, f"stage '{wanted}' exists")

    # Packages only through scripts/install-deps.
    raw = []
    for ins in instructions:
        if ins.keyword != "RUN":
            continue
        for words in dc.shell_commands(ins.args):
            tool = os.path.basename(words[0])
            if tool in ("apt-get", "apt", "aptitude") or (
                    tool == "dpkg" and "-i" in words):
                raw.append(f"line {ins.line}: {' '.join(words)[:60]}")
    f.check(not raw, f"no package installs outside scripts/install-deps {raw}")
    expected_sets = {"build": "build", "runtime-deps": "runtime", "nginx": "proxy",
                     "postgres": "postgres"}
    deps_calls = script_calls(instructions, "install-deps")
    for stage, mode in expected_sets.items():
        modes = [w[1:] for ins, w in deps_calls if ins.stage == stage]
        f.check(modes == [[mode]],
                f"stage {stage}: runs scripts/install-deps {mode} once "
                f"(found {modes})")
    for ins, words in deps_calls:
        try:
            packages = dc.package_set(source, words[1] if len(words) > 1 else "all")
            f.check(bool(packages),
                    f"line {ins.line}: install-deps {words[1:]} is a known set "
                    f"({len(packages)} packages)")
        except RuntimeError as e:
            f.fail(f"line {ins.line}: {e}")

    # The build: scripts/build with tests and benchmarks off, Release.
    build_calls = [(ins, w) for ins, w in script_calls(instructions, "build")
                   if ins.stage == "build"]
    f.check(len(build_calls) == 1,
            f"stage build: runs scripts/build once (found {len(build_calls)})")
    for ins, words in build_calls:
        for flag in ("-DIOM_BUILD_TESTS=OFF", "-DIOM_BUILD_BENCH=OFF",
                     "-DCMAKE_BUILD_TYPE=Release"):
            f.check(flag in words[1:], f"scripts/build is given {flag}")
        f.check("cmake --install" in ins.args,
                "stage build: cmake --install after scripts/build")
    f.check(not any(ins.keyword == "RUN" and re.search(r"\bcmake\s+(-S|-B)\b", ins.args)
                    for ins in instructions),
            "no cmake configure of its own (scripts/build configures)")

    # CI runs the same scripts.
    def text(rel):
        with open(os.path.join(source, rel), encoding="utf-8") as fh:
            return fh.read()
    ci, test = text(".ci/run"), text("scripts/test")
    f.check(re.search(r"^\s*scripts/test\b", ci, re.M) is not None,
            ".ci/run runs scripts/test")
    f.check(re.search(r"^\s*scripts/install-deps all\b", test, re.M) is not None,
            "scripts/test runs scripts/install-deps all")
    f.check(re.search(r"^\s*scripts/build\b", test, re.M) is not None,
            "scripts/test runs scripts/build")
    try:
        build_set = set(dc.package_set(source, "build"))
        all_set = set(dc.package_set(source, "all"))
        f.check(build_set <= all_set,
                "the 'all' set CI installs contains the 'build' set "
                f"(missing: {sorted(build_set - all_set)})")
        dev = [p for p in dc.package_set(source, "runtime") if p.endswith("-dev")]
        f.check(not dev, f"the runtime set has no -dev package {dev}")
    except RuntimeError as e:
        f.fail(str(e))

    # COPY sources exist (relative to the build context, the repo root).
    for ins in instructions:
        if ins.keyword != "COPY" or "--from=" in ins.args or ins.stage == "prebuilt-root":
            continue
        words = [w for w in ins.args.split() if not w.startswith("--")]
        for src in words[:-1]:
            f.check(src == "." or os.path.exists(os.path.join(source, src)),
                    f"line {ins.line}: COPY source {src} exists")

    # The runtime stage.
    runtime = dc.in_stage(instructions, "runtime")
    def last(keyword):
        found = [ins for ins in runtime if ins.keyword == keyword]
        return found[-1] if found else None
    user = last("USER")
    f.check(user is not None and user.args.split(":")[0] not in ("root", "0"),
            f"runtime: runs as a non-root USER ({user.args if user else None})")
    volume = last("VOLUME")
    f.check(volume is not None and "/var/lib/iom" in volume.args,
            "runtime: VOLUME /var/lib/iom")
    env_text = " ".join(ins.args for ins in runtime if ins.keyword == "ENV")
    f.check("IOM_LISTEN=0.0.0.0:8080" in env_text, "runtime: ENV IOM_LISTEN=0.0.0.0:8080")
    f.check("IOM_DATA_DIR=/var/lib/iom" in env_text, "runtime: ENV IOM_DATA_DIR=/var/lib/iom")
    health = last("HEALTHCHECK")
    f.check(health is not None and "/readyz" in health.args,
            "runtime: HEALTHCHECK on /readyz")
    stop = last("STOPSIGNAL")
    f.check(stop is not None and stop.args == "SIGTERM", "runtime: STOPSIGNAL SIGTERM")
    entry = last("ENTRYPOINT")
    f.check(entry is not None and entry.exec_form() == ["iomd"],
            "runtime: ENTRYPOINT [\"iomd\"]")
    f.check([ins.args for ins in runtime if ins.keyword == "COPY"] ==
            ["--from=runtime-root /rootfs/ /"],
            "runtime: its file system is runtime-root's /rootfs")
    root = dc.in_stage(instructions, "runtime-root")
    f.check(any(ins.keyword == "COPY" and ins.args.startswith("--from=build ")
                for ins in root), "runtime-root: binaries copied from the build stage")
    f.check(any(ins.keyword == "RUN" and "iom-rootfs" in ins.args for ins in root),
            "runtime-root: docker/iom-rootfs assembles the file system")
    with open(os.path.join(source, "docker", "iom-rootfs"), encoding="utf-8") as fh:
        rootfs = fh.read()
    tools = re.search(r'tools="([^"]*)"', rootfs)
    f.check(tools is not None and "/usr/bin/curl" in tools.group(1).split(),
            "iom-rootfs copies curl (the HEALTHCHECK's tool)")

    # prebuilt == runtime, but for where the file system comes from.
    def shape(stage):
        return [(i.keyword, i.args) for i in dc.in_stage(instructions, stage)
                if i.keyword not in ("FROM", "COPY")]
    f.check(shape("prebuilt") == shape("runtime") and shape("runtime"),
            "the prebuilt stage has the runtime stage's instructions")
    f.check([i.args for i in dc.in_stage(instructions, "prebuilt")
             if i.keyword == "COPY"] == ["--from=prebuilt-root /rootfs/ /"],
            "prebuilt: its file system is prebuilt-root's /rootfs")
    with open(os.path.join(source, "scripts", "compose-test"), encoding="utf-8") as fh:
        compose_test = fh.read()
    f.check("--target prebuilt" in compose_test and '"$ctx/bin/' in compose_test,
            "scripts/compose-test builds the prebuilt stage with bin/ in its context")

    # nginx: nginx-start, then nginx in the foreground.
    nginx = dc.in_stage(instructions, "nginx")
    def last_in(stage_ins, keyword):
        found = [ins for ins in stage_ins if ins.keyword == keyword]
        return found[-1].exec_form() if found else None
    f.check(last_in(nginx, "ENTRYPOINT") == ["nginx-start"] and
            os.access(os.path.join(source, "docker", "nginx-start"), os.X_OK),
            "nginx: ENTRYPOINT nginx-start (docker/nginx-start, executable)")
    f.check(last_in(nginx, "CMD") == ["nginx", "-g", "daemon off;"],
            "nginx: CMD runs nginx in the foreground")
    f.check(any(ins.keyword == "RUN" and "/etc/nginx/iom-resolver.conf" in ins.args
                for ins in nginx), "nginx: a default /etc/nginx/iom-resolver.conf")

    ignore = os.path.join(source, "docker", "Dockerfile.dockerignore")
    if f.check(os.path.isfile(ignore), "docker/Dockerfile.dockerignore exists"):
        with open(ignore, encoding="utf-8") as fh:
            patterns = {line.strip() for line in fh
                        if line.strip() and not line.startswith("#")}
        for needed in (".git", "/build*"):
            f.check(needed in patterns, f"dockerignore excludes {needed}")
    f.finish()


if __name__ == "__main__":
    main()
