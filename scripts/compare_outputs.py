#!/usr/bin/env python3
"""Compares two trees of planner-cli outputs written by scripts/compare-results.

    compare_outputs.py [--old-root DIR --new-root DIR] OLD_DIR NEW_DIR [PART/NAME...]

Each tree holds one directory per case (PART/NAME/) with the files the run wrote, `rc` (the
exit code), `stdout` (or `stdout.json`) and `stderr`. For every case (the ones named, else
all) it checks the exit codes and then every output file, and prints one PASS/FAIL line
per file:

  *.json   parsed and compared field by field; numbers by their JSON text (serde_json prints
           the shortest text that reads back to the same f64, so equal text is equal bits);
           keys in COMPUTE_TIME_KEYS are skipped at any depth
  *.csv    compared line by line, cell by cell, as text (Rust prints floats the same way)
  stdout   compared as text, with the wall-clock part of each line ("computed in ...") cut
  stderr   not compared (messages may be reworded); its first line is shown on a failure
  *.mcap, *.svg, *.png: skipped

--old-root and --new-root name the checkouts the two sides read their inputs from: a path
one side writes that starts there (the robot's URDF and sidecar, which the planner makes
absolute) is compared with that start replaced by <tree>, the rest of the path as it is.

Two sides that exit with the same non-zero code count as equal (a PASS line says so); their
files, if any, are compared as usual. Exit status: 0 when everything is equal, 1 otherwise,
2 on bad usage.
Python 3 standard library only.
"""

import json
import os
import re
import sys

# Wall-clock times: the only fields that may differ between two runs of one binary.
COMPUTE_TIME_KEYS = frozenset(
    {
        "compute_time_s",  # plan summary, job summary
        "compute_s",  # job placement
        "probe_time_s",  # job summary stages
        "layout_time_s",
        "plan_compute_s",
        "moves_time_s",
        "coverage_time_s",
    }
)
# A wall-clock key and the number after it (a `"` inside a JSON string is escaped, so a
# match not preceded by a backslash is a key; one that is gets no mask, which can only make
# the texts differ and send the pair to the field walk).
WALL_CLOCK_KEY = re.compile(rb'"(?:' + "|".join(sorted(COMPUTE_TIME_KEYS)).encode() + rb')"')
NUMBER_AFTER_KEY = re.compile(rb"\s*:\s*-?[0-9][0-9.eE+-]*")
SKIPPED_SUFFIXES = (".mcap", ".svg", ".png")
NOT_OUTPUTS = {"rc", "stderr"}
WALL_CLOCK_IN_TEXT = re.compile(r"computed in .*$", re.MULTILINE)
SHOWN_CHARS = 120


class Num(str):
    """A JSON number kept as its text."""


MISSING = object()  # the value of a key one side does not have


def load_json(path, side):
    def relative(value):
        if isinstance(value, Num):
            return value
        if isinstance(value, str):
            return ROOTS.relative(side, value)
        if isinstance(value, list):
            return [relative(v) for v in value]
        if isinstance(value, dict):
            return {k: relative(v) for k, v in value.items()}
        return value

    with open(path, encoding="utf-8") as f:
        return relative(json.load(f, parse_float=Num, parse_int=Num, parse_constant=Num))


def show(value):
    """A value for a report line: a number or string as it is, a container abbreviated."""
    if value is MISSING:
        return "(missing)"
    if isinstance(value, Num):
        return str(value)
    text = json.dumps(value, ensure_ascii=False)
    return text if len(text) <= SHOWN_CHARS else text[:SHOWN_CHARS] + "…"


def kind(value):
    if isinstance(value, Num):
        return "number"
    if isinstance(value, str):
        return "string"
    if isinstance(value, bool):
        return "bool"
    if value is None:
        return "null"
    return type(value).__name__


