#!/usr/bin/env python3
"""W1 regularised: scipy's LSODA against `jeffcott simulate --method bdf`, side by side.

    python3 crates/jeffcott/benches/lsoda_compare.py [--jeffcott PATH] [--spans 20,200]
        [--repeats 5]

Re-executes itself in a venv with numpy and scipy (created under $LSODA_VENV, default
/tmp/jeffcott-lsoda-venv, on first use). Workload W1 (README "Benchmarks"): full model,
Coulomb, delta_f 1e8, mu_o 0.6, Omega 2, state (1.001, 0, 0, 0, -20, 0), rtol 1e-8,
atol 1e-10. The right-hand side below is Eqs. (13)-(16), (17), (20) as in
crates/jeffcott/src/model/full.rs, written for numpy (scalar math, an ndarray out, the
Jacobian left to LSODA's differences, as a user would). For each span it times

- LSODA: the `solve_ivp` call alone (interpreter start-up and imports not counted);
- jeffcott: the whole process `jeffcott simulate ... --method bdf` (start-up, the
  integration with its events and 0.005-spaced output, writing trajectory.csv and
  summary.json; `--no-plots`), run `--repeats` times right after LSODA, the median taken
  (a short process's time on a shared machine scatters by tens of percent from run to
  run),

beside the wall times the CPU times (LSODA: `time.process_time` around the call;
jeffcott: the child's user + system time from `os.wait4`), which a loaded machine does
not inflate the way it does a short process's wall time, and prints both end states'
max-norm distance from a tight reference,
`jeffcott simulate --method bdf --rtol 1e-11 --atol 1e-13` (it agrees with Radau5 at
rtol 1e-11 to 1e-6 on tau in [0, 2], crates/jeffcott/tests/ode_bdf.rs; at rtol 1e-12 the
BDF stops with a step-size underflow at tau = 32: the stiff friction direction amplifies the
rounding of v_rel = 20 - 20 beyond that tolerance).
"""
import argparse
import json
import math
import os
import subprocess
import sys
import tempfile
import time

VENV = os.environ.get("LSODA_VENV", "/tmp/jeffcott-lsoda-venv")


def ensure_venv():
    try:
        import numpy  # noqa: F401
        import scipy  # noqa: F401
        return
    except ImportError:
        pass
    py = os.path.join(VENV, "bin", "python")
    if os.path.realpath(sys.prefix) == os.path.realpath(VENV):
        sys.exit("numpy/scipy missing in " + VENV)
    if not os.path.exists(py):
        subprocess.check_call([sys.executable, "-m", "venv", VENV])
        subprocess.check_call([py, "-m", "pip", "install", "-q", "numpy", "scipy"])
    os.execv(py, [py] + sys.argv)


# W1's groups (Params::default with mu_o 0.6, Omega 2, regularised delta_f 1e8).
ZETA_B, ZETA_T, R = 0.1, 0.01, math.sqrt(10.0)
M_B, M_T, M_F, R_OVER_DELTA, KAPPA = 0.5, 0.01, 0.2, 10.0, 1e4
OMEGA, MU_O, DELTA_F, V_SCALE = 2.0, 0.6, 1e8, 0.01
Y0 = [1.001, 0.0, 0.0, 0.0, -20.0, 0.0]
RTOL, ATOL = 1e-8, 1e-10


def rhs(t, y):
    import numpy as np

    x, yy, th, dx, dyy, dth = y
    beta = OMEGA * t + th
    sb, cb = math.sin(beta), math.cos(beta)
    bd = OMEGA + dth
    rho = math.hypot(x, yy)
    if rho > 1.0:
        v_rel = (OMEGA + dth) * R_OVER_DELTA + (x * dyy - yy * dx) / rho
        mu = MU_O * (2.0 / math.pi) * math.atan(DELTA_F * V_SCALE * v_rel)
        f_n = KAPPA * (rho - 1.0)
        f_t = mu * f_n
        fx, fy = (f_t * yy - f_n * x) / rho, (-f_t * x - f_n * yy) / rho
    else:
        mu, f_n, fx, fy = 0.0, 0.0, 0.0, 0.0
    a = -2.0 * ZETA_B * dx - x + M_B * bd * bd * cb + fx
    b = -2.0 * ZETA_B * dyy - yy + M_B * bd * bd * sb + fy
    c = -2.0 * ZETA_T * dth - R * R * th - M_F * mu * f_n
    thdd = (c + M_T * (a * sb - b * cb)) / (1.0 - M_B * M_T)
    return np.array([dx, dyy, dth, a + M_B * sb * thdd, b - M_B * cb * thdd, thdd])


