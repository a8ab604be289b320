#!/usr/bin/env python3
"""Independent check of `tuner-host`'s margins (tuner-host/src/margins/) with python-control.

Writes tuner-host/tests/fixtures/margins.csv, which the Rust test
`cargo test -p tuner-host --test suite margins_fixtures` compares against (GM and Ms within
1 %, PM within 0.5 deg, delay margin within 2 %). CI does not run this script: the fixtures
are committed.

    pip install control==0.10.2 numpy==2.4.6 scipy==1.17.1
    python3 scripts/margins_check.py

Built independently of the Rust code: the plant's zero-order-hold discretisation with a
fractional input delay is the textbook one (Franklin, Powell & Workman, "Digital Control of
Dynamic Systems", sec. 4.3.4), from matrix exponentials of the continuous state space;
the controller is pid-nostd's recurrence written as a z-domain transfer function; the
margins are python-control's `stability_margins` (all crossings), the stability is the
closed loop's poles, Ms/Mt/bandwidth a dense frequency sweep.
"""

import csv
import math
import os

import control
import numpy as np
from scipy.linalg import expm

T = 0.02
HERE = os.path.dirname(os.path.abspath(__file__))
OUT = os.path.join(HERE, "..", "tuner-host", "tests", "fixtures", "margins.csv")

# name, plant kind, gain, tau1, tau2 (sopdt), dead time s (morse: extra delay samples),
# form, kp, ki, kd, derivative filter s
CASES = [
    ("fopdt-whole-pi", "fopdt", 1.0, 0.25, 0.0, 0.04, "effort", 2.0, 8.0, 0.0, 0.0),
    ("fopdt-fraction-pid", "fopdt", 1.0, 0.25, 0.0, 0.05, "effort", 2.5, 9.0, 0.05, 0.04),
    ("fopdt-long-pi", "fopdt", 2.0, 0.5, 0.0, 0.2, "effort", 0.5, 1.5, 0.0, 0.0),
    ("fopdt-fraction-velocity", "fopdt", 1.0, 0.25, 0.0, 0.033, "velocity", 0.3, 0.05, 0.01, 0.04),
    ("sopdt-whole-pid", "sopdt", 1.0, 0.25, 0.1, 0.04, "effort", 1.5, 5.0, 0.05, 0.0),
    ("sopdt-fraction-velocity-pi", "sopdt", 1.5, 0.3, 0.05, 0.07, "velocity", 0.1, 0.02, 0.0, 0.0),
    ("sopdt-fraction-pd-filtered", "sopdt", 0.8, 0.4, 0.2, 0.09, "effort", 3.0, 0.0, 0.2, 0.04),
    ("morse-default-pi", "morse", 0.0, 0.02, 0.0, 3, "effort", 0.1, 0.01, 0.0, 0.0),
    ("fopdt-unstable-p", "fopdt", 1.0, 0.25, 0.0, 0.1, "effort", 8.0, 0.0, 0.0, 0.0),
]


def zoh_fractional(a, b, c, dead_time):
    """x_{k+1} = Phi x_k + G0 u_{k-d} + G1 u_{k-d-1}: the plant as a discrete tf."""
    samples = dead_time / T
    d = int(round(samples))
    if abs(samples - d) > 1e-4:
        d = int(math.floor(samples))
    f = samples - d if abs(samples - round(samples)) > 1e-4 else 0.0
    n = a.shape[0]

    def phi_gamma(h):
        m = np.zeros((n + 1, n + 1))
        m[:n, :n] = a * h
        m[:n, n:] = b * h
        e = expm(m)
        return e[:n, :n], e[:n, n:]

    phi, _ = phi_gamma(T)
    phi_late, g0 = phi_gamma((1.0 - f) * T)
    _, g_early = phi_gamma(f * T)
    g1 = phi_late @ g_early
    z = control.tf([1, 0], [1], T)
    p0 = control.ss2tf(control.ss(phi, g0, c, 0, T))
    p1 = control.ss2tf(control.ss(phi, g1, c, 0, T))
    return control.minreal((p0 + p1 / z) / z**d, verbose=False)