class JsonDiff:
    """Walks two JSON values in step; keeps the first difference and counts them all."""

    def __init__(self):
        self.first = None
        self.count = 0

    def differ(self, path, old, new):
        self.count += 1
        if self.first is None:
            self.first = (path or "(top)", old, new)

    def walk(self, path, old, new):
        if isinstance(old, dict) and isinstance(new, dict):
            for key in old:
                if key in COMPUTE_TIME_KEYS:
                    continue
                sub = f"{path}.{key}" if path else key
                if key not in new:
                    self.differ(sub, old[key], MISSING)
                else:
                    self.walk(sub, old[key], new[key])
            for key in new:
                if key not in old and key not in COMPUTE_TIME_KEYS:
                    sub = f"{path}.{key}" if path else key
                    self.differ(sub, MISSING, new[key])
        elif isinstance(old, list) and isinstance(new, list):
            for i, (a, b) in enumerate(zip(old, new)):
                self.walk(f"{path}[{i}]", a, b)
            if len(old) != len(new):
                self.differ(f"{path} (length)", Num(len(old)), Num(len(new)))
        elif kind(old) != kind(new) or old != new:
            self.differ(path, old, new)


class Roots:
    """The checkout each side read from, to compare the paths it writes relative to it."""

    TOKEN = "<tree>/"

    def __init__(self, old=None, new=None):
        self.old = old.rstrip("/") + "/" if old else None
        self.new = new.rstrip("/") + "/" if new else None

    def relative(self, side, text):
        root = self.old if side == "old" else self.new
        return text.replace(root, self.TOKEN) if root else text

    def relative_bytes(self, side, data):
        root = self.old if side == "old" else self.new
        if not root:
            return data
        # json.dumps gives the root as serde_json writes it inside a string.
        quoted = json.dumps(root, ensure_ascii=False)[:-1].encode()
        return data.replace(quoted, json.dumps(self.TOKEN)[:-1].encode())


ROOTS = Roots()


def masked_json(path, side):
    """The file's bytes with every wall-clock value replaced by 0, paths relative to its tree."""
    with open(path, "rb") as f:
        data = ROOTS.relative_bytes(side, f.read())
    parts, last = [], 0
    for key in WALL_CLOCK_KEY.finditer(data):
        if data[key.start() - 1 : key.start()] == b"\\":
            continue
        value = NUMBER_AFTER_KEY.match(data, key.end())
        if value:
            parts += [data[last : key.end()], b":0"]
            last = value.end()
    parts.append(data[last:])
    return b"".join(parts)


def compare_json(old_path, new_path, may_be_empty):
    # Equal bytes after masking are equal fields; parsing (ten times slower) only when they
    # differ keeps gigabytes of plans to a minute. Differing bytes may still be equal
    # fields (key order is not part of the result): the walk decides.
    old_bytes, new_bytes = masked_json(old_path, "old"), masked_json(new_path, "new")
    if not may_be_empty:
        for side, data in (("old", old_bytes), ("new", new_bytes)):
            if not data.strip():
                return f"empty on the {side} side"
    if old_bytes == new_bytes:
        return None
    try:
        old, new = load_json(old_path, "old"), load_json(new_path, "new")
    except (ValueError, UnicodeDecodeError) as e:
        return f"not valid JSON: {e}"
    d = JsonDiff()
    d.walk("", old, new)
    if d.first is None:
        return None
    where, a, b = d.first
    fields = "1 field differs" if d.count == 1 else f"{d.count} fields differ"
    return f"{fields}; first {where}: old {show(a)}, new {show(b)}"


def read_lines(path):
    with open(path, encoding="utf-8", errors="replace") as f:
        return f.read().splitlines()


def compare_csv(old_path, new_path):
    old, new = read_lines(old_path), read_lines(new_path)
    header = old[0].split(",") if old else []
    for i, (a, b) in enumerate(zip(old, new)):
        if a == b:
            continue
        ca, cb = a.split(","), b.split(",")
        for j, (x, y) in enumerate(zip(ca, cb)):
            if x != y:
                column = header[j] if j < len(header) else f"column {j + 1}"
                return f"line {i + 1}, {column}: old {x}, new {y}"
        return f"line {i + 1}: {len(ca)} vs {len(cb)} cells"
    if len(old) != len(new):
        return f"{len(old)} vs {len(new)} lines"
    return None


