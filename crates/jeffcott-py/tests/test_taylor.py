"""``jeffcott.simulate(..., method="taylor")`` (issue 16): workload W2 with exact friction
(rigid model, Coulomb, zeta_t 0.01, Omega 0.66, mu_o 0.054, state (0, 0, -6.6, 0), tau
0..200, rtol 1e-8, atol 1e-10) in at most 3 steps per mode switch, closer to an independent
reference (DOP853 at rtol 1e-12) than DOP853 at the same tolerances; the same numbers as
the command line's; and a ValueError naming the option where the method does not apply."""

import numpy as np
import pytest

import jeffcott

from conftest import num, read_csv, read_json

W2 = dict(model="rigid", mu_o=0.054, omega=0.66, zeta_t=0.01, transient=0.0, dt=0.1)
STATES = ["theta", "dtheta", "gamma", "gamma_dot"]


def states(sim):
    return np.column_stack([sim.columns[n] for n in STATES])


def test_w2_taylor_three_steps_per_switch_and_closer_to_the_reference_than_dop853():
    taylor = jeffcott.simulate(method="taylor", **W2)
    dop = jeffcott.simulate(method="dop853", **W2)
    ref = jeffcott.simulate(method="dop853", rtol=1e-12, atol=1e-14, **W2)
    solver = taylor.summary["solver"]
    assert solver["method"] == "taylor" and solver["taylor_order"] == 24
    assert "taylor_order" not in dop.summary["solver"]
    switches = ref.summary["solver"]["mode_switches"]
    assert solver["mode_switches"] == switches == dop.summary["solver"]["mode_switches"]
    assert solver["steps"] / switches <= 3.0
    e_taylor = np.abs(states(taylor) - states(ref))
    e_dop = np.abs(states(dop) - states(ref))
    # Over the whole run and at its end.
    assert e_taylor.max() < e_dop.max(), (e_taylor.max(), e_dop.max())
    assert e_taylor[-1].max() < e_dop[-1].max(), (e_taylor[-1], e_dop[-1])


def test_taylor_is_the_command_lines_run(cli, tmp_path):
    sim = jeffcott.simulate(method="taylor", taylor_order=20, t_end=20.0, **W2)
    cli("simulate", "--model", "rigid", "--mu-o", "0.054", "--omega", "0.66", "--zeta-t",
        "0.01", "--transient", "0", "--dt", "0.1", "--t-end", "20", "--method", "taylor",
        "--taylor-order", "20", "--no-plots", "--out", tmp_path)
    header, rows = read_csv(tmp_path / "trajectory.csv")
    for j, name in enumerate(header):
        assert list(sim.columns[name]) == [num(r[j]) for r in rows], name
    s = read_json(tmp_path / "summary.json")["solver"]
    for k in ["method", "taylor_order", "steps", "rhs_evals", "mode_switches"]:
        assert sim.summary["solver"][k] == s[k], k


@pytest.mark.parametrize(
    "kwargs, says",
    [
        (dict(method="taylor", t_end=1.0), r"taylor needs the rigid model \(--model rigid\)"),
        (dict(model="rigid", method="taylor", delta_f=1e8, t_end=1.0),
         r"taylor needs exact friction \(--friction-mode exact\)"),
        (dict(model="rigid", method="taylor", taylor_order=41, t_end=1.0),
         r"taylor_order: must be a whole number in 2\.\.=40, got 41"),
        (dict(model="rigid", method="taylor", taylor_order=-1, t_end=1.0),
         r"taylor_order: must be a whole number in 2\.\.=40, got -1"),
        (dict(model="rigid", method="dop853", taylor_order=20, t_end=1.0),
         r"taylor_order: applies to --method taylor only"),
        (dict(method="tailor"), r"'--method': one of auto, dop853, rodas, radau5, bdf, taylor"),
    ],
)
def test_taylor_where_it_does_not_apply_is_a_value_error(kwargs, says):
    with pytest.raises(ValueError, match=says):
        jeffcott.simulate(**kwargs)


def test_taylor_in_the_steady_state_commands_is_a_value_error():
    with pytest.raises(ValueError, match="--method taylor applies to simulate and basins"):
        jeffcott.cycle(omega=0.66, mu_o=0.054, method="taylor")
