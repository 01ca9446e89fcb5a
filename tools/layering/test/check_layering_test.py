#!/usr/bin/env python3
"""Negative self-test of check_layering.py: every fixture tree under
fixtures/ but `clean` holds exactly one forbidden include (its name says
which rule), and the checker must fail on it naming that file; `clean`
holds allowed edges (and test code inside the library fences) and must pass.
"""

import os
import subprocess
import sys
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
CHECKER = os.path.join(HERE, "..", "check_layering.py")
FIXTURES = os.path.join(HERE, "fixtures")

# fixture tree -> the rule text the checker must report
EXPECTED = {
    "proto_includes_ours": "proto includes nothing else of ours",
    "client_to_server": "client -> server",
    "policy_to_client": "policy -> server or client",
    "policy_to_server": "policy -> server or client",
    "robot_to_server": "robot -> server",
    "store_to_http": "store/recog/vlm/distill -> http",
    "recog_to_http": "store/recog/vlm/distill -> http",
    "vlm_to_http": "store/recog/vlm/distill -> http",
    "distill_to_http": "store/recog/vlm/distill -> http",
    "sqlite_outside_store": "<sqlite3> outside server/store",
    "curl_outside_vlm": "<curl> outside server/vlm",
    "libpq_outside_store": "<libpq> outside server/store",
    "component_cycle": "component cycle: server/api -> server/mcp -> server/api",
}


def run(tree):
    return subprocess.run(
        [sys.executable, CHECKER, "--root", os.path.join(FIXTURES, tree)],
        capture_output=True, text=True, check=False)


class CheckLayeringTest(unittest.TestCase):

    def test_every_rule_has_a_fixture(self):
        trees = set(os.listdir(FIXTURES)) - {"clean"}
        self.assertEqual(trees, set(EXPECTED))

    def test_each_forbidden_include_fails(self):
        for tree, rule in EXPECTED.items():
            with self.subTest(tree=tree):
                result = run(tree)
                self.assertEqual(result.returncode, 1, result.stderr)
                self.assertIn(rule, result.stderr)
                self.assertIn("layering: 1 forbidden include", result.stderr)

    def test_a_stale_graph_in_the_docs_fails(self):
        root = os.path.join(FIXTURES, "clean")
        doc = os.path.join(os.environ.get("TMPDIR", "/tmp"),
                           f"layering_doc_{os.getpid()}.md")
        with open(doc, "w", encoding="utf-8") as f:
            f.write("<!-- layering-graph:begin (tools/layering/"
                    "check_layering.py --graph) -->\n```mermaid\ngraph TD\n"
                    "  robot --> proto\n```\n<!-- layering-graph:end -->\n")
        try:
            result = subprocess.run(
                [sys.executable, CHECKER, "--root", root, "--check-doc", doc],
                capture_output=True, text=True, check=False)
        finally:
            os.remove(doc)
        self.assertEqual(result.returncode, 1, result.stderr)
        self.assertIn("not the one the includes make", result.stderr)

    def test_clean_tree_passes(self):
        result = run("clean")
        self.assertEqual(result.returncode, 0, result.stderr)
        self.assertIn("layering: ok", result.stdout)


if __name__ == "__main__":
    unittest.main()
