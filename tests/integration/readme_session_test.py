#!/usr/bin/env python3
"""The README's curl session, run as a user would run it.

Extracts the session block from README.md (the fenced ```sh block that
starts with `IOM=${IOM:-localhost:8080}`), starts a real iomd on a free
loopback port with a fresh data directory, runs the block with bash from
the source tree with IOM pointing at that daemon, and checks every answer
the block printed: the fields the README shows and the fields
proto/openapi.yaml marks required, with their JSON types. Then runs the
block a second time against the same daemon: the session must work on a
memory that already knows the object (the README promises it can be
pasted again).

usage: readme_session_test.py SOURCE_DIR IOMD
Exit 0 on success, 1 on a failure, 77 when bash or curl is missing.
"""

import json
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time

SKIP = 77
SESSION_START = "IOM=${IOM:-localhost:8080}"


class Checks:
    def __init__(self):
        self.failures = []

    def check(self, ok, what):
        print(("ok    " if ok else "FAIL  ") + what)
        if not ok:
            self.failures.append(what)
        return ok


def session_block(readme):
    """The fenced sh block whose first line is SESSION_START."""
    blocks = re.findall(r"^```sh\n(.*?)^```", readme, re.S | re.M)
    for block in blocks:
        if block.startswith(SESSION_START):
            return block
    return None


