"""The rest of the command line's options and subcommands, from Python: the map's
limit-cycle options, config files, continue cycles from a branch, the backward whirl
continued and its curves. Each is compared with the command line's files for the same
inputs; both front ends call the same library functions with the same settings and the
command line writes every float in shortest round-trip form, so the comparisons are exact
(NaN equal to NaN), not to a tolerance."""

import math

import numpy as np
import pytest

import jeffcott

from conftest import num, read_csv, read_json
from test_against_cli import assert_branch_is_csv, assert_columns_are_csv, same


def axes_of(rows):
    """The map's axes as the command line computed them (so the cells coincide)."""
    return sorted({float(r[0]) for r in rows}), sorted({float(r[1]) for r in rows})


def assert_map_is_csv(m, out):
    """Every cell of the Map `m` equals map.csv's row in `out`: region, numbers, words."""
    header, rows = read_csv(out / "map.csv")
    omega, mu_o = axes_of(rows)
    assert list(m.omega) == omega and list(m.mu_o) == mu_o
    at = {(float(r[0]), float(r[1])): r for r in rows}
    text = m.text_columns
    err = m.error
    for jm, mu in enumerate(mu_o):
        for iw, w in enumerate(omega):
            r = at[(w, mu)]
            assert m.region[jm, iw] == r[2], (w, mu)
            assert err[jm, iw] == r[header.index("error")], (w, mu)
            for name, a in m.columns.items():
                v = num(r[header.index(name)])
                assert a[jm, iw] == v or (math.isnan(a[jm, iw]) and math.isnan(v)), (name, w, mu)
            for name, a in text.items():
                assert a[jm, iw] == r[header.index(name)], (name, w, mu)
    # Every column of map.csv is in one of them.
    covered = {"omega", "mu_o", "region", "error"} | set(m.columns) | set(text)
    assert covered == set(header)
    assert m.counts == read_json(out / "map.json")["counts"]


# A row of Fig. 6(b) between the supercritical Hopf point (2.0653) and lift-off, where the
# limit-cycle decision runs (the command line's own --lc-method test row).
ROW = ["--zeta-t", "0.01", "--omega", "2:2.2:5", "--mu-o", "0.1:0.1:1"]


@pytest.mark.parametrize(
    "args, kw",
    [
        (["--lc-method", "continuation"], dict(lc_method="continuation")),
        (["--lc-method", "simulate", "--lc-perturbation", "1e-3", "--lc-rtol", "1e-8",
          "--lc-t-max", "5000", "--lc-growth-lengths", "30", "--max-steps", "500000"],
         dict(lc_method="simulate", lc_perturbation=1e-3, lc_rtol=1e-8, lc_t_max=5000.0,
              lc_growth_lengths=30.0, max_steps=500000)),
        (["--no-limit-cycles", "--no-compliant"], dict(no_limit_cycles=True, no_compliant=True)),
        (["--lc-method", "simulate", "--lc-literal-start"],
         dict(lc_method="simulate", lc_literal_start=True)),
    ],
)
def test_torsion_map_options_are_the_command_lines(cli, tmp_path, args, kw):
    out = tmp_path / "m"
    cli("map", "forward-whirl-torsion", *ROW, *args, "--out", out, "--no-plots")
    _, rows = read_csv(out / "map.csv")
    omega, mu_o = axes_of(rows)
    m = jeffcott.map("forward-whirl-torsion", omega=omega, mu_o=mu_o, zeta_t=0.01, **kw)
    assert_map_is_csv(m, out)
    if not kw.get("no_limit_cycles"):
        # The decision ran: the row is past the Hopf point, so some cell has a status.
        assert set(m.text_columns["lc_status"].flat) - {""}


