"""``jeffcott.basins`` against ``jeffcott basins``: every column of basins.csv and every
key of basins.json (but the wall time and the command line's own ``sweep`` and
``attractor_cells``) for the same inputs, exactly (shortest round-trip floats, NaN equal to
NaN); the command line's bad input (exit status 2) as ValueError with its message. The
planes are small (a few to a dozen cells, well under a second each)."""

import math
import pickle

import numpy as np
import pytest

import jeffcott

from conftest import num, read_csv, read_json, seconds_to_stop_on_sigint
from test_against_cli import drop_wall

WORDS = ("attractor", "rule", "error")


def assert_basins_are_the_files(b, out):
    """Every cell of the Basins `b` equals basins.csv's row, its summary basins.json."""
    header, rows = read_csv(out / "basins.csv")
    assert list(b.columns) == header
    na, nb = len(b.a), len(b.b)
    assert len(rows) == na * nb
    # The axes: basins.csv's coordinates, the first component fastest.
    assert list(b.a) == [float(r[0]) for r in rows[:na]]
    assert list(b.b) == [float(r[1]) for r in rows[::na]]
    for j, name in enumerate(header):
        col = b.columns[name]
        assert col.shape == (nb, na), name
        for k, r in enumerate(rows):
            got = col[k // na, k % na]
            if name in WORDS:
                assert col.dtype.kind == "U" and got == r[j], (name, k)
            else:
                want = num(r[j])
                assert col.dtype == np.float64, name
                assert got == want or (math.isnan(got) and math.isnan(want)), (name, k, got, r[j])
    j = read_json(out / "basins.json")
    for key in ("sweep", "attractor_cells"):
        j.pop(key)
    assert drop_wall(b.summary) == drop_wall(j)
    assert b.counts == j["counts"] and b.fractions == j["fractions"]


# Fig. 4's point (the command line's own test plane): a 4 x 3 plane of (x, y') through the
# free orbit's strip (y' = -1.5) and the rolling start's row (y' = -20): backward and free
# whirl.
FIG4 = ["--model", "full", "--mu-o", "0.6", "--omega", "2", "--plane", "x,dy",
        "--x", "-0.6:0.9:4", "--dy", "-20:-1.5:3"]

CASES = {
    "fig4": (FIG4, dict(plane="x,dy", model="full", mu_o=0.6, omega=2.0, x=(-0.6, 0.9, 4),
                        dy=(-20, -1.5, 3))),
    # The rigid model: lift-off and, by the section rule, a cycle; the plane as a tuple,
    # grids as the command line's text.
    "rigid": (["--model", "rigid", "--zeta-t", "0.01", "--mu-o", "0.1", "--omega", "2.5",
               "--plane", "gamma,theta", "--gamma", "-3.1416:3.1416:3", "--theta",
               "-0.5:0.3:3", "--state", "0,0,2.5,0"],
              dict(plane=("gamma", "theta"), model="rigid", zeta_t=0.01, mu_o=0.1,
                   omega=2.5, gamma="-3.1416:3.1416:3", theta="-0.5:0.3:3",
                   state=np.array([0, 0, 2.5, 0]))),
    # Every cell fails (the step limit): error cells with the message, as failure rows;
    # a one-value axis.
    "errors": (FIG4[:8] + ["--x", "-0.6:0.9:2", "--dy", "-20:-20:1", "--max-steps", "5"],
               dict(plane="x,dy", model="full", mu_o=0.6, omega=2.0, x=[-0.6, 0.9, 2],
                    dy=(-20, -20, 1), max_steps=5)),
    # At Omega = 0 the rotor comes to rest: no whirl ratio (empty fields, NaN).
    "rest": (["--mu-o", "0.2", "--omega", "0", "--plane", "x,y", "--x", "-0.5:0.5:3",
              "--y", "-0.5:0.5:2", "--state", "0,0,0,0,0,0", "--t-max", "30"],
             dict(plane="x,y", mu_o=0.2, omega=0.0, x=(-0.5, 0.5, 3), y=(-0.5, 0.5, 2),
                  state=[0, 0, 0, 0, 0, 0], t_max=30.0)),
    # Regularised friction, a stiff method and every setting: unsettled cells (no
    # t_settle) beside a free whirl.
    "settings": (["--friction-mode", "regularised", "--delta-f", "1e4", "--mu-o", "0.6",
                  "--omega", "2", "--plane", "x,dy", "--x", "-0.6:0.9:2", "--dy",
                  "-20:-1.5:2", "--method", "rodas", "--rtol", "1e-5", "--atol", "1e-7",
                  "--confirm", "4", "--sig-tol", "1e-2", "--window-periods", "2",
                  "--t-max", "25", "--strobe-tol", "1e-5", "--stick-tol", "1e-3"],
                 dict(plane="x,dy", friction_mode="regularised", delta_f=1e4, mu_o=0.6,
                      omega=2.0, x=(-0.6, 0.9, 2), dy=(-20, -1.5, 2), method="rodas",
                      rtol=1e-5, atol=1e-7, confirm=4, sig_tol=1e-2, window_periods=2,
                      t_max=25.0, strobe_tol=1e-5, stick_tol=1e-3)),
}


EXPECT = {
    "fig4": {"backward-whirl", "free-whirl"},
    "rigid": {"lift-off", "cycle"},
    "errors": {"error"},
    "rest": {"equilibrium"},
    "settings": {"unsettled", "free-whirl"},
}


@pytest.mark.parametrize("case", list(CASES))
def test_basins_are_the_command_lines(cli, tmp_path, case):
    args, kw = CASES[case]
    out = tmp_path / "b"
    cli("basins", *args, "--out", out, "--no-plots")
    b = jeffcott.basins(**kw)
    assert_basins_are_the_files(b, out)
    # What the case is chosen to cover (else the comparison could pass without it).
    assert EXPECT[case] <= set(b.attractor.flat)


def test_config_file_is_the_keywords(cli, tmp_path):
    cfg = tmp_path / "fig4.toml"
    cfg.write_text('mu_o = 0.6\nomega = 2.0\nfriction = "coulomb"\n')
    out = tmp_path / "b"
    cli("basins", "--config", cfg, "--plane", "x,dy", "--x", "-0.6:0.9:4", "--dy",
        "-20:-1.5:3", "--out", out, "--no-plots")
    b = jeffcott.basins("x,dy", config=cfg, x=(-0.6, 0.9, 4), dy=(-20, -1.5, 3))
    assert_basins_are_the_files(b, out)
    # Keywords override the file, as options do.
    c = jeffcott.basins("x,dy", config=cfg, mu_o=0.3, x=(-0.6, 0.9, 2), dy=(-20, -20, 1))
    assert c.summary["parameters"]["mu_o"] == 0.3
    bad = tmp_path / "bad.toml"
    bad.write_text("t_max = 10.0\n")
    with pytest.raises(ValueError, match="unknown field `t_max`"):
        jeffcott.basins("x,dy", config=bad)


# Bad input where the command line exits 2, with the library's message (both front ends
# print or raise the same text).
BAD = [
    (["--plane", "x,q"], dict(plane="x,q")),
    (["--plane", "x"], dict(plane="x")),
    (["--plane", "x,x"], dict(plane=("x", "x"))),
    (["--plane", "x,dy", "--y", "0:1:3"], dict(plane="x,dy", y=(0, 1, 3))),
    (["--plane", "x,dy", "--gamma", "0:1:3"], dict(plane="x,dy", gamma=(0, 1, 3))),
    (["--model", "rigid", "--plane", "x,theta"], dict(model="rigid", plane="x,theta")),
    (["--plane", "x,dy", "--x", "1:0:3"], dict(plane="x,dy", x=(1, 0, 3))),
    (["--plane", "x,dy", "--x", "-1:1:0"], dict(plane="x,dy", x=(-1, 1, 0))),
    (["--plane", "x,dy", "--x", "-1:1:1"], dict(plane="x,dy", x=(-1, 1, 1))),
    (["--plane", "x,dy", "--x", "-1:1:a"], dict(plane="x,dy", x="-1:1:a")),
    (["--model", "rigid", "--plane", "gamma,theta", "--state", "0,0,1"],
     dict(model="rigid", plane="gamma,theta", state=[0, 0, 1])),
    (["--plane", "x,dy", "--state", "1,0,0,0,nan,0"],
     dict(plane="x,dy", state=[1, 0, 0, 0, float("nan"), 0])),
    (["--plane", "x,dy", "--mu-o", "-1"], dict(plane="x,dy", mu_o=-1.0)),
    (["--plane", "x,dy", "--method", "taylor"], dict(plane="x,dy", method="taylor")),
    (["--plane", "x,dy", "--method", "bdf"], dict(plane="x,dy", method="bdf")),
    (["--plane", "x,dy", "--t-max", "1"], dict(plane="x,dy", t_max=1.0)),
    (["--plane", "x,dy", "--sig-tol", "2"], dict(plane="x,dy", sig_tol=2.0)),
    (["--plane", "x,dy", "--strobe-tol", "0"], dict(plane="x,dy", strobe_tol=0.0)),
    (["--plane", "x,dy", "--rtol", "1"], dict(plane="x,dy", rtol=1.0)),
    (["--plane", "x,dy", "--atol", "-1"], dict(plane="x,dy", atol=-1.0)),
    (["--plane", "x,dy", "--stick-tol", "0"], dict(plane="x,dy", stick_tol=0.0)),
]


@pytest.mark.parametrize("args, kw", BAD, ids=[" ".join(a) for a, _ in BAD])
def test_bad_input_is_a_value_error_with_the_command_lines_message(cli, tmp_path, args, kw):
    r = cli("basins", *args, "--out", tmp_path / "x", check=False)
    assert r.returncode == 2
    with pytest.raises(ValueError) as e:
        jeffcott.basins(**kw)
    assert str(e.value) and str(e.value) in r.stderr


@pytest.mark.parametrize(
    "kw, match",
    [
        # The command line's parser refuses these (exit 2) before the library sees them;
        # Python's message is the library's, naming the option and its range.
        (dict(confirm=1), "invalid --confirm 1: must be at least 2"),
        (dict(confirm=-3), "invalid --confirm -3: must be at least 2"),
        (dict(window_periods=0), "invalid --window-periods 0: must be at least 1"),
        (dict(max_steps=0), "invalid --max-steps 0: must be >= 1"),
        (dict(max_steps=-1), "invalid --max-steps -1: must be >= 1"),
        (dict(x=(-1, 1, -2)), "invalid --x: N must be at least 1, got -2"),
        (dict(method="euler"), "'--method': one of auto, dop853"),
        (dict(model="stiff"), "'--model': one of full, rigid"),
    ],
)
def test_bad_keywords_name_the_option_and_its_range(kw, match):
    with pytest.raises(ValueError, match=match):
        jeffcott.basins("x,dy", **kw)


def test_unknown_keyword_is_a_type_error():
    with pytest.raises(TypeError, match="unexpected keyword argument 'z'"):
        jeffcott.basins("x,dy", z=(0, 1, 3))


def test_arrays_repr_plot_and_pickle(tmp_path):
    b = jeffcott.basins(**CASES["fig4"][1])
    assert b.axes == ("x", "dy")
    assert list(b.a) == [-0.6, -0.1, 0.4, 0.9] and list(b.b) == [-20.0, -10.75, -1.5]
    # [j, i] is the cell (a[i], b[j]): the coordinate columns are the grid's mesh.
    assert np.array_equal(b.x, np.broadcast_to(b.a, (3, 4)))
    assert np.array_equal(b.dy, np.broadcast_to(b.b[:, None], (3, 4)))
    # The free orbit's strip: the one free-whirl cell is (x, y') = (-0.6, -1.5).
    assert b.attractor[2, 0] == "free-whirl" and b.rule[2, 0] == "free-converged"
    assert b.counts["backward-whirl"] == 11 and b.counts["free-whirl"] == 1
    assert sum(b.counts.values()) == 12
    assert repr(b) == (
        "Basins(model='full', plane=('x', 'dy'), 4 x 3, "
        "counts={'backward-whirl': 11, 'free-whirl': 1})"
    )
    b2 = pickle.loads(pickle.dumps(b))
    assert list(b2.columns) == list(b.columns)
    assert np.array_equal(b2.attractor, b.attractor)
    mpl = pytest.importorskip("matplotlib")
    mpl.use("Agg")
    from matplotlib.figure import Figure

    fig = b.plot()
    assert isinstance(fig, Figure)
    # Both attractors reached are drawn (one window each, from their first cell).
    labels = fig.axes[0].get_legend_handles_labels()[1]
    assert "backward-whirl: one window of it, projected" in labels
    assert "free-whirl: one window of it, projected" in labels
    fig.savefig(tmp_path / "basins.png")
    assert isinstance(b2.plot(), Figure)


def test_basins_interrupted_by_sigint_raise_keyboard_interrupt_promptly(tmp_path):
    # Fig. 4's 101 x 101 plane (about a minute of CPU); SIGINT once it has started must
    # end it within seconds with KeyboardInterrupt: the cells already running finish (each
    # well under a second here), none start.
    waited = seconds_to_stop_on_sigint(
        tmp_path,
        'jeffcott.basins("x,dy", mu_o=0.6, omega=2.0, x=(-1.5, 1.5, 101), '
        "dy=(-25, 25, 101))",
        1.0,
        "basins",
    )
    assert waited < 10, waited
