"""The Python results are the command line's for the same inputs.

Both front ends call the same library functions with the same settings, and the command
line writes every float so that it reads back exactly (shortest round-trip text), so the
comparisons are exact (`==`, NaN for NaN), not to a tolerance. Only wall-clock times differ.
"""

import math

import numpy as np
import pytest

import jeffcott

from conftest import num, read_csv, read_json


def same(a, b):
    """Exact equality of two float sequences, NaN equal to NaN."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    return a.shape == b.shape and bool(np.all((a == b) | (np.isnan(a) & np.isnan(b))))


def assert_columns_are_csv(columns, path):
    """The float columns (a dict) are the CSV file's, in its order, exactly."""
    header, rows = read_csv(path)
    assert list(columns) == header
    for j, name in enumerate(header):
        assert same(columns[name], [num(r[j]) for r in rows]), name


def assert_branch_is_csv(b, header, rows, float_columns=False):
    """The branch's columns are branch.csv's (`header`, `rows`): names, words, numbers
    exactly; with `float_columns`, every numeric column but `pt` is float64."""
    assert list(b.columns) == header
    for j, name in enumerate(header):
        col = b.columns[name]
        if col.dtype.kind in "US":
            assert list(col) == [r[j] for r in rows], name
        elif col.dtype == bool:
            assert list(col) == [r[j] == "true" for r in rows], name
        else:
            assert not float_columns or col.dtype == np.float64 or name == "pt"
            assert same(col, [num(r[j]) for r in rows]), name


def drop_wall(d):
    """A summary without its wall-clock times (the one thing that differs per run)."""
    if isinstance(d, dict):
        return {k: drop_wall(v) for k, v in d.items() if k != "wall_time_s"}
    return d


@pytest.mark.parametrize(
    "args, kw",
    [
        # Fig. 4's case (the issue's example), shortened: exact Coulomb friction.
        (
            ["--model", "full", "--friction", "coulomb", "--mu-o", "0.6", "--omega", "2",
             "--state", "1.001,0,0,0,-20,0", "--t-end", "20"],
            dict(model="full", friction="coulomb", mu_o=0.6, omega=2.0,
                 state=[1.001, 0, 0, 0, -20, 0], t_end=20.0),
        ),
        # The rigid model, cubic law, explicit output interval and tolerances.
        (
            ["--model", "rigid", "--friction", "cubic", "--mu-o", "0.3", "--omega", "0.66",
             "--t-end", "30", "--dt", "0.01", "--rtol", "1e-9", "--atol", "1e-11"],
            dict(model="rigid", friction="cubic", mu_o=0.3, omega=0.66, t_end=30.0,
                 dt=0.01, rtol=1e-9, atol=1e-11),
        ),
    ],
)
def test_simulate_is_the_command_line(cli, tmp_path, args, kw):
    out = tmp_path / "sim"
    cli("simulate", *args, "--out", out, "--no-plots")
    sim = jeffcott.simulate(**kw)
    assert_columns_are_csv(sim.columns, out / "trajectory.csv")
    summary = read_json(out / "summary.json")
    assert drop_wall(sim.summary) == drop_wall(summary)
    assert sim.motion == summary["motion"]
    assert sim.whirl_ratio == summary["whirl_ratio"]
    assert sim.contact_fraction == summary["contact_fraction"]
    assert sim.stick_fraction == summary["stick_fraction"]


def test_cycle_is_the_command_line(cli, tmp_path):
    out = tmp_path / "c"
    cli("cycle", "--omega", "0.66", "--mu-o", "0.054", "--out", out, "--no-plots")
    c = jeffcott.cycle(omega=0.66, mu_o=0.054)
    assert_columns_are_csv(c.columns, out / "cycle.csv")
    assert drop_wall(c.summary) == drop_wall(read_json(out / "cycle.json"))
    assert c.classification == "stick-slip"


