#!/usr/bin/env python3
"""The estimator folders' include graph is acyclic, and in the documented order (docs/development.md#layout):
geometry < kernels < solvers < robust < refine < vo, with options above robust and refine. A folder may include
only folders below it; the simulator (sim/ but sim/eval/, which evaluates the estimators, and sim/testing/) includes
only estimators/geometry/, the library of its own (noisevo::geometry, Eigen only) both build on; no library includes
tools/."""
import os
import re
import sys

ROOT = sys.argv[1] if len(sys.argv) > 1 else os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
ORDER = ["geometry", "kernels", "solvers", "robust", "refine", "vo", "options"]
INCLUDE = re.compile(r'#include "(estimators/([a-z_]+)/|sim/|tools/)')
problems = []
for top in ("estimators", "sim"):
    for dirpath, _, files in os.walk(os.path.join(ROOT, top)):
        for name in files:
            if not name.endswith((".h", ".cc")):
                continue
            path = os.path.join(dirpath, name)
            rel = os.path.relpath(path, ROOT)
            folder = rel.split(os.sep)[1] if top == "estimators" else None
            for line_no, line in enumerate(open(path, encoding="utf-8"), 1):
                m = INCLUDE.match(line.strip())
                if not m:
                    continue
                if m.group(1) == "tools/":
                    problems.append("%s:%d: a library includes tools/" % (rel, line_no))
                elif (top == "sim" and m.group(2) and m.group(2) != "geometry" and
                      not rel.startswith((os.path.join("sim", "eval"), os.path.join("sim", "testing")))):
                    problems.append("%s:%d: the simulator includes estimators/%s (only geometry/)" % (rel, line_no, m.group(2)))
                elif top == "estimators" and m.group(1) == "sim/":
                    problems.append("%s:%d: the estimators include sim/" % (rel, line_no))
                elif top == "estimators" and m.group(2) and m.group(2) != folder:
                    if ORDER.index(m.group(2)) > ORDER.index(folder) or (folder == "vo" and m.group(2) == "options"):
                        problems.append("%s:%d: %s includes %s, above it" % (rel, line_no, folder, m.group(2)))
for p in problems:
    print("FAIL " + p)
print("%d passed, %d failed" % (0 if problems else 1, 1 if problems else 0))
sys.exit(1 if problems else 0)