def test_cubic_map_mu_m_rule_and_config_are_the_command_lines(cli, tmp_path):
    # mu_m given (--mu-m or the config file): the same in every cell; otherwise mu_o/1.5.
    cfg = tmp_path / "cubic.toml"
    cfg.write_text('friction = "cubic"\nmu_m = 0.05\nzeta_t = 0.01\n')
    grid = ["--omega", "0.5:4:9", "--mu-o", "0.05:1:6"]
    fixed, ratio, viacfg = tmp_path / "fixed", tmp_path / "ratio", tmp_path / "cfg"
    cli("map", "forward-whirl", *grid, "--friction", "cubic", "--mu-m", "0.05",
        "--zeta-t", "0.01", "--out", fixed, "--no-plots")
    cli("map", "forward-whirl", *grid, "--friction", "cubic", "--zeta-t", "0.01",
        "--out", ratio, "--no-plots")
    cli("map", "forward-whirl", *grid, "--config", cfg, "--out", viacfg, "--no-plots")
    _, rows = read_csv(fixed / "map.csv")
    omega, mu_o = axes_of(rows)
    a = jeffcott.map("forward-whirl", omega=omega, mu_o=mu_o, friction="cubic", mu_m=0.05,
                     zeta_t=0.01)
    b = jeffcott.map("forward-whirl", omega=omega, mu_o=mu_o, friction="cubic", zeta_t=0.01)
    c = jeffcott.map("forward-whirl", omega=omega, mu_o=mu_o, config=cfg)
    assert_map_is_csv(a, fixed)
    assert_map_is_csv(b, ratio)
    assert_map_is_csv(c, viacfg)
    # The two rules differ (else this test could not tell them apart).
    assert not same(a.columns["mu"], b.columns["mu"])
    # Keywords override the config file, as options do on the command line.
    d = jeffcott.map("forward-whirl", omega=omega, mu_o=mu_o, config=cfg, mu_m=0.05)
    assert same(d.columns["mu"], a.columns["mu"])


def test_config_is_the_keywords_for_simulate_and_the_command_line(cli, tmp_path):
    cfg = tmp_path / "sim.toml"
    cfg.write_text('model = "rigid"\nomega = 0.66\nmu_o = 0.054\nt_end = 20.0\n')
    out = tmp_path / "s"
    cli("simulate", "--config", cfg, "--out", out, "--no-plots")
    header, rows = read_csv(out / "trajectory.csv")
    a = jeffcott.simulate(config=cfg)
    b = jeffcott.simulate(model="rigid", omega=0.66, mu_o=0.054, t_end=20.0)
    for j, name in enumerate(header):
        assert same(a.columns[name], [num(r[j]) for r in rows]), name
        assert same(a.columns[name], b.columns[name]), name


