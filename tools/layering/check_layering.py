#!/usr/bin/env python3
"""The layering of IOM, checked against the real #include lines.

  check_layering.py [--root DIR]            exit 1 and list every forbidden
                                            include (file:line: rule)
  check_layering.py [--root DIR] --graph    print the component graph the
                                            includes draw (Mermaid), checked
  check_layering.py --check-doc FILE.md     also fail unless FILE.md's graph
                                            block is that graph

Each source file belongs to a component by its folder (proto, client, policy,
robot, server/<part>, server for the daemon's own files, tests, bench); an
include names a component by its path ("server/store/store.h", <iom/...> is
the client library) or is a system library we fence in (sqlite3.h, curl).
The rules are the ones of docs/architecture.md:

  proto                      includes nothing else of ours
  client                     never server
  policy                     never server or client
  robot                      never server
  server/{store,recog,vlm,distill}  never server/http
  <sqlite3.h>                only in server/store
  <curl/...>                 only in server/vlm

Test code (tests/, bench/, and every component's test/ folder) may start a
real iomd and open its SQLite file to corrupt it (tests/fault), so the two
library fences apply to product code only; the component rules apply to
every file of the component, tests included.
"""

import argparse
import collections
import os
import re
import sys

SOURCE_SUFFIXES = (".h", ".hpp", ".cc", ".cpp", ".c")
SKIP_DIRS = {"build", ".git", "node_modules", "third_party"}
TOP_LEVEL = ("proto", "client", "policy", "robot", "tests", "bench", "server")
INCLUDE = re.compile(r'^\s*#\s*include\s*([<"])([^">]+)[">]')

# (source component predicate, forbidden target predicate, rule text)
COMPONENT_RULES = [
    (lambda c: c == "proto", lambda t: t != "proto",
     "proto includes nothing else of ours"),
    (lambda c: c == "client", lambda t: is_server(t), "client -> server"),
    (lambda c: c == "policy", lambda t: is_server(t) or t == "client",
     "policy -> server or client"),
    (lambda c: c == "robot", lambda t: is_server(t), "robot -> server"),
    (lambda c: c in ("server/store", "server/recog", "server/vlm",
                     "server/distill"),
     lambda t: t == "server/http", "store/recog/vlm/distill -> http"),
]
# library -> the only component whose product code may include it
LIBRARY_FENCES = {"sqlite3": "server/store", "curl": "server/vlm",
                  "libpq": "server/store"}


def is_server(component):
    return component == "server" or component.startswith("server/")


def component_of_path(rel):
    """The component a repository-relative path belongs to, or None."""
    parts = rel.split("/")
    if parts[0] not in TOP_LEVEL:
        return None
    if parts[0] == "server":
        # server/foo.cc is the daemon itself; server/<part>/... a component.
        return "server" if len(parts) == 2 else "server/" + parts[1]
    return parts[0]


def is_test_code(rel):
    parts = rel.split("/")
    return parts[0] in ("tests", "bench") or "test" in parts[:-1]


def target_of_include(bracket, path):
    """The component or fenced library an include names, or None."""
    if path == "sqlite3.h":
        return "sqlite3"
    if path in ("libpq-fe.h", "postgresql/libpq-fe.h"):
        return "libpq"
    if path.startswith("curl/"):
        return "curl"
    if bracket == "<" and path.startswith("iom/"):
        return "client"  # the installed client library's headers
    if bracket == '"' and "/" in path:
        return component_of_path(path)
    return None


def sources(root):
    for top in TOP_LEVEL:
        for dirpath, dirnames, filenames in os.walk(os.path.join(root, top)):
            dirnames[:] = sorted(d for d in dirnames if d not in SKIP_DIRS)
            for name in sorted(filenames):
                if name.endswith(SOURCE_SUFFIXES):
                    full = os.path.join(dirpath, name)
                    yield os.path.relpath(full, root).replace(os.sep, "/")


