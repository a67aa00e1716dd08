#!/usr/bin/env python3
"""Checks that compare_outputs.py finds what it must and passes what is equal.

    python3 scripts/test_compare_outputs.py
"""

import contextlib
import io
import math
import os
import sys
import tempfile
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import compare_outputs  # noqa: E402

PLAN = '{"format":"zmpath-plan","summary":{"duration_s":1.5,"compute_time_s":%s},"samples":[{"t":0.0,"q":[%s,2.0]}]}'
Q = 0.1 + 0.2  # 0.30000000000000004


def one_ulp_up(x):
    return repr(math.nextafter(x, math.inf))


class CompareOutputs(unittest.TestCase):
    def setUp(self):
        self.root = tempfile.TemporaryDirectory()
        self.addCleanup(self.root.cleanup)

    def case(self, side, name, files, rc=0):
        d = os.path.join(self.root.name, side, name)
        os.makedirs(d, exist_ok=True)
        files = {"rc": f"{rc}\n", "stderr": "", **files}
        for f, text in files.items():
            with open(os.path.join(d, f), "w", encoding="utf-8") as out:
                out.write(text)

    def compare(self, *roots):
        """(exit status, printed lines) of a run over the two sides."""
        old, new = (os.path.join(self.root.name, s) for s in ("old", "new"))
        printed = io.StringIO()
        with contextlib.redirect_stdout(printed):
            status = compare_outputs.main(["compare_outputs.py", *roots, old, new])
        return status, printed.getvalue().splitlines()

    def test_equal_but_for_compute_time_and_key_order_passes(self):
        self.case("old", "plans/a", {"plan.json": PLAN % ("0.25", repr(Q))})
        swapped = PLAN.replace('"duration_s":1.5,"compute_time_s":%s', '"compute_time_s":%s,"duration_s":1.5')
        self.case("new", "plans/a", {"plan.json": swapped % ("7.5", repr(Q))})
        status, lines = self.compare()
        self.assertEqual(status, 0, lines)
        self.assertEqual(lines, ["PASS  plans/a/plan.json"])

    def test_one_ulp_is_found_with_its_path(self):
        self.case("old", "plans/a", {"plan.json": PLAN % ("0.25", repr(Q))})
        self.case("new", "plans/a", {"plan.json": PLAN % ("0.25", one_ulp_up(Q))})
        status, lines = self.compare()
        self.assertEqual(status, 1)
        self.assertIn(f"samples[0].q[0]: old 0.30000000000000004, new {one_ulp_up(Q)}", lines[0])

    def test_a_number_written_differently_differs(self):
        # 1.0 and 1 are the same value but not the same JSON text: not bit-identical output.
        self.case("old", "plans/a", {"plan.json": '{"x":1.0}'})
        self.case("new", "plans/a", {"plan.json": '{"x":1}'})
        self.assertEqual(self.compare()[0], 1)

    def test_missing_key_length_and_type_differ(self):
        changed = ['{"a":[1,2]}', '{"a":[1,2,3],"b":null}', '{"a":["1",2,3]}']
        for i, new in enumerate(changed):
            self.case("old", f"plans/{i}", {"plan.json": '{"a":[1,2,3]}'})
            self.case("new", f"plans/{i}", {"plan.json": new})
        status, lines = self.compare()
        self.assertEqual(status, 1)
        self.assertEqual(
            lines,
            [
                "FAIL  plans/0/plan.json  1 field differs; first a (length): old 3, new 2",
                "FAIL  plans/1/plan.json  1 field differs; first b: old (missing), new null",
                'FAIL  plans/2/plan.json  1 field differs; first a[0]: old 1, new "1"',
            ],
        )

    def test_csv_cell_and_text_line_differ(self):
        self.case("old", "plans/a", {"plan.csv": "t,q\n0,1.5\n", "stdout": "x 1.00\ncomputed in 3 ms\n"})
        self.case("new", "plans/a", {"plan.csv": "t,q\n0,1.25\n", "stdout": "x 1.00\ncomputed in 9 ms\n"})
        status, lines = self.compare()
        self.assertEqual(status, 1)
        self.assertIn("FAIL  plans/a/plan.csv  line 2, q: old 1.5, new 1.25", lines)
        self.assertIn("PASS  plans/a/stdout", lines)

    def test_exit_codes_and_missing_files(self):
        self.case("old", "replans/1", {"stdout": ""}, rc=2)
        self.case("new", "replans/1", {"stdout": ""}, rc=2)
        self.case("old", "replans/2", {"remainder.json": "{}"}, rc=0)
        self.case("new", "replans/2", {"stdout": ""}, rc=2)
        self.case("old", "jobs/j", {"job.json": "{}", "placement-00.json": "{}"})
        self.case("new", "jobs/j", {"job.json": "{}", "job.mcap": "not compared"})
        self.case("old", "plans/empty", {"plan.json": ""})
        self.case("new", "plans/empty", {"plan.json": ""})
        status, lines = self.compare()
        self.assertEqual(status, 1)
        self.assertIn("PASS  replans/1  both sides exit with code 2", lines)
        self.assertIn("FAIL  replans/2  exit code old 0, new 2", lines)
        self.assertIn("FAIL  jobs/j/placement-00.json  written on the old side only", lines)
        self.assertIn("PASS  jobs/j/job.json", lines)
        self.assertIn("FAIL  plans/empty/plan.json  empty on the old side", lines)
        self.assertFalse(any("job.mcap" in line for line in lines), lines)

    def test_paths_compare_relative_to_their_tree(self):
        robot = '{"robot":{"urdf":"%s/robots/%s.urdf"}}'
        self.case("old", "plans/same", {"plan.json": robot % ("/x/old", "v1"), "stdout": "read /x/old/robots\n"})
        self.case("new", "plans/same", {"plan.json": robot % ("/y/new", "v1"), "stdout": "read /y/new/robots\n"})
        self.case("old", "plans/other", {"plan.json": robot % ("/x/old", "v1")})
        self.case("new", "plans/other", {"plan.json": robot % ("/y/new", "v2")})
        roots = ["--old-root", "/x/old", "--new-root", "/y/new/"]
        status, lines = self.compare(*roots)
        self.assertEqual(status, 1)
        self.assertEqual(
            lines,
            [
                'FAIL  plans/other/plan.json  1 field differs; first robot.urdf: old "<tree>/robots/v1.urdf", new "<tree>/robots/v2.urdf"',
                "PASS  plans/same/plan.json",
                "PASS  plans/same/stdout",
            ],
        )
        # Without the roots the trees' own paths differ.
        self.assertIn('FAIL  plans/same/plan.json  1 field differs; first robot.urdf: old "/x/old/robots/v1.urdf", new "/y/new/robots/v1.urdf"', self.compare()[1])


if __name__ == "__main__":
    unittest.main()
