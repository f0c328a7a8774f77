#!/usr/bin/env python3
"""Independent reference for the paper cases: the discrete AC/AAC/SAAC law of the design
note (section 3.4) written out directly, on the paper's ideal spring, with Python's own
float arithmetic and RNG. Reads the profile with tomllib (not the Rust parser).

Usage: reference_sim.py PROFILE.toml CONTROLLER   -> one JSON object of metrics.
"""
import json
import math
import random
import sys
import tomllib


def stiffness(spec, t):
    kind = spec["kind"]
    if kind == "constant":
        return spec["k_n_per_m"]
    if kind == "sinusoid":
        return spec["k0_n_per_m"] + spec["amplitude_n_per_m"] * math.sin(spec["omega_rad_per_s"] * t)
    if kind == "steps":
        k = spec["k0_n_per_m"]
        for ts, ks in spec["steps"]:
            if ts <= t:
                k = ks
        return k
    raise SystemExit(f"unsupported stiffness kind {kind}")


def main():
    prof = tomllib.load(open(sys.argv[1], "rb"))
    ctrl = sys.argv[2]
    c, g = prof["control"], prof["control"]["gains"]
    sim = prof["sim"]
    if sim["environment"]["kind"] != "ideal":
        raise SystemExit("reference covers the ideal spring only")
    T = c["period_s"]
    m, b, k = g["m_kg"], g["b_n_s_per_m"], g["k_n_per_m"]
    kp, kd, al, be = g["k_p"], g["k_d_s"], g["alpha"], g["beta"]
    kh, xh = c["k_hat0_n_per_m"], c["x_hat0_m"]
    klo, khi = c["k_hat_range_n_per_m"]
    xlo, xhi = c["x_hat_range_m"]
    fd = prof["set_point"]["f_d_n"]
    xe = sim["x_e_m"]
    noise = sim.get("sensor", {}).get("noise_n", 0.0)
    x0 = prof["start"]["x_m"]
    ph = prof.get("phase", {})
    contact_n = ph.get("contact_n", 0.5)
    band = ph.get("band_frac", 0.05)
    met = prof.get("metrics", {})
    w0, w1 = met.get("window", [10.0, 20.0])
    dur = met.get("duration_s", 20.0)
    ac_xd = c.get("ac_x_d_m", xh - fd / kh)
    rnd = random.Random(12345)

    xd = ac_xd if ctrl == "ac" else xh - fd / kh
    e = xd - x0          # bumpless start: x_c(0) = x0
    de = 0.0
    xc = x0
    ef_prev = None
    t_contact = None
    settled_since = None
    win = []
    for i in range(int(round(dur / T))):
        t = i * T
        x = xc
        ke = stiffness(sim["stiffness"], t)
        f = ke * (xe - x) if x < xe else 0.0
        f += noise * (2.0 * rnd.random() - 1.0)
        ef = fd - f
        def_ = 0.0 if ef_prev is None else (ef - ef_prev) / T
        ef_prev = ef
        eps = kh * (xh - x) - f
        dk = al * x * eps
        dx = -be * (eps / kh) * ((al / be) * x * xh + 1.0)
        kh = min(max(kh + T * dk, klo), khi)
        xh = min(max(xh + T * dx, xlo), xhi)
        if ctrl != "ac":
            xd = xh - fd / kh
        u = kp * ef + kd * def_ if ctrl == "saac" else ef
        dde = (u - b * de - k * e) / m
        de += T * dde
        e += T * de
        xc = xd - e
        if t_contact is None and f > contact_n:
            t_contact = t
        if t_contact is not None:
            if abs(ef) > band * fd:
                settled_since = None
            elif settled_since is None:
                settled_since = t
        if w0 - T / 2 <= t <= w1 + T / 2:
            win.append(ef)
    print(json.dumps({
        "t_contact_s": t_contact,
        "t_settle_s": None if settled_since is None or t_contact is None else settled_since - t_contact,
        "mse_n2": sum(v * v for v in win) / len(win),
        "mean_abs_error_n": sum(abs(v) for v in win) / len(win),
    }))


main()
