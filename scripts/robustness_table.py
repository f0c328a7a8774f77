#!/usr/bin/env python3
"""The robustness table of docs/robustness.md: `saac sweep` over the rest-position error on
S1 with the stiffness estimate exact (k̂_e(0) = k_e = 1000 N/m), for AAC and SAAC, adapting
and with frozen estimates, against eq. 55 and the closed form of the frozen law.

    python3 scripts/robustness_table.py [path/to/saac]
"""
import csv
import os
import subprocess
import sys
import tempfile

SAAC = sys.argv[1] if len(sys.argv) > 1 else "target/release/saac"
K, K_E, F_D = 1000.0, 1000.0, 10.0


def sweep(profile, frozen, out):
    cmd = [SAAC, "sweep", "--profile", profile, "--controllers", "aac,saac",
           "--axis", "dx_e_m=-0.1:0.1:21", "--csv", out]
    if frozen:
        cmd.append("--frozen")
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    return {(r["controller"], round(float(r["dx_e_m"]), 4)): r for r in csv.DictReader(open(out))}


def cell(r):
    if not r["contact_s"]:
        return "no contact"
    f = F_D - float(r["mean_error_n"])
    settle = r["settle_s"]
    return f"{f:.2f} N, settled {float(settle):.2f} s" if settle else f"{f:.2f} N"


def main():
    text = open("profiles/paper-s1.toml").read().replace(
        "k_hat0_n_per_m = 1500.0 ", "k_hat0_n_per_m = 1000.0 ")
    with tempfile.TemporaryDirectory() as d:
        prof = os.path.join(d, "s1-exact.toml")
        open(prof, "w").write(text)
        adapt = sweep(prof, False, os.path.join(d, "a.csv"))
        frozen = sweep(prof, True, os.path.join(d, "f.csv"))
    print("| Δx_e = x_e − x̂_e (mm) | AAC eq. 55 | AAC adapting | AAC frozen | frozen, closed form "
          "| SAAC eq. 55 | SAAC adapting | SAAC frozen | frozen, closed form |")
    print("|---|---|---|---|---|---|---|---|---|")
    for i in range(21):
        dx = round(-0.1 + 0.01 * i, 4)  # the sweep's x̂_e(0) − x_e
        delta = -dx + 0.0               # the paper's Δx_e = x_e − x̂_e (no "-0")
        row = [f"{delta * 1e3:+.0f}"]
        for ctrl, k_p in (("aac", 1.0), ("saac", 3.0)):
            lo = -(K + k_p * K_E) * F_D / (K * K_E)
            hi = k_p * F_D / K
            inside = "inside" if lo < delta < hi else "outside"
            pred = max(F_D + K * K_E * delta / (K + k_p * K_E), 0.0)
            row += [inside, cell(adapt[(ctrl, dx)]), cell(frozen[(ctrl, dx)]),
                    f"{pred:.2f} N" if pred > 0 else "no contact"]
        print("| " + " | ".join(row) + " |")


if __name__ == "__main__":
    main()