def test_map_is_the_command_line(cli, tmp_path):
    out = tmp_path / "m"
    cli("map", "forward-whirl", "--omega", "0.5:4:15", "--mu-o", "0:1:11", "--out", out,
        "--no-plots")
    header, rows = read_csv(out / "map.csv")
    # The axes as the command line computed them (its A:B:N values), so the cells coincide.
    omega = sorted({float(r[0]) for r in rows})
    mu_o = sorted({float(r[1]) for r in rows})
    m = jeffcott.map("forward-whirl", omega=omega, mu_o=mu_o)
    assert m.region.shape == (len(mu_o), len(omega))
    at = {(float(r[0]), float(r[1])): r for r in rows}
    for jm, mu in enumerate(mu_o):
        for iw, w in enumerate(omega):
            r = at[(w, mu)]
            assert m.region[jm, iw] == r[2], (w, mu)
            for name, a in m.columns.items():
                v = num(r[header.index(name)])
                assert a[jm, iw] == v or (math.isnan(a[jm, iw]) and math.isnan(v)), (name, w, mu)
    summary = read_json(out / "map.json")
    assert m.counts == summary["counts"]
    # The boundary curves of curves.csv, curve by curve.
    ch, crows = read_csv(out / "curves.csv")
    for name in {r[0] for r in crows}:
        pts = [(float(r[1]), float(r[2])) for r in crows if r[0] == name]
        mine = [tuple(p) for k, a in m.curves.items() if k.split("#")[0] == name for p in a]
        assert mine == pts, name


def test_equilibria_and_curve_are_the_command_line(cli, tmp_path):
    out = tmp_path / "e"
    cli("continue", "equilibria", "--zeta-t", "0.01", "--mu-o", "0.1", "--param", "omega",
        "--range", "1:4.8", "--out", out, "--no-plots")
    header, rows = read_csv(out / "branch.csv")
    b = jeffcott.continue_equilibria(zeta_t=0.01, mu_o=0.1, param="omega", range=(1, 4.8))
    assert_branch_is_csv(b, header, rows)
    labels = [s["type"] for s in read_json(out / "branch.json")["special_points"]]
    assert [s["label"] for s in b.specials] == labels

    out = tmp_path / "h"
    cli("continue", "hopf-curve", "--zeta-t", "0.01", "--from", "2.0653,0.1", "--omega",
        "0.5:4.8", "--mu-o", "0:1", "--out", out, "--no-plots")
    c = jeffcott.hopf_curve(zeta_t=0.01, from_=(2.0653, 0.1), omega=(0.5, 4.8), mu_o=(0, 1))
    assert_curve_is_cli(c, out)
    assert c.closed == read_json(out / "curve.json")["closed"]


def assert_curve_is_cli(c, out):
    """The curve `c` has the points and labels of the command line's curve.csv in `out`."""
    header, rows = read_csv(out / "curve.csv")
    assert same(c.omega, [float(r[1]) for r in rows])
    assert same(c.mu_o, [float(r[2]) for r in rows])
    assert list(c.type) == [r[3] for r in rows]


def test_lpc_curve_and_its_codim_2_points_are_the_command_line(cli, tmp_path):
    # The fold-of-cycles curve of Fig. 6(b): its fold-flip (LPPD) and its end at the
    # generalised Hopf point (GH), as rows of curve.csv and entries of special_points.
    out = tmp_path / "lpc"
    cli("continue", "lpc-curve", "--zeta-t", "0.01", "--from", "3.82,0.216", "--omega",
        "0.5:4.8", "--mu-o", "0:1", "--out", out, "--no-plots")
    c = jeffcott.lpc_curve(zeta_t=0.01, from_=(3.82, 0.216), omega=(0.5, 4.8), mu_o=(0, 1))
    assert_curve_is_cli(c, out)
    assert "LPPD" in list(c.type) and "GH" in list(c.type)
    want = [s["label"] for s in read_json(out / "curve.json")["special_points"]]
    assert [s["label"] for s in c.specials] == want
    lppd = next(s for s in c.specials if s["label"] == "LPPD")
    assert any(abs(complex(*m) + 1) < 1e-6 for m in lppd["multipliers"])


