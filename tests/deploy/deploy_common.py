"""Shared helpers of the deployment checks (tests/deploy): the Dockerfile's
instructions, the install-deps package sets, free ports, a daemon process.

The checks are run by ctest with the source and binary directories as
arguments; each prints what it verified and exits 0, 1 on a failure, or 77
when a needed tool is missing (ctest SKIP_RETURN_CODE)."""

import os
import shlex
import socket
import subprocess
import sys
import time
import urllib.error
import urllib.request

SKIP = 77


class Failures:
    """Collects failures so one run reports all of them."""

    def __init__(self, name):
        self.name = name
        self.items = []
        self.passed = 0

    def check(self, ok, what):
        if ok:
            self.passed += 1
            print(f"ok    {what}")
        else:
            self.items.append(what)
            print(f"FAIL  {what}")
        return ok

    def fail(self, what):
        return self.check(False, what)

    def finish(self):
        if self.items:
            print(f"{self.name}: {len(self.items)} failed, {self.passed} passed")
            sys.exit(1)
        print(f"{self.name}: all {self.passed} checks passed")
        sys.exit(0)


def skip(why):
    print(f"SKIP  {why}")
    sys.exit(SKIP)


# --- Dockerfile ------------------------------------------------------------

class Instruction:
    def __init__(self, keyword, args, line, stage):
        self.keyword = keyword  # upper case: FROM, RUN, COPY, ...
        self.args = args        # the text after the keyword, continuations joined
        self.line = line        # 1-based line of the keyword
        self.stage = stage      # the stage name (FROM ... AS name), or its index

    def exec_form(self):
        """The JSON exec form as a list, or None for the shell form."""
        import json
        text = self.args.strip()
        if text.startswith("["):
            try:
                value = json.loads(text)
                if isinstance(value, list):
                    return value
            except ValueError:
                pass
        return None


def parse_dockerfile(path):
    """Instructions of a Dockerfile (comments dropped, `\\` continuations
    joined, stages named)."""
    with open(path, encoding="utf-8") as f:
        lines = f.read().split("\n")
    out = []
    stage = None
    stages = 0
    i = 0
    while i < len(lines):
        raw = lines[i]
        start = i + 1
        i += 1
        stripped = raw.strip()
        if not stripped or stripped.startswith("#"):
            continue
        text = stripped
        while text.endswith("\\"):
            text = text[:-1]
            # Comment lines inside a continued instruction are skipped.
            while i < len(lines) and lines[i].strip().startswith("#"):
                i += 1
            if i >= len(lines):
                break
            text += " " + lines[i].strip()
            i += 1
        keyword, _, args = text.partition(" ")
        keyword = keyword.upper()
        if keyword == "FROM":
            words = args.split()
            stage = (words[2] if len(words) >= 3 and words[1].upper() == "AS"
                     else str(stages))
            stages += 1
        out.append(Instruction(keyword, args.strip(), start, stage))
    return out


def stages(instructions):
    """Stage names in order, and the FROM image of each."""
    return [(ins.stage, ins.args.split()[0])
            for ins in instructions if ins.keyword == "FROM"]


def in_stage(instructions, stage):
    return [ins for ins in instructions if ins.stage == stage]


def shell_commands(text):
    """Splits a RUN shell text into simple commands at &&, ||, ; and |
    (good enough for the Dockerfile's own RUN lines)."""
    commands, current = [], []
    lexer = shlex.shlex(text, posix=True, punctuation_chars=";&|")
    lexer.whitespace_split = True
    for token in lexer:
        if token in ("&&", "||", ";", "|", "&"):
            if current:
                commands.append(current)
            current = []
        else:
            current.append(token)
    if current:
        commands.append(current)
    # Leading VAR=value assignments are not the command.
    cleaned = []
    for words in commands:
        while words and "=" in words[0] and not words[0].startswith(("-", "/")) \
                and words[0].split("=", 1)[0].isidentifier():
            words = words[1:]
        if words:
            cleaned.append(words)
    return cleaned


# --- scripts/install-deps --------------------------------------------------

def package_set(source_dir, mode):
    """The packages `scripts/install-deps --print MODE` lists."""
    script = os.path.join(source_dir, "scripts", "install-deps")
    result = subprocess.run([script, "--print", mode], capture_output=True,
                            text=True, check=False)
    if result.returncode != 0:
        raise RuntimeError(f"install-deps --print {mode}: exit "
                           f"{result.returncode}: {result.stderr.strip()}")
    return [p for p in result.stdout.split() if p]


# --- processes and ports ---------------------------------------------------

def free_port():
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def http_get(url, headers=None, timeout=3.0, context=None):
    """(status, headers, body) of a GET; status 0 when nothing answered."""
    request = urllib.request.Request(url, headers=headers or {})
    try:
        with urllib.request.urlopen(request, timeout=timeout,
                                    context=context) as response:
            return response.status, dict(response.headers), response.read()
    except urllib.error.HTTPError as e:
        return e.code, dict(e.headers), e.read()
    except (urllib.error.URLError, OSError):
        return 0, {}, b""


def wait_for(predicate, timeout_s, interval_s=0.2):
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        value = predicate()
        if value:
            return value
        time.sleep(interval_s)
    return predicate()


def read_env_file(path):
    """KEY=VALUE lines of a compose env file (comments and blanks skipped)."""
    env = {}
    with open(path, encoding="utf-8") as f:
        for number, line in enumerate(f, 1):
            line = line.strip()
            if not line or line.startswith("#"):
                continue
            key, sep, value = line.partition("=")
            if not sep or not key.strip().isidentifier():
                raise ValueError(f"{path}:{number}: not KEY=VALUE: {line!r}")
            env[key.strip()] = value.strip()
    return env