def includes(root, rel):
    with open(os.path.join(root, rel), encoding="utf-8",
              errors="replace") as f:
        for number, line in enumerate(f, 1):
            m = INCLUDE.match(line)
            if m:
                yield number, m.group(1), m.group(2)


def violation(source, rel, target):
    for applies, forbidden, text in COMPONENT_RULES:
        if applies(source) and target not in LIBRARY_FENCES and forbidden(
                target):
            return text
    home = LIBRARY_FENCES.get(target)
    if home and source != home and not is_test_code(rel):
        return f"<{target}> outside {home}"
    return None


def scan(root):
    """(violations, edges): edges counts includes between components."""
    violations = []
    edges = collections.Counter()
    for rel in sources(root):
        source = component_of_path(rel)
        for number, bracket, path in includes(root, rel):
            target = target_of_include(bracket, path)
            if target is None:
                continue
            rule = violation(source, rel, target)
            if rule:
                violations.append(f"{rel}:{number}: #include {bracket}{path}"
                                  f"{'>' if bracket == '<' else chr(34)}"
                                  f" breaks '{rule}'")
            product = not is_test_code(rel)
            if (target != source and target not in LIBRARY_FENCES and product
                    and source not in ("tests", "bench")):
                edges[(source, target)] += 1
    return violations, edges


def cycles(edges):
    """One message per component cycle of the product graph: the folders
    must stay acyclic (a cycle means neither side can be read, built or
    replaced alone)."""
    graph = collections.defaultdict(set)
    for (a, b) in edges:
        graph[a].add(b)
    found, state = [], {}

    def visit(node, path):
        state[node] = "open"
        for nxt in sorted(graph[node]):
            if state.get(nxt) == "open":
                loop = path[path.index(nxt):] + [nxt]
                found.append("component cycle: " + " -> ".join(loop))
            elif nxt not in state:
                visit(nxt, path + [nxt])
        state[node] = "done"

    for node in sorted(graph):
        if node not in state:
            visit(node, [node])
    return found


def mermaid(edges):
    def node(c):
        return c.replace("/", "_")

    lines = ["```mermaid", "graph TD"]
    for c in sorted({c for edge in edges for c in edge}):
        lines.append(f'  {node(c)}["{c}"]')
    for (a, b) in sorted(edges):
        lines.append(f"  {node(a)} --> {node(b)}")
    lines.append("```")
    return "\n".join(lines)


DOC_BEGIN = "<!-- layering-graph:begin (tools/layering/check_layering.py --graph) -->"
DOC_END = "<!-- layering-graph:end -->"


def check_doc(path, graph):
    """None if the graph block of `path` is `graph`, else what is wrong."""
    with open(path, encoding="utf-8") as f:
        text = f.read()
    if DOC_BEGIN not in text or DOC_END not in text:
        return f"{path}: no graph block ({DOC_BEGIN} ... {DOC_END})"
    block = text.split(DOC_BEGIN, 1)[1].split(DOC_END, 1)[0].strip()
    if block != graph:
        return (f"{path}: the drawn graph is not the one the includes make; "
                f"replace its block with the output of --graph:\n{graph}")
    return None


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--root", default=os.path.join(
        os.path.dirname(os.path.abspath(__file__)), "..", ".."))
    parser.add_argument("--graph", action="store_true",
                        help="print the product include graph (Mermaid)")
    parser.add_argument("--check-doc", metavar="MD",
                        help="also fail unless MD draws the same graph")
    args = parser.parse_args()
    root = os.path.abspath(args.root)
    violations, edges = scan(root)
    violations += cycles(edges)
    if args.graph:
        print(mermaid(edges))
    if args.check_doc:
        problem = check_doc(args.check_doc, mermaid(edges))
        if problem:
            violations.append(problem)
    for v in violations:
        print(v, file=sys.stderr)
    if violations:
        print(f"layering: {len(violations)} forbidden include(s) or stale "
              f"graph", file=sys.stderr)
        return 1
    if not args.graph:
        print(f"layering: ok ({sum(edges.values())} product includes between "
              f"{len(edges)} component pairs)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
