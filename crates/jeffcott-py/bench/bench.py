"""Python call vs the Rust library call it wraps, timed the same way (wall clock around
the call, best and median of REPS, the two sides alternating ROUNDS times so that a busy
machine slows both alike). Workloads (see rust/src/main.rs): W1 exact (`simulate()` with
the defaults: full model, Coulomb mu_o = 0.6, Omega = 2, exact friction, tau to 200), the
forward-whirl map and the forward-whirl-torsion map (no limit-cycle decision) on 100 x 100
cells. The Python time includes building the result (numpy arrays, the summary dict; a
map's columns beside `region` are built on first access, which is timed apart as
`map-fw-columns`: the call and `m.columns`). The last column is the Python call's time
less the library call's own time measured inside it (`wall_time_s`), per call: what the
binding adds, apart from the machine's noise between calls (for a map it also holds the
hand-over of the result from rayon's pool, which the Rust call has too). For a map the
calling thread only parses, waits and converts (the cells are computed by rayon's pool), so
its CPU time (`time.thread_time`) is the binding's own work without the waiting; for W1 it
is the whole run (the simulation runs on the calling thread, the GIL released).

    python crates/jeffcott-py/bench/bench.py [REPS] [ROUNDS]

Needs the package installed (pip install ./crates/jeffcott-py) and cargo.
"""

import os
import pathlib
import statistics
import subprocess
import sys
import time

import numpy as np

import jeffcott

HERE = pathlib.Path(__file__).resolve().parent


def rust_times(exe, what, reps):
    what = {"map-fw-columns": "map-fw"}.get(what, what)
    out = subprocess.run([str(exe), what, str(reps)], capture_output=True, text=True, check=True)
    return [float(v) for v in out.stdout.split()]


def with_columns(m):
    m.columns  # noqa: B018 - builds every column
    return m


def py_times(what, reps):
    w, m = np.linspace(0.5, 4, 100), np.linspace(0, 1, 100)
    call = {
        "w1": lambda: jeffcott.simulate(),
        "map-fw": lambda: jeffcott.map("forward-whirl", omega=w, mu_o=m),
        "map-fw-columns": lambda: with_columns(jeffcott.map("forward-whirl", omega=w, mu_o=m)),
        "map-fwt": lambda: jeffcott.map("forward-whirl-torsion", omega=w, mu_o=m,
                                        no_limit_cycles=True),
    }[what]
    ts, over, cpu = [], [], []
    for _ in range(reps):
        c0 = time.thread_time()
        t0 = time.perf_counter()
        r = call()
        ts.append(time.perf_counter() - t0)
        cpu.append(time.thread_time() - c0)
        # The library call's own time, measured inside the Python call around it.
        inner = r.wall_time_s if hasattr(r, "wall_time_s") else r.summary["solver"]["wall_time_s"]
        over.append(ts[-1] - inner)
    return ts, over, cpu


def main():
    reps = int(sys.argv[1]) if len(sys.argv) > 1 else 5
    rounds = int(sys.argv[2]) if len(sys.argv) > 2 else 3
    target = os.environ.get("CARGO_TARGET_DIR", str(HERE / "rust" / "target"))
    subprocess.run(["cargo", "build", "--release", "--quiet", "--manifest-path",
                    str(HERE / "rust" / "Cargo.toml")], check=True,
                   env={**os.environ, "CARGO_TARGET_DIR": target})
    exe = pathlib.Path(target) / "release" / "jeffcott-py-bench"
    print(f"| workload | Rust best / median (s) | Python best / median (s) | "
          "Python / Rust (median) | Python / Rust (best) | Python call - library call "
          "inside it, median (ms) | calling thread's CPU time, median (ms) |")
    print("|---|---|---|---|---|---|---|")
    for what, label in [("w1", "W1 exact (simulate, defaults)"),
                        ("map-fw", "forward-whirl map 100 x 100"),
                        ("map-fw-columns", "forward-whirl map 100 x 100, and its columns"),
                        ("map-fwt", "forward-whirl-torsion map 100 x 100, no limit cycles")]:
        r, p, o, c = [], [], [], []
        for _ in range(rounds):
            r += rust_times(exe, what, reps)
            t, over, cpu = py_times(what, reps)
            p += t
            o += over
            c += cpu
        print(f"| {label} | {min(r):.4f} / {statistics.median(r):.4f} | "
              f"{min(p):.4f} / {statistics.median(p):.4f} | "
              f"{statistics.median(p) / statistics.median(r):.3f} | {min(p) / min(r):.3f} | "
              f"{1e3 * statistics.median(o):.2f} | {1e3 * statistics.median(c):.2f} |")


if __name__ == "__main__":
    main()
