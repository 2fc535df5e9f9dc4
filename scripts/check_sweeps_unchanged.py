#!/usr/bin/env python3
"""Every shipped sweep gives the same tables from two noisevo binaries, timings aside.

    python3 scripts/check_sweeps_unchanged.py OLD_NOISEVO NEW_NOISEVO [--trials 2] [--sweeps a.yaml b.yaml]
        [--old-sweeps DIR]

--old-sweeps: the old binary runs the file of the same name from DIR (a checkout's scenarios/sweeps), for a
change that rewrites the sweep files themselves (e.g. pins replaced by a protocol): the tables must still agree.

A refactoring of how options are declared must not change a single number or name. Each sweep of
scenarios/sweeps/ runs with both binaries with its trials cut to --trials (trial t of a cell is the same draw
whatever the count), and results.csv and summary.csv are compared on every column the old binary writes except
the timings (init_ms, refine_ms and their means): the configuration names, the cells, every error, every count.
Columns the new binary adds (e.g. option.*) are reported, not compared. Exit 0 when every sweep matches, 1 when
one differs (printing the first differing row and column), 2 on bad usage."""
import argparse
import csv
import os
import re
import subprocess
import sys
import tempfile

import yaml

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
TIMINGS = {"init_ms", "refine_ms", "init_ms_mean", "refine_ms_mean", "ms_per_pair", "ms_per_pair_mean"}


def read(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], rows[1:]


def compare(old_path, new_path):
    """None when equal on the old columns (timings aside), else a description of the first difference."""
    old_header, old_rows = read(old_path)
    new_header, new_rows = read(new_path)
    missing = [c for c in old_header if c not in new_header]
    if missing:
        return "columns gone: %s" % missing
    if len(old_rows) != len(new_rows):
        return "%d rows, was %d" % (len(new_rows), len(old_rows))
    at = {c: new_header.index(c) for c in old_header}
    for r, (a, b) in enumerate(zip(old_rows, new_rows)):
        for i, c in enumerate(old_header):
            if c not in TIMINGS and a[i] != b[at[c]]:
                return "row %d column %s: %r, was %r" % (r + 1, c, b[at[c]], a[i])
    return None


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("old")
    ap.add_argument("new")
    ap.add_argument("--trials", type=int, default=2)
    ap.add_argument("--threads", type=int, default=0)
    ap.add_argument("--sweeps", nargs="*", help="sweep files (default: every scenarios/sweeps/*.yaml)")
    ap.add_argument("--old-sweeps", help="the old binary's sweep folder (default: the same files)")
    a = ap.parse_args()
    if a.trials < 1:
        ap.error("--trials: must be >= 1")
    sweeps = a.sweeps or sorted(os.path.join(ROOT, "scenarios", "sweeps", f)
                                for f in os.listdir(os.path.join(ROOT, "scenarios", "sweeps")) if f.endswith(".yaml"))
    failed = 0
    def cut_copy(path, tmp, tag):
        """The file's own text with two lines changed (re-serialising it would change its labels' style)."""
        text = open(path).read()
        trials = min(a.trials, int(yaml.safe_load(text).get("trials", 10)))
        text, n = re.subn(r"(?m)^trials:.*$", "trials: %d" % trials, text)
        if n == 0:
            text += "\ntrials: %d\n" % trials
        here = os.path.dirname(os.path.abspath(path))
        text = re.sub(r"(?m)^base: *(\S+) *$",
                      lambda m: "base: " + (m.group(1) if os.path.isabs(m.group(1)) else os.path.join(here, m.group(1))),
                      text)
        out = os.path.join(tmp, os.path.splitext(os.path.basename(path))[0] + tag + ".yaml")
        with open(out, "w") as f:
            f.write(text)
        return out

    with tempfile.TemporaryDirectory() as tmp:
        for path in sweeps:
            name = os.path.splitext(os.path.basename(path))[0]
            old_path = os.path.join(a.old_sweeps, os.path.basename(path)) if a.old_sweeps else path
            cuts = {"old": cut_copy(old_path, tmp, ".old"), "new": cut_copy(path, tmp, ".new")}
            for which, binary in (("old", a.old), ("new", a.new)):
                r = subprocess.run([binary, "sweep", cuts[which], "--out", os.path.join(tmp, name + "_" + which),
                                    "--threads", str(a.threads)], capture_output=True, text=True)
                if r.returncode != 0:
                    print("%s: the %s binary failed (exit %d): %s" % (name, which, r.returncode, r.stderr.strip()))
                    failed += 1
                    break
            else:
                diffs = [(t, compare(os.path.join(tmp, name + "_old", t), os.path.join(tmp, name + "_new", t)))
                         for t in ("results.csv", "summary.csv")]
                bad = [(t, d) for t, d in diffs if d]
                old_cols = set(read(os.path.join(tmp, name + "_old", "results.csv"))[0])
                added = [c for c in read(os.path.join(tmp, name + "_new", "results.csv"))[0] if c not in old_cols]
                if bad:
                    failed += 1
                    for t, d in bad:
                        print("%s: %s differs: %s" % (name, t, d))
                else:
                    rows = len(read(os.path.join(tmp, name + "_new", "results.csv"))[1])
                    print("%s: same (%d rows; %d columns added)" % (name, rows, len(added)))
    print("%d of %d sweeps differ" % (failed, len(sweeps)))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