def test_config_errors(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("zeta_tt = 0.01\n")
    with pytest.raises(ValueError, match="unknown field `zeta_tt`"):
        jeffcott.simulate(config=bad)
    grid = tmp_path / "grid.toml"
    grid.write_text("omega = 2.0\n")
    with pytest.raises(ValueError, match="'omega' is a grid axis in a map"):
        jeffcott.map("forward-whirl", omega=[1.0], mu_o=[0.1], config=grid)
    with pytest.raises(ValueError, match="cannot read config file"):
        jeffcott.cycle(config=tmp_path / "missing.toml")


@pytest.mark.parametrize(
    "args, kw",
    [
        (["--lc-perturbation", "1"], dict(lc_perturbation=1.0)),
        (["--lc-rtol", "0.01"], dict(lc_rtol=0.01)),
        (["--lc-t-max", "10"], dict(lc_t_max=10.0)),
        (["--lc-growth-lengths", "-1"], dict(lc_growth_lengths=-1.0)),
        (["--mass-ratio", "1.5"], dict(mass_ratio=1.5)),
    ],
)
def test_bad_map_options_are_value_errors_with_the_command_lines_message(cli, tmp_path, args, kw):
    r = cli("map", "forward-whirl-torsion", "--omega", "2:2.2:3", "--mu-o", "0.1:0.2:2",
            *args, "--out", tmp_path / "x", check=False)
    assert r.returncode == 2
    with pytest.raises(ValueError) as e:
        jeffcott.map("forward-whirl-torsion", omega=[2.0, 2.1, 2.2], mu_o=[0.1, 0.2], **kw)
    assert str(e.value) and str(e.value) in r.stderr


def test_bad_lc_method_names_the_choices():
    with pytest.raises(ValueError, match="'--lc-method': one of continuation, simulate"):
        jeffcott.map("forward-whirl-torsion", omega=[2.0], mu_o=[0.1], lc_method="transient")


def test_map_region_and_words_are_2d_str_arrays():
    m = jeffcott.map("forward-whirl-torsion", omega=np.linspace(0.5, 4, 6),
                     mu_o=[0.05, 0.5, 1.0], zeta_t=0.01, no_limit_cycles=True)
    for a in [m.region, m.error, *m.text_columns.values()]:
        assert isinstance(a, np.ndarray) and a.dtype.kind == "U" and a.shape == (3, 6)
    assert set(m.region.flat) <= set(m.counts)
    assert sum(m.counts.values()) == 18
    assert all(v == "" for v in m.error.flat)


def test_a_map_pickles_with_its_columns():
    import pickle

    m = jeffcott.map("forward-whirl", omega=np.linspace(0.5, 4, 5), mu_o=[0.1, 0.5])
    m2 = pickle.loads(pickle.dumps(m))
    assert np.array_equal(m2.region, m.region)
    assert m2.columns.keys() == m.columns.keys()
    for k, a in m.columns.items():
        assert same(m2.columns[k], a), k


def test_cycles_from_a_branch_at_pd_are_the_command_lines(cli, tmp_path):
    d, d2 = tmp_path / "d", tmp_path / "d2"
    cli("continue", "cycles", "--zeta-t", "0.01", "--mu-o", "0.1", "--param", "omega",
        "--from-hopf", "2.0653", "--range", "2.0653:3", "--out", d, "--no-plots")
    cli("continue", "cycles", "--from-branch", d, "--at", "PD", "--range", "2.2:3",
        "--out", d2, "--no-plots")
    header, rows = read_csv(d2 / "branch.csv")
    first = jeffcott.continue_cycles(zeta_t=0.01, mu_o=0.1, param="omega", from_hopf=2.0653,
                                     range=(2.0653, 3))
    assert "PD" in [s["type"] for s in first.branch_json["special_points"]]
    # From the directory the command line wrote, and from the object returned above.
    for src in (d, first):
        b = jeffcott.continue_cycles(from_branch=src, at="PD", range=(2.2, 3))
        assert_branch_is_csv(b, header, rows)
    again = jeffcott.continue_cycles(from_branch=first, at="PD:1", range=(2.2, 3))
    assert same(again.period, b.period)
    with pytest.raises(ValueError, match="has 1 PD point|has [0-9]+ PD points"):
        jeffcott.continue_cycles(from_branch=first, at="PD:99", range=(2.2, 3))
    with pytest.raises(ValueError, match="--from-branch needs --at"):
        jeffcott.continue_cycles(from_branch=first, range=(2.2, 3))
    with pytest.raises(ValueError, match="invalid --at XX"):
        jeffcott.continue_cycles(from_branch=first, at="XX", range=(2.2, 3))
    with pytest.raises(ValueError, match="not both"):
        jeffcott.continue_cycles(from_branch=first, from_hopf=2.0, at="PD", range=(2.2, 3))
    with pytest.raises(ValueError, match="cannot read"):
        jeffcott.continue_cycles(from_branch=tmp_path / "none", at="PD", range=(2.2, 3))


def test_full_model_cycles_are_the_command_lines(cli, tmp_path):
    d = tmp_path / "full"
    cli("continue", "cycles", "--model", "full", "--zeta-t", "0.01", "--mu-o", "0.1",
        "--param", "omega", "--from-hopf", "2.0653", "--range", "2.0653:2.5", "--out", d,
        "--no-plots")
    header, rows = read_csv(d / "branch.csv")
    b = jeffcott.continue_cycles(model="full", zeta_t=0.01, mu_o=0.1, param="omega",
                                 from_hopf=2.0653, range=(2.0653, 2.5))
    assert_branch_is_csv(b, header, rows)
    assert b.branch_json["model"] == "full" == read_json(d / "branch.json")["model"]
    assert "PD" in list(b.type)
    # The doubled orbit at its PD, from the directory and from the object: the same rows
    # as the command line's, in the branch's own model.
    d2 = tmp_path / "full2"
    cli("continue", "cycles", "--from-branch", d, "--at", "PD", "--range", "2.2:2.4",
        "--out", d2, "--no-plots")
    header2, rows2 = read_csv(d2 / "branch.csv")
    for src in (d, b):
        b2 = jeffcott.continue_cycles(from_branch=src, at="PD", range=(2.2, 2.4))
        assert_branch_is_csv(b2, header2, rows2)
        assert b2.branch_json["model"] == "full"
    pd = [r for r in rows if r[header.index("type")] == "PD"][0]
    assert abs(b2.period[0] - 2 * float(pd[header.index("period")])) < 1e-3
    with pytest.raises(ValueError, match="--model rigid: the branch in .* is of the full model"):
        jeffcott.continue_cycles(model="rigid", from_branch=b, at="PD", range=(2.2, 3))
    r = cli("continue", "cycles", "--model", "rigid", "--from-branch", d, "--at", "PD",
            "--range", "2.2:3", "--out", tmp_path / "d3", check=False)
    assert r.returncode == 2 and "is of the full model" in r.stderr


def test_backward_whirl_branch_is_the_command_lines(cli, tmp_path):
    out = tmp_path / "bw"
    cli("continue", "backward-whirl", "--mu-o", "0.1", "--param", "omega", "--range",
        "2:0.2", "--max-points", "250", "--out", out, "--no-plots")
    header, rows = read_csv(out / "branch.csv")
    b = jeffcott.continue_backward_whirl(mu_o=0.1, param="omega", range=(2, 0.2),
                                         max_points=250)
    assert_branch_is_csv(b, header, rows, float_columns=True)
    j = read_json(out / "branch.json")
    assert [s["type"] for s in b.specials] == [s["type"] for s in j["special_points"]]
    assert b.summary["turns"] == j["turns"] and b.end == j["end"]
    with pytest.raises(ValueError, match="needs exact friction"):
        jeffcott.continue_backward_whirl(mu_o=0.1, range=(2, 0.2),
                                         friction_mode="regularised")


# Branch switching at a period doubling of the backward whirl (Fig. 9's row mu_o = 0.26126,
# the period-1 branch's first PD, subcritical: tests/backward_map.rs in the library): the
# doubled branch from a BackwardBranch and from the command line's directory are the
# command line's `--from-branch D --at PD` rows; bad switches are ValueErrors naming them.
def test_backward_whirl_switches_at_pd_as_the_command_line(cli, tmp_path):
    mu = 0.26126262626262625
    one = jeffcott.continue_backward_whirl(mu_o=mu, range=(0.21, 0.15))
    assert one.summary["switched_at"] is None
    d1, d2 = tmp_path / "one", tmp_path / "two"
    cli("continue", "backward-whirl", "--mu-o", repr(mu), "--range", "0.21:0.15",
        "--out", d1, "--no-plots")
    cli("continue", "backward-whirl", "--from-branch", d1, "--at", "PD", "--range",
        "0.25:0.15", "--out", d2, "--no-plots")
    header, rows = read_csv(d2 / "branch.csv")
    for src in (one, d1):
        two = jeffcott.continue_backward_whirl(from_branch=src, at="PD", range=(0.25, 0.15))
        assert two.summary["turns"] == 2
        assert two.summary["switched_at"] == read_json(d2 / "branch.json")["switched_at"]
        assert list(two.type) == [r[3] for r in rows]
        assert same(two.omega, [num(r[1]) for r in rows])
        assert same(two.period, [num(r[6]) for r in rows])
    pd = next(s for s in one.specials if s["type"] == "PD")
    assert abs(two.period[0] / pd["period"] - 2) < 1e-3
    # The doubled branch switches in turn (period 2 -> 4).
    four = jeffcott.continue_backward_whirl(from_branch=two, at="PD", range=(0.25, 0.15))
    assert four.summary["turns"] == 4
    for kw, match in [
        (dict(from_branch=one, range=(0.25, 0.15)), "needs --at"),
        (dict(at="PD", mu_o=mu, range=(0.25, 0.15)), "--at applies to --from-branch"),
        (dict(from_branch=one, at="LPC", range=(0.25, 0.15)), "invalid --at LPC"),
        (dict(from_branch=one, at="PD:9", range=(0.25, 0.15)), "--at PD:9"),
        (dict(from_branch=one, at="PD", range=(0.3, 0.25)), "invalid --range"),
        (dict(from_branch=one, at="PD", mu_o=0.2, range=(0.25, 0.15)), "do not give mu_o"),
        (dict(from_branch=tmp_path / "none", at="PD", range=(0.25, 0.15)), "cannot read"),
    ]:
        with pytest.raises(ValueError, match=match):
            jeffcott.continue_backward_whirl(**kw)


# The cascade (period-1 branch and its doubled branches, coexistence intervals) equals the
# command line's files; bad options are ValueErrors naming them.
def test_backward_whirl_cascade_is_the_command_lines(cli, tmp_path):
    mu = 0.26126262626262625
    out = tmp_path / "c"
    cli("continue", "backward-whirl-cascade", "--mu-o", repr(mu), "--range", "0.21:0.19",
        "--depth", "1", "--out", out, "--no-plots")
    header, rows = read_csv(out / "branches.csv")
    c = jeffcott.continue_backward_whirl_cascade(mu_o=mu, range=(0.21, 0.19), depth=1)
    assert list(c.columns) == header
    assert list(c.branch) == [int(r[0]) for r in rows]
    assert list(c.parent) == [int(r[1]) if r[1] else -1 for r in rows]
    assert list(c.type) == [r[6] for r in rows]
    assert same(c.omega, [num(r[4]) for r in rows])
    assert same(c.period, [num(r[9]) for r in rows])
    j = read_json(out / "cascade.json")
    assert c.coexistence == j["coexistence"] and c.segments == j["segments"]
    assert c.branches == j["branches"] and c.failures == j["failures"]
    assert [x["turns"] for x in c.coexistence] == [[1, 2]]
    for kw, match in [(dict(depth=0), "--depth"), (dict(max_branches=65), "--max-branches"),
                      (dict(friction_mode="regularised"), "exact friction")]:
        with pytest.raises(ValueError, match=match):
            jeffcott.continue_backward_whirl_cascade(mu_o=mu, range=(0.21, 0.19), **kw)
    mpl = pytest.importorskip("matplotlib")
    mpl.use("Agg")
    from matplotlib.figure import Figure

    assert isinstance(c.plot(), Figure)


# `map(..., coexistence=True)` is `map backward-whirl --coexistence`: the same intervals,
# the same marked cells; bad uses are ValueErrors.
def test_backward_map_coexistence_is_the_command_lines(cli, tmp_path):
    mu = 0.26126262626262625
    out = tmp_path / "m"
    cli("map", "backward-whirl", "--omega", "0.17:0.21:9", "--mu-o", f"{mu!r}:0.27:2",
        "--coexistence", "--no-plots", "--out", out)
    m = jeffcott.map("backward-whirl", omega=np.linspace(0.17, 0.21, 9),
                     mu_o=np.linspace(mu, 0.27, 2), coexistence=True)
    j = read_json(out / "map.json")["coexistence"]
    assert [r["mu_o"] for r in m.coexistence] == [r["mu_o"] for r in j["rows"]]
    for a, b in zip(m.coexistence, j["rows"]):
        assert [(x["from"], x["to"], x["turns"]) for x in a["intervals"]] == \
            [(x["from"], x["to"], x["turns"]) for x in b["intervals"]]
    assert int(m.coexisting.sum()) == j["cells_marked"] > 0
    assert m.coexisting.shape == m.region.shape
    mpl = pytest.importorskip("matplotlib")
    mpl.use("Agg")
    assert m.plot().axes[0].get_legend() is not None
    plain = jeffcott.map("backward-whirl", omega=[0.2, 0.21], mu_o=[0.26])
    assert plain.coexistence is None and plain.coexisting is None
    with pytest.raises(ValueError, match="backward-whirl only"):
        jeffcott.map("forward-whirl", omega=[1.0], mu_o=[0.1], coexistence=True)
    with pytest.raises(ValueError, match="exact friction"):
        jeffcott.map("backward-whirl", omega=[0.2], mu_o=[0.26], coexistence=True,
                     friction_mode="regularised")


def test_backward_whirl_curves_are_the_command_lines(cli, tmp_path):
    out = tmp_path / "c"
    cli("continue", "backward-whirl-curves", "--mu-o", "0.08:0.12", "--omega", "0.2:2",
        "--out", out, "--no-plots")
    header, rows = read_csv(out / "curves.csv")
    c = jeffcott.continue_backward_whirl_curves(mu_o="0.08:0.12", omega="0.2:2")
    assert list(c.columns) == header == ["curve", "omega", "mu_o", "how"]
    assert len(rows) > 0
    assert list(c.curve) == [r[0] for r in rows]
    assert list(c.how) == [r[3] for r in rows]
    assert same(c.omega, [float(r[1]) for r in rows])
    assert same(c.mu_o, [float(r[2]) for r in rows])
    assert c.failures == read_json(out / "curves.json")["failures"]
    r = cli("continue", "backward-whirl-curves", "--mu-o", "0.3:0.3", "--out",
            tmp_path / "x", check=False)
    assert r.returncode == 2
    with pytest.raises(ValueError, match="--mu-o"):
        jeffcott.continue_backward_whirl_curves(mu_o="0.3:0.3")


def test_new_results_plot(tmp_path):
    mpl = pytest.importorskip("matplotlib")
    mpl.use("Agg")
    from matplotlib.figure import Figure

    b = jeffcott.continue_backward_whirl(mu_o=0.1, range=(2, 1.5), max_points=40)
    assert isinstance(b.plot(), Figure)
    b.plot().savefig(tmp_path / "bw.png")


# Fig. 2 (`jeffcott friction`): the curves equal friction.csv's columns exactly, with the
# defaults and with every option set; the closed forms of Eqs. (18)-(20) independently.
@pytest.mark.parametrize(
    "args, kw",
    [
        ([], {}),
        (["--friction", "cubic", "--mu-o", "0.2", "--mu-m", "0.1", "--v-m", "0.05",
          "--delta-f", "30", "--v", "-0.5:0.5:11"],
         dict(friction="cubic", mu_o=0.2, mu_m=0.1, v_m=0.05, delta_f=30.0,
              v=np.array([k / 10 for k in range(-5, 6)]))),
        (["--friction", "coulomb", "--v", "-1:1:3"], dict(friction="coulomb", v=[-1, 0, 1])),
    ],
)
def test_friction_matches_the_command_line(cli, tmp_path, args, kw):
    cli("friction", *args, "--out", tmp_path, "--no-plots")
    f = jeffcott.friction(**kw)
    assert_columns_are_csv(f.columns, tmp_path / "friction.csv")
    assert f.sign == ("regularised" if "delta_f" in kw else "exact")
    assert f.delta_f == kw.get("delta_f")


def test_friction_laws_have_their_closed_forms():
    f = jeffcott.friction(v=[-0.2, -0.1, 0.0, 0.05, 0.1, 0.2])
    # Coulomb, exact sign: mu_o sgn v, 0 at v = 0.
    assert list(f.coulomb) == [-0.1, -0.1, 0.0, 0.1, 0.1, 0.1]
    # Cubic (Eq. 19): mu_o - 1.5 (mu_o - mu_m) v/v_m + 0.5 (mu_o - mu_m) (v/v_m)^3 for v > 0,
    # its minimum mu_m at v_m.
    for v, mu in zip(f.v, f.cubic):
        s = abs(v) / 0.1
        want = np.sign(v) * (0.1 - 1.5 * 0.05 * s + 0.5 * 0.05 * s**3)
        assert abs(mu - want) < 1e-15, (v, mu, want)
    assert f.cubic[4] == pytest.approx(0.05, abs=1e-16)
    # Eq. (20): sgn v ~ (2/pi) atan(delta_f v).
    g = jeffcott.friction(friction="coulomb", delta_f=50.0, v=[0.01, -0.03])
    assert g.laws == ["coulomb"]
    for v, mu in zip(g.v, g.coulomb):
        assert abs(mu - 0.1 * 2 / math.pi * math.atan(50.0 * v)) < 1e-16


@pytest.mark.parametrize(
    "kw, message",
    [
        (dict(mu_o=-0.1), "invalid --mu-o -0.1: must be >= 0"),
        (dict(mu_m=0.2), r"invalid --mu-m 0.2: must be in \[0, mu_o\] = \[0, 0.1\]"),
        (dict(v_m=0.0), r"invalid --v-m 0: must be > 0 \(m/s\)"),
        (dict(delta_f=-1.0), "invalid --delta-f -1: must be finite and > 0"),
        (dict(v=[0.0, float("nan")]), "invalid --v: every slip speed must be finite, got NaN"),
        (dict(v=[]), "invalid --v: no slip speeds given"),
        (dict(v=[[0.1, 0.2]]), r"invalid --v: the slip speeds must be 1-D, got shape \(1, 2\)"),
        (dict(friction="stribeck"), "invalid value 'stribeck' for '--friction'"),
    ],
)
def test_friction_refuses_bad_input_by_name(kw, message):
    with pytest.raises(ValueError, match=message):
        jeffcott.friction(**kw)


def test_the_stator_contact_modes_branch_is_the_command_lines(cli, tmp_path):
    # Started through grazing: the same rows and the same count of fixed-amplitude points.
    d = tmp_path / "contact-mode"
    cli("continue", "cycles", "--model", "full", "--zeta-t", "0.01", "--mu-o", "0.1",
        "--from-hopf", "1.0078", "--range", "1.0:1.3", "--out", d, "--no-plots")
    header, rows = read_csv(d / "branch.csv")
    b = jeffcott.continue_cycles(model="full", zeta_t=0.01, mu_o=0.1, from_hopf=1.0078,
                                 range=(1.0, 1.3))
    assert_branch_is_csv(b, header, rows)
    n = read_json(d / "branch.json")["fixed_amplitude_points"]
    assert b.fixed_amplitude_points == n == b.branch_json["fixed_amplitude_points"] > 0
    assert list(b.type)[:n + 1].count("GR") == 1
