#!/usr/bin/env python3
"""The benchmarks' smoke run in CI: runs the benchmark binary once, with a minimal time per benchmark, and fails
when it crashes, when a benchmark reports an error (a wrong answer: SkipWithError), or when none ran.

usage: check_bench.py NOISEVO_BENCH
Timings from such a run mean nothing; docs/performance.md says how the real medians are measured.
"""
import json
import os
import subprocess
import sys
import tempfile

binary = sys.argv[1]
with tempfile.TemporaryDirectory() as work:
    out = os.path.join(work, "bench.json")
    run = subprocess.run([binary, "--benchmark_min_time=0.001", "--benchmark_out=" + out,
                          "--benchmark_out_format=json"], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    if run.returncode != 0:
        sys.exit(f"FAIL the benchmark binary exited {run.returncode}: {run.stderr.strip()[-500:]}")
    benchmarks = json.load(open(out))["benchmarks"]
shared_missing = not os.path.isdir(os.environ.get("NOISEVO_SHARED_DATA", "/nonexistent"))
errors = [b for b in benchmarks if b.get("error_occurred")]
failed = [b for b in errors if not (shared_missing and "shared/data is absent" in b.get("error_message", ""))]
for b in failed:
    print(f"FAIL {b['name']}: {b.get('error_message')}")
print(f"{len(benchmarks) - len(errors)} passed, {len(failed)} failed")
sys.exit(1 if failed or not benchmarks else 0)
