"""Shapes, dtypes, errors, plotting and interruption of the Python API."""

import sys

import numpy as np
import pytest

import jeffcott

from conftest import seconds_to_stop_on_sigint


def test_simulate_arrays_shapes_and_dtypes():
    sim = jeffcott.simulate(t_end=10.0, dt=0.01)
    names = ["tau", "x", "y", "theta", "dx", "dy", "dtheta", "rho", "gamma_dot", "v_rel", "f_n"]
    assert list(sim.columns) == names
    # transient = t_end / 2 = 5 and dt = 0.01: the samples tau = 5, 5.01, ..., 10.
    n = len(sim.tau)
    assert n == 501
    for name in names:
        a = getattr(sim, name)
        assert isinstance(a, np.ndarray) and a.dtype == np.float64 and a.shape == (n,)
    assert sim.tau[0] == 5.0
    # rho is the radius of (x, y): the same numbers, to rounding (1e-12 relative: one
    # hypot of two doubles of order 1).
    np.testing.assert_allclose(sim.rho, np.hypot(sim.x, sim.y), rtol=1e-12)
    assert sim.summary["model"] == "full" and sim.motion == "backward-whirl"


def test_rigid_model_has_its_own_columns():
    sim = jeffcott.simulate(model="rigid", omega=0.66, t_end=10.0)
    assert list(sim.columns) == [
        "tau", "x", "y", "theta", "dtheta", "gamma", "gamma_dot", "rho", "v_rel", "f_n"]
    assert np.all(sim.rho == 1.0)


def test_map_shapes_dtypes_and_counts():
    omega = np.linspace(0.5, 4, 7)
    mu_o = [0.0, 0.25, 0.5, 1.0]
    m = jeffcott.map("forward-whirl", omega=omega, mu_o=mu_o)
    assert m.region.shape == (4, 7) and m.region.dtype.kind == "U"
    assert np.array_equal(m.omega, omega) and list(m.mu_o) == mu_o
    for a in m.columns.values():
        assert a.shape == (4, 7) and a.dtype == np.float64
    assert sum(m.counts.values()) == 28
    for pts in m.curves.values():
        assert pts.ndim == 2 and pts.shape[1] == 2


def test_unknown_keyword_and_bad_choice():
    with pytest.raises(TypeError, match="unexpected keyword argument 'mu'"):
        jeffcott.simulate(mu=0.3)
    with pytest.raises(ValueError, match="'--friction'"):
        jeffcott.simulate(friction="viscous")
    with pytest.raises(ValueError, match="map kind"):
        jeffcott.map("sideways", omega=[1.0], mu_o=[0.1])
    with pytest.raises(ValueError, match="ascending"):
        jeffcott.map("forward-whirl", omega=[2.0, 1.0], mu_o=[0.1])


def test_every_result_plots():
    mpl = pytest.importorskip("matplotlib")
    mpl.use("Agg")
    from matplotlib.figure import Figure

    results = [
        jeffcott.simulate(t_end=10.0),
        jeffcott.cycle(omega=0.66, mu_o=0.054),
        jeffcott.map("forward-whirl", omega=np.linspace(0.5, 4, 8), mu_o=np.linspace(0, 1, 6)),
        jeffcott.continue_equilibria(zeta_t=0.01, mu_o=0.1, range=(1, 4.8)),
        jeffcott.lift_off_curve(zeta_t=0.01, from_=(1, 0.1), omega=(0.5, 4.8), mu_o=(0, 1)),
    ]
    for r in results:
        assert isinstance(r.plot(), Figure), type(r).__name__


def test_map_plots_omega_on_a_log_axis_as_the_command_line():
    mpl = pytest.importorskip("matplotlib")
    mpl.use("Agg")
    mu = np.linspace(0, 0.5, 3)
    lin = jeffcott.map("forward-whirl", omega=np.linspace(0.5, 4, 6), mu_o=mu)
    geo = jeffcott.map("forward-whirl", omega=np.geomspace(0.5, 4, 6), mu_o=mu)
    back = jeffcott.map("backward-whirl", omega=[0.5, 1.0, 4.0], mu_o=[0.05, 0.1])
    assert (lin.log_omega, geo.log_omega, back.log_omega) == (False, True, True)
    for m, scale in [(lin, "linear"), (geo, "log"), (back, "log")]:
        assert m.plot().axes[0].get_xscale() == scale, m.kind


def test_plot_without_matplotlib_is_a_clear_import_error(monkeypatch):
    monkeypatch.setitem(sys.modules, "matplotlib", None)
    monkeypatch.setitem(sys.modules, "matplotlib.pyplot", None)
    with pytest.raises(ImportError, match="pip install matplotlib"):
        jeffcott.simulate(t_end=2.0).plot()


def test_a_map_interrupted_by_sigint_raises_keyboard_interrupt_promptly(tmp_path):
    # A long map (forward-whirl-torsion without the limit-cycle decision, 1500 x 1500
    # cells: about 9 s of work, each cell a few microseconds); SIGINT once it has started
    # must end it within a few seconds with KeyboardInterrupt (the cells already running
    # finish, none start). The cells are cheap so that the bound below tests the signal
    # poll and the cancel flag, not how long one unit of work takes: with the limit-cycle
    # decision a map is cancelled between the continuation's row plans, and one row plan
    # can take seconds (measured 0.2 to 8 s after SIGINT on a 300 x 300 map).
    waited = seconds_to_stop_on_sigint(
        tmp_path,
        'jeffcott.map("forward-whirl-torsion", omega=np.linspace(0.5, 4, 1500), '
        "mu_o=np.linspace(0.01, 1, 1500), no_limit_cycles=True)",
        1.5,
        "the map",
    )
    # "Promptly": the 20 ms signal poll plus the cells in flight (one per core, each far
    # under a second on this map).
    assert waited < 10, waited