def start_iomd(iomd, data_dir):
    """iomd on port 0; returns (process, port) once it printed its port."""
    proc = subprocess.Popen(
        [iomd, "--listen", "127.0.0.1:0", "--data-dir", data_dir,
         "--log-level", "warn"],
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    deadline = time.monotonic() + 120
    lines = []
    while time.monotonic() < deadline:
        line = proc.stdout.readline()
        if not line:
            break
        lines.append(line)
        m = re.match(r"iomd: listening on port (\d+)", line)
        if m:
            return proc, int(m.group(1))
    proc.kill()
    raise RuntimeError("iomd did not start:\n" + "".join(lines))


def run_session(block, source_dir, port):
    env = dict(os.environ, IOM=f"http://127.0.0.1:{port}")
    done = subprocess.run(["bash", "-euo", "pipefail", "-c", block],
                          cwd=source_dir, env=env, capture_output=True,
                          text=True, timeout=300)
    answers = []
    for line in done.stdout.splitlines():
        line = line.strip()
        if line:
            try:
                answers.append(json.loads(line))
            except json.JSONDecodeError:
                answers.append(line)
    return done, answers


# Required fields of the answers, as proto/openapi.yaml's response schemas
# mark them, with the JSON types they must have.
INT, STR, BOOL, NUM, ARR, OBJ = "int", "str", "bool", "num", "arr", "obj"
RECALL = {"recall_id": INT, "task": STR, "hit": BOOL, "procedure": ARR,
          "kind": STR, "confidence": NUM, "candidates": ARR,
          "key_source": STR, "ambiguous": BOOL, "reason": STR}
ENCOUNTER = {"encounter_id": INT, "distillation": STR}
INSTANCE = {"instance_id": INT, "created_at": STR, "procedures": OBJ,
            "encounters": INT}
HISTORY = {"instance_id": INT, "data": ARR}
HISTORY_ENTRY = {"version": INT, "task": STR, "procedure": ARR,
                 "source": STR, "reason": STR, "created_at": STR}


def has_type(value, kind):
    if kind == INT:
        return isinstance(value, int) and not isinstance(value, bool)
    if kind == NUM:
        return isinstance(value, (int, float)) and not isinstance(value, bool)
    return isinstance(value, {STR: str, BOOL: bool, ARR: list,
                              OBJ: dict}[kind])


def check_fields(c, answer, schema, what):
    if not c.check(isinstance(answer, dict), f"{what}: a JSON object"):
        return False
    ok = True
    for field, kind in schema.items():
        ok &= c.check(field in answer and has_type(answer[field], kind),
                      f"{what}: {field} is a {kind}")
    return ok


def check_first_run(c, answers):
    if not c.check(len(answers) == 5, f"5 answers printed, got {len(answers)}"):
        return
    miss, encounter, hit, instance, history = answers
    check_fields(c, miss, RECALL, "recall 1")
    c.check(miss.get("hit") is False, "recall 1: a miss")
    c.check(miss.get("instance_id", 0) is None, "recall 1: instance_id null")
    c.check(miss.get("kind") == "probe", "recall 1: kind probe")
    c.check(miss.get("procedure") == ["open-door"],
            "recall 1: the probe [open-door]")

    check_fields(c, encounter, ENCOUNTER, "encounter")
    c.check(has_type(encounter.get("instance_id"), INT),
            "encounter: instance_id is an int")
    c.check(encounter.get("distillation") == "done", "encounter: done")
    c.check(encounter.get("procedure") == ["release-latch", "open-door"],
            "encounter: distilled [release-latch, open-door]")
    c.check(encounter.get("created_instance") is True,
            "encounter: created the instance")
    instance_id = encounter.get("instance_id")

    check_fields(c, hit, RECALL, "recall 2 (multipart)")
    c.check(hit.get("hit") is True, "recall 2: a hit")
    c.check(hit.get("instance_id") == instance_id,
            "recall 2: the encounter's instance")
    c.check(hit.get("kind") == "recalled", "recall 2: kind recalled")
    c.check(hit.get("procedure") == ["release-latch", "open-door"],
            "recall 2: the stored procedure")

    check_fields(c, instance, INSTANCE, "instance")
    c.check(instance.get("instance_id") == instance_id, "instance: its id")
    stored = instance.get("procedures", {}).get("microwave", {})
    c.check(stored.get("procedure") == ["release-latch", "open-door"],
            "instance: microwave procedure stored")
    c.check(stored.get("source") == "rule", "instance: source rule")
    c.check(instance.get("encounters") == 1, "instance: 1 encounter")

    check_fields(c, history, HISTORY, "history")
    entries = history.get("data", [])
    c.check(len(entries) == 1, "history: one change")
    for entry in entries:
        check_fields(c, entry, HISTORY_ENTRY, "history entry")


def check_second_run(c, answers, first):
    if not c.check(len(answers) == 5,
                   f"second run: 5 answers printed, got {len(answers)}"):
        return
    again, encounter, hit, instance, history = answers
    first_instance = first[1].get("instance_id") if len(first) > 1 else None
    check_fields(c, again, RECALL, "second run, recall 1")
    c.check(again.get("hit") is True and
            again.get("instance_id") == first_instance,
            "second run: the object is now known")
    c.check(again.get("recall_id") != first[0].get("recall_id"),
            "second run: a new recall id")
    check_fields(c, encounter, ENCOUNTER, "second run, encounter")
    c.check(encounter.get("instance_id") == first_instance,
            "second run: encounter filed under the same instance")
    c.check(encounter.get("encounter_id") != first[1].get("encounter_id"),
            "second run: a new encounter id")
    check_fields(c, hit, RECALL, "second run, recall 2")
    c.check(hit.get("procedure") == ["release-latch", "open-door"],
            "second run: recall 2 recalls the procedure")
    check_fields(c, instance, INSTANCE, "second run, instance")
    c.check(instance.get("encounters") == 2, "second run: 2 encounters")
    check_fields(c, history, HISTORY, "second run, history")


def main():
    if len(sys.argv) != 3:
        print(__doc__)
        return 2
    source_dir, iomd = sys.argv[1], sys.argv[2]
    for tool in ("bash", "curl", "base64", "sed"):
        if shutil.which(tool) is None:
            print(f"skipped: {tool} not found")
            return SKIP
    with open(os.path.join(source_dir, "README.md")) as f:
        block = session_block(f.read())
    c = Checks()
    if not c.check(block is not None,
                   f"README.md has a ```sh block starting {SESSION_START}"):
        return 1
    data_dir = tempfile.mkdtemp(prefix="iom-readme-")
    proc = None
    try:
        proc, port = start_iomd(iomd, data_dir)
        runs = []
        for run in (1, 2):
            done, answers = run_session(block, source_dir, port)
            c.check(done.returncode == 0,
                    f"run {run}: the session exits 0 (stderr: "
                    f"{done.stderr.strip()[:400]!r})")
            print(f"run {run} printed:\n{done.stdout}")
            runs.append(answers)
        check_first_run(c, runs[0])
        check_second_run(c, runs[1], runs[0])
    finally:
        if proc is not None:
            proc.send_signal(signal.SIGTERM)
            try:
                proc.wait(timeout=60)
            except subprocess.TimeoutExpired:
                proc.kill()
        shutil.rmtree(data_dir, ignore_errors=True)
    if c.failures:
        print(f"{len(c.failures)} check(s) failed")
        return 1
    print("README session: every answer as documented")
    return 0


if __name__ == "__main__":
    sys.exit(main())
