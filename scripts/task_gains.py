#!/usr/bin/env python3
"""SAAC's settings over the four polishing-task profiles against AAC, pass by pass: the
approach gains k_p × k_d and the derivative's input (`saac sweep` runs no task, so each
point is a `saac run --headless` of an edited copy of the profile). Prints, per setting,
how many of the passes' mean and max |e_f| are below AAC's, the sum of the mean ratios and
the worst max ratio. The README's "SAAC with a noisy sensor" section quotes it.

    python3 scripts/task_gains.py [path/to/saac]
"""
import itertools
import json
import os
import re
import subprocess
import sys

SAAC = sys.argv[1] if len(sys.argv) > 1 else "target/release/saac"
TASKS = ["soft-patch", "wavy-plate", "tilted-plate", "step-edge"]


def run(profile, controller):
    out = subprocess.run([SAAC, "run", "--headless", "--no-log", "--profile", profile,
                          "--controller", controller, "--report", "json"],
                         capture_output=True, text=True, check=True)
    return json.loads(out.stdout)


def edited(name, de, k_p, k_d):
    text = open(f"profiles/{name}.toml").read()
    text = text.replace("de_f_cutoff_hz = 20.0 ", f'de_f_input = "{de}"\nde_f_cutoff_hz = 20.0 ', 1)
    text = re.sub(r"^k_p = [0-9.]+ ", f"k_p = {k_p} ", text, count=1, flags=re.M)
    text = re.sub(r"^k_d_s = [0-9.]+ ", f"k_d_s = {k_d} ", text, count=1, flags=re.M)
    # In the profiles' folder: the task file is relative to it.
    path = f"profiles/_sweep-{name}.toml"
    open(path, "w").write(text)
    return path


def main():
    aac = {t: run(f"profiles/{t}.toml", "aac") for t in TASKS}
    print("input    k_p  k_d   below AAC  sum mean ratio  worst max ratio")
    for de, k_p, k_d in itertools.product(["measured", "estimate"], [4.0, 5.0, 6.0, 8.0],
                                          [0.1, 0.2, 0.3, 0.4]):
        wins = total = 0
        mean_sum = worst = 0.0
        for t in TASKS:
            path = edited(t, de, k_p, k_d)
            try:
                r = run(path, "saac")
            finally:
                os.remove(path)
            for a, s in zip(aac[t]["passes"], r["passes"]):
                total += 2
                wins += (s["mean_abs_error_n"] < a["mean_abs_error_n"]) + (s["max_abs_error_n"] < a["max_abs_error_n"])
                mean_sum += s["mean_abs_error_n"] / a["mean_abs_error_n"]
                worst = max(worst, s["max_abs_error_n"] / a["max_abs_error_n"])
        print(f"{de:8} {k_p:4} {k_d:4} {wins:5}/{total:<5} {mean_sum:15.2f} {worst:16.3f}")


if __name__ == "__main__":
    main()
