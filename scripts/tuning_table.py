#!/usr/bin/env python3
"""The README's tuning table: AC, AAC, the paper's SAAC (Table II, derivative on the
measured error, no schedule) and the shipped, tuned SAAC on the realistic profiles, each
the mean over seeds 1-5 (with the range), from `saac sweep`.

    python3 scripts/tuning_table.py [path/to/saac]
"""
import csv
import os
import re
import subprocess
import sys
import tempfile

SAAC = sys.argv[1] if len(sys.argv) > 1 else "target/release/saac"
PAPER = {  # Liu & Li 2023, section 5 (the experiment): contact s, settle s, MSE N²
    "aac": ("1.3", "1.8", "5.4e-3"),
    "saac": ("0.5", "0.9", "7.38e-4"),
}


def paper_law(text):
    """The profile with SAAC as the paper has it: no de_f_input, no [control.tracking]."""
    text = re.sub(r'^de_f_input = .*\n', "", text, flags=re.M)
    return re.sub(r'\n# Gains scheduled by phase.*?(?=\n\[control\.gains\])', "\n", text, flags=re.S)


def rows(profile, controllers, d, tag):
    out = os.path.join(d, f"{tag}.csv")
    subprocess.run([SAAC, "sweep", "--profile", profile, "--controllers", controllers,
                    "--seeds", "1-5", "--axis", "f_d_n=10", "--csv", out],
                   check=True, stdout=subprocess.DEVNULL)
    return list(csv.DictReader(open(out)))


def fig(rs, key, fmt):
    vals = [float(r[key]) for r in rs if r[key]]
    if len(vals) < len(rs):
        return "—"
    m = sum(vals) / len(vals)
    return f"{fmt(m)} ({fmt(min(vals))}–{fmt(max(vals))})"


def main():
    print("| profile | law | contact s | settle s | sensed MSE N² | true-force MSE N² | paper's experiment: contact, settle, MSE |")
    print("|---|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as d:
        for name in ["spring-plate", "paper-experiment"]:
            path = f"profiles/{name}.toml"
            paper = os.path.join(d, f"{name}-paper.toml")
            text = paper_law(open(path).read())
            assert "de_f_input" not in text and "[control.tracking]" not in text
            open(paper, "w").write(text)
            base = rows(path, "ac,aac", d, name)
            laws = [("AC", [r for r in base if r["controller"] == "ac"], None),
                    ("AAC", [r for r in base if r["controller"] == "aac"], "aac"),
                    ("SAAC, paper", rows(paper, "saac", d, name + "-p"), "saac"),
                    ("SAAC, tuned (shipped)", rows(path, "saac", d, name + "-t"), "saac")]
            for law, rs, ref in laws:
                p = ", ".join(PAPER[ref]) if ref and name == "paper-experiment" else ""
                print(f"| {name} | {law} | {fig(rs, 'contact_s', lambda v: f'{v:.3f}')} | "
                      f"{fig(rs, 'settle_s', lambda v: f'{v:.2f}')} | "
                      f"{fig(rs, 'mse_n2', lambda v: f'{v:.2e}')} | "
                      f"{fig(rs, 'true_mse_n2', lambda v: f'{v:.2e}')} | {p} |")


if __name__ == "__main__":
    main()
