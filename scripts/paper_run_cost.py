#!/usr/bin/env python3
"""Wall time of a 20 s paper run with its log, beyond process start-up.

Alternates, ROUNDS times: `saac --version` (start-up), a headless run of one period (5 ms) without a log
(start-up plus profile load), the 20 s run without a log, and the 20 s run with its log.
Prints the median and min of each and the differences. Usage:
    scripts/paper_run_cost.py [ROUNDS] [SAAC]
"""
import os
import statistics
import subprocess
import sys
import tempfile
import time

rounds = int(sys.argv[1]) if len(sys.argv) > 1 else 20
saac = sys.argv[2] if len(sys.argv) > 2 else "target/release/saac"
profile = "profiles/paper-s1.toml"
tmp = tempfile.mkdtemp()
base = [saac, "run", "--headless", "--profile", profile]
cases = {
    "version": lambda i: [saac, "--version"],
    "run1p_nolog": lambda i: base + ["--duration", "0.005", "--no-log"],
    "run20_nolog": lambda i: base + ["--no-log"],
    "run20_log": lambda i: base + ["--log", os.path.join(tmp, f"{i}.mcap")],
}
times = {k: [] for k in cases}
for i in range(rounds):
    for k, argv in cases.items():
        t0 = time.perf_counter()
        subprocess.run(argv(i), check=True, stdout=subprocess.DEVNULL)
        times[k].append((time.perf_counter() - t0) * 1e3)
for k, v in times.items():
    print(f"{k:12} median {statistics.median(v):7.2f} ms  min {min(v):7.2f} ms")
med = {k: statistics.median(v) for k, v in times.items()}
mn = {k: min(v) for k, v in times.items()}
for a, b in [("run20_log", "version"), ("run20_log", "run1p_nolog"), ("run20_log", "run20_nolog")]:
    print(f"{a} - {b}: median {med[a] - med[b]:6.2f} ms  min {mn[a] - mn[b]:6.2f} ms")
# Paired per round: the same round's neighbours share the machine's load.
for a, b in [("run20_log", "version"), ("run20_log", "run1p_nolog")]:
    d = [x - y for x, y in zip(times[a], times[b])]
    print(f"paired {a} - {b}: median {statistics.median(d):6.2f} ms")