def compare_text(old_path, new_path):
    def masked(path, side):
        with open(path, encoding="utf-8", errors="replace") as f:
            text = ROOTS.relative(side, f.read())
        return WALL_CLOCK_IN_TEXT.sub("computed in (time)", text).splitlines()

    old, new = masked(old_path, "old"), masked(new_path, "new")
    for i, (a, b) in enumerate(zip(old, new)):
        if a != b:
            return f"line {i + 1}: old {a.strip()!r}, new {b.strip()!r}"
    if len(old) != len(new):
        return f"{len(old)} vs {len(new)} lines"
    return None


def compare_file(name, old_path, new_path):
    if name.endswith(".json"):
        # A run that fails prints nothing: an empty stdout.json is no output, not a bad one.
        return compare_json(old_path, new_path, may_be_empty=name.startswith("stdout"))
    if name.endswith(".csv"):
        return compare_csv(old_path, new_path)
    return compare_text(old_path, new_path)


def outputs(case_dir):
    """Output files of a case, relative to its directory, pictures and logs left out."""
    found = set()
    for root, _, files in os.walk(case_dir):
        for f in files:
            rel = os.path.relpath(os.path.join(root, f), case_dir)
            if rel in NOT_OUTPUTS or rel.endswith(SKIPPED_SUFFIXES):
                continue
            found.add(rel)
    return found


def exit_code(case_dir):
    try:
        with open(os.path.join(case_dir, "rc"), encoding="utf-8") as f:
            return f.read().strip()
    except OSError:
        return None


def first_stderr_line(case_dir):
    try:
        lines = read_lines(os.path.join(case_dir, "stderr"))
    except OSError:
        return ""
    return lines[0].strip() if lines else ""


class Tally:
    """Prints the PASS/FAIL lines and remembers whether any failed."""

    def __init__(self):
        self.failed = False

    def line(self, ok, what, detail=""):
        print(f"{'PASS' if ok else 'FAIL'}  {what}{'  ' + detail if detail else ''}")
        self.failed = self.failed or not ok


def compare_case(case, old_dir, new_dir, tally):
    a, b = os.path.join(old_dir, case), os.path.join(new_dir, case)
    rc_a, rc_b = exit_code(a), exit_code(b)
    if rc_a is None or rc_b is None:
        tally.line(False, case, "did not run on the " + ("old" if rc_a is None else "new") + " side")
        return
    if rc_a != rc_b:
        why = f"exit code old {rc_a}, new {rc_b}"
        for side, d in (("old", a), ("new", b)):
            if first_stderr_line(d):
                why += f"; {side} stderr: {first_stderr_line(d)}"
        tally.line(False, case, why)
        return
    files_a, files_b = outputs(a), outputs(b)
    for f in sorted(files_a ^ files_b):
        tally.line(False, f"{case}/{f}", "written on the " + ("old" if f in files_a else "new") + " side only")
    written = files_a & files_b
    if rc_a != "0":
        # Refusals (exit 2) and unsafe replans (exit 1, remainder written all the same).
        stderr = first_stderr_line(a)
        tally.line(True, case, f"both sides exit with code {rc_a}" + (f": {stderr}" if stderr else ""))
    for f in sorted(written):
        why = compare_file(f, os.path.join(a, f), os.path.join(b, f))
        tally.line(why is None, f"{case}/{f}", why or "")


def cases(tree):
    """Case directories (PART/NAME) of an output tree."""
    found = set()
    for part in sorted(os.listdir(tree)):
        part_dir = os.path.join(tree, part)
        if os.path.isdir(part_dir):
            found.update(f"{part}/{name}" for name in os.listdir(part_dir))
    return found


def main(argv):
    global ROOTS
    args, roots = argv[1:], {}
    while args[:1] in (["--old-root"], ["--new-root"]) and len(args) >= 2:
        roots[args[0][2:5]] = args[1]
        args = args[2:]
    if len(args) < 2 or not all(os.path.isdir(d) for d in args[:2]):
        print(
            "usage: compare_outputs.py [--old-root DIR --new-root DIR] OLD_DIR NEW_DIR [PART/NAME...]",
            file=sys.stderr,
        )
        return 2
    ROOTS = Roots(roots.get("old"), roots.get("new"))
    old_dir, new_dir, chosen = args[0], args[1], args[2:]
    tally = Tally()
    for case in chosen or sorted(cases(old_dir) | cases(new_dir)):
        compare_case(case, old_dir, new_dir, tally)
    return 1 if tally.failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