@pytest.mark.parametrize(
    "args, kw",
    [
        (["simulate", "--mu-m", "0.3"], dict(mu_m=0.3)),
        (["simulate", "--zeta-b", "-1"], dict(zeta_b=-1.0)),
        (["simulate", "--t-end", "0"], dict(t_end=0.0)),
        (["simulate", "--state", "1,2"], dict(state=[1.0, 2.0])),
        (["simulate", "--friction-mode", "exact", "--delta-f", "1e6"],
         dict(friction_mode="exact", delta_f=1e6)),
        (["cycle", "--method", "rodas"], dict(method="rodas")),
        (["cycle", "--stick-tol", "0"], dict(stick_tol=0.0)),
    ],
)
def test_bad_input_is_a_value_error_with_the_command_lines_message(cli, tmp_path, args, kw):
    r = cli(*args, "--out", tmp_path / "x", check=False)
    assert r.returncode == 2
    with pytest.raises(ValueError) as e:
        getattr(jeffcott, args[0])(**kw)
    assert str(e.value) and str(e.value) in r.stderr


def test_bifurcation_is_the_command_lines_diagram(cli, tmp_path):
    # Fig. 7(b)'s sweep on 16 values. The command line runs the library's sweep value by
    # value with its own checkpoint, carrying each attractor to the next value through the
    # model's coordinates (frame -> model -> frame), the Python call runs the library's
    # whole sweep, which carries the frame state itself: the same diagram, every value,
    # period, event and steady kind equal, the section values equal up to that round trip.
    out = tmp_path / "b"
    cli("bifurcation", "--zeta-t", "0.01", "--mu-o", "0.1", "--param", "omega", "--range",
        "1.5:3:16", "--direction", "up", "--out", out, "--no-plots")
    header, rows = read_csv(out / "bifurcation.csv")
    b = jeffcott.bifurcation(zeta_t=0.01, mu_o=0.1, param="omega", range="1.5:3:16",
                             direction="up")
    col = {n: [r[j] for r in rows] for j, n in enumerate(header)}
    assert same(b.omega, [float(v) for v in col["omega"]])
    assert list(b.event) == col["event"] and list(b.steady) == col["steady"]
    assert same(b.period, [float(v) for v in col["period"]])
    # 1e-12: the round trip perturbs each start by a few ulps of O(1) states, and both
    # sweeps converge each steady state by Newton (equilibria, shooting) to far below the
    # section's scale; measured 5.6e-17 on this sweep.
    np.testing.assert_allclose(b.section, [num(v) for v in col["section"]], rtol=0, atol=1e-12)
    assert [t["kind"] for t in b.transitions] == ["hopf", "period-doubling", "lift-off"]


def test_bifurcation_both_ways_is_the_command_lines_diagram(cli, tmp_path):
    # --direction both: up, then down from the way up's last attractor; the library's
    # resumable sweep behind both front ends, so every column is equal, sections exactly.
    out = tmp_path / "b2"
    cli("bifurcation", "--zeta-t", "0.01", "--mu-o", "0.1", "--param", "omega", "--range",
        "1.8:2.3:6", "--direction", "both", "--out", out, "--no-plots")
    header, rows = read_csv(out / "bifurcation.csv")
    b = jeffcott.bifurcation(zeta_t=0.01, mu_o=0.1, param="omega", range="1.8:2.3:6",
                             direction="both")
    col = {n: [r[j] for r in rows] for j, n in enumerate(header)}
    assert "direction" in header and set(col["direction"]) == {"up", "down"}
    assert list(b.direction) == col["direction"]
    assert same(b.omega, [float(v) for v in col["omega"]])
    assert list(b.event) == col["event"] and list(b.steady) == col["steady"]
    assert same(b.section, [num(v) for v in col["section"]])
    js = read_json(out / "bifurcation.json")
    assert [(t["direction"], t["kind"]) for t in b.transitions] == [
        (t["direction"], t["kind"]) for t in js["transitions"]]
    with pytest.raises(ValueError, match="one of up, down, both"):
        jeffcott.bifurcation(range="1.8:2.3:6", direction="sideways")