def lsoda(t_end):
    from scipy.integrate import solve_ivp

    t0, c0 = time.perf_counter(), time.process_time()
    sol = solve_ivp(rhs, (0.0, t_end), Y0, method="LSODA", rtol=RTOL, atol=ATOL)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    if not sol.success:
        sys.exit(f"LSODA failed on [0, {t_end}]: {sol.message}")
    return wall, cpu, list(sol.y[:, -1]), sol.nfev, sol.njev


def jeffcott(exe, t_end, rtol, atol):
    with tempfile.TemporaryDirectory() as d:
        cmd = [exe, "simulate", "--omega", str(OMEGA), "--mu-o", str(MU_O), "--delta-f",
               "1e8", "--method", "bdf", "--t-end", str(t_end), "--rtol", str(rtol),
               "--atol", str(atol), "--out", d, "--force", "--no-plots"]
        t0 = time.perf_counter()
        proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        _, status, ru = os.wait4(proc.pid, 0)
        wall = time.perf_counter() - t0
        proc.returncode = os.waitstatus_to_exitcode(status)
        if proc.returncode != 0:
            sys.exit(f"{' '.join(cmd)} failed with status {proc.returncode}")
        cpu = ru.ru_utime + ru.ru_stime
        with open(os.path.join(d, "summary.json")) as f:
            solver = json.load(f)["solver"]
        with open(os.path.join(d, "trajectory.csv")) as f:
            last = f.read().strip().splitlines()[-1].split(",")
    if abs(float(last[0]) - t_end) > 1e-9:
        sys.exit(f"trajectory ends at {last[0]}, not {t_end}")
    return wall, cpu, [float(v) for v in last[1:7]], solver


def dist(a, b):
    return max(abs(u - v) for u, v in zip(a, b))


def main():
    ensure_venv()
    ap = argparse.ArgumentParser()
    root = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "..")
    target = os.environ.get("CARGO_TARGET_DIR", os.path.join(root, "target"))
    ap.add_argument("--jeffcott", default=os.path.join(target, "release", "jeffcott"))
    ap.add_argument("--spans", default="20,200")
    ap.add_argument("--repeats", type=int, default=5)
    a = ap.parse_args()
    import scipy

    print(f"scipy {scipy.__version__}, python {sys.version.split()[0]}, "
          f"{time.strftime('%Y-%m-%d', time.gmtime())}; W1 regularised, rtol {RTOL:g}, "
          f"atol {ATOL:g}")
    print("| tau | LSODA wall | LSODA CPU | LSODA rhs evals | jeffcott bdf wall (process) | "
          "CPU | steps | rhs evals | speed-up wall | speed-up CPU | LSODA error | bdf error |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for span in [float(s) for s in a.spans.split(",")]:
        _, _, y_ref, _ = jeffcott(a.jeffcott, span, 1e-11, 1e-13)
        w_l, c_l, y_l, nfev, njev = lsoda(span)
        runs = [jeffcott(a.jeffcott, span, RTOL, ATOL) for _ in range(max(a.repeats, 1))]
        med = lambda v: sorted(v)[len(v) // 2]
        w_j, c_j = med([r[0] for r in runs]), med([r[1] for r in runs])
        _, _, y_j, st = runs[0]
        print(f"| 0..{span:g} | {w_l:.2f} s | {c_l:.2f} s | {nfev} ({njev} Jacobians) | "
              f"{w_j * 1e3:.0f} ms | {c_j * 1e3:.0f} ms | {st['steps']} | {st['rhs_evals']} | "
              f"{w_l / w_j:.0f}x | {c_l / max(c_j, 1e-3):.0f}x | "
              f"{dist(y_l, y_ref):.1e} | {dist(y_j, y_ref):.1e} |", flush=True)


if __name__ == "__main__":
    main()