def plant(kind, gain, tau1, tau2, dead):
    if kind == "fopdt":
        a, b, c = np.array([[-1 / tau1]]), np.array([[gain / tau1]]), np.array([[1.0]])
        return zoh_fractional(a, b, c, dead)
    if kind == "sopdt":
        a = np.array([[-1 / tau1, 0.0], [1 / tau2, -1 / tau2]])
        b = np.array([[gain / tau1], [0.0]])
        c = np.array([[0.0, 1.0]])
        return zoh_fractional(a, b, c, dead)
    # morse-like: c_k = c_{k-1} + u_k, target c_{k-d}, v_{k+1} = v_k + alpha (target - v_k)
    alpha = 1 - math.exp(-T / tau1)
    z = control.tf([1, 0], [1], T)
    return alpha / (z - (1 - alpha)) * z / (z - 1) / z ** int(dead)


def controller(kp, ki, kd, tf, form):
    z = control.tf([1, 0], [1], T)
    c = control.tf([kp], [1], T)
    if ki:
        c = c + ki * T / (z - 1)
    if kd:
        c = c + kd / (tf + T) * (z - 1) / (z - tf / (tf + T))
    if form == "velocity":
        c = c * z / (z - 1)
    return c


def figures(loop):
    stable = bool(np.all(np.abs(control.poles(control.feedback(loop, 1))) < 1))
    gm, pm, _sm, wpc, wgc, _wms = control.stability_margins(loop, returnall=True)
    w = np.concatenate([np.geomspace(1e-4, 1, 20000), np.linspace(1, math.pi / T, 200000)])
    resp = loop(np.exp(1j * w * T))
    s, t = np.abs(1 / (1 + resp)), np.abs(resp / (1 + resp))
    gms = [(g, x) for g, x in zip(np.atleast_1d(gm), np.atleast_1d(wpc))
           if np.isfinite(g) and (g > 1 or not stable)]
    g, gw = min(gms) if gms else (math.inf, math.inf)
    pms = [(p, x) for p, x in zip(np.atleast_1d(pm), np.atleast_1d(wgc)) if np.isfinite(p)]
    p, pw = min(pms) if pms else (math.inf, math.inf)
    dm = min((max(q, 0.0) * math.pi / 180 / x for q, x in pms), default=math.inf)
    t0 = abs(loop.dcgain()) / abs(1 + loop.dcgain()) if np.isfinite(loop.dcgain()) else 1.0
    below = np.nonzero(t < t0 / math.sqrt(2))[0]
    bw = w[below[0]] if below.size else math.inf
    if not stable:
        return dict(stable=0, gm_db=20 * math.log10(g), gm_rad_s=gw, pm_deg=p,
                    crossover_rad_s=pw, ms=math.inf, mt=math.inf, delay_margin_s=0.0,
                    bandwidth_rad_s=bw)
    return dict(stable=1, gm_db=20 * math.log10(g), gm_rad_s=gw, pm_deg=p,
                crossover_rad_s=pw, ms=s.max(), mt=t.max(), delay_margin_s=dm,
                bandwidth_rad_s=bw)


def main():
    rows = []
    for name, kind, gain, tau1, tau2, dead, form, kp, ki, kd, tf in CASES:
        loop = controller(kp, ki, kd, tf, form) * plant(kind, gain, tau1, tau2, dead)
        row = dict(case=name, plant=kind, gain=gain, tau1_s=tau1, tau2_s=tau2,
                   dead_time=dead, form=form, kp=kp, ki=ki, kd=kd, filter_s=tf)
        row.update(figures(loop))
        rows.append(row)
        print(row)
    with open(OUT, "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        writer.writeheader()
        for r in rows:
            writer.writerow({k: (f"{v:.9g}" if isinstance(v, float) else v) for k, v in r.items()})


if __name__ == "__main__":
    main()
