"""jeffcott: nonlinear dynamics of a Jeffcott rotor with torsion and rotor-stator contact.

The Python face of the Rust library (the same computations as the ``jeffcott`` command
line, from the same library calls). Keywords are the command line's option names with
``-`` written ``_`` (``--mu-o`` is ``mu_o``, ``--t-end`` is ``t_end``); a value out of
range raises ``ValueError`` with the command line's message. Results carry numpy arrays
named as the command line's CSV columns and a ``summary`` dict with its JSON file's keys;
``.plot()`` draws them with matplotlib (an optional dependency).

>>> import jeffcott
>>> sim = jeffcott.simulate(model="full", friction="coulomb", mu_o=0.6, omega=2.0,
...                         state=[1.001, 0, 0, 0, -20, 0], t_end=200.0)
>>> sim.motion
'backward-whirl'
"""

import json as _json

import numpy as _np

from . import _jeffcott

__all__ = [
    "friction",
    "simulate",
    "cycle",
    "bifurcation",
    "map",
    "continue_equilibria",
    "continue_cycles",
    "hopf_curve",
    "fold_curve",
    "lift_off_curve",
    "grazing_curve",
    "pd_curve",
    "ns_curve",
    "lpc_curve",
    "continue_backward_whirl",
    "continue_backward_whirl_cascade",
    "continue_backward_whirl_curves",
    "basins",
    "MAP_KINDS",
]


def _pyplot():
    try:
        import matplotlib.pyplot as plt
    except ImportError as e:  # pragma: no cover - depends on the environment
        raise ImportError(
            "jeffcott's .plot() needs matplotlib, an optional dependency: "
            "pip install matplotlib (or pip install 'jeffcott[plot]')"
        ) from e
    return plt


# The parameter keys of a config file (the command line's ParamConfig: the parameter
# options' names with underscores, and Table 1's SI set as a [dimensional] table).
_PARAM_KEYS = frozenset(
    "omega friction mu_o mu_m v_m friction_mode delta_f zeta_b zeta_t r m_b m_t m_f "
    "r_over_delta kappa v_scale dimensional".split()
)
# simulate's config has its own options too (the command line's SimulateConfig).
_SIMULATE_KEYS = frozenset("model state t_end transient dt rtol atol method stick_tol".split())


def _read_toml(path):
    try:
        import tomllib as toml  # Python 3.11+
    except ImportError:  # pragma: no cover - Python 3.9, 3.10
        try:
            import tomli as toml
        except ImportError as e:
            raise ImportError(
                "config= on Python < 3.11 needs tomli: pip install tomli") from e
    try:
        with open(path, "rb") as f:
            return toml.load(f)
    except OSError as e:
        raise ValueError(f"cannot read config file {path}: {e}") from None
    except toml.TOMLDecodeError as e:
        raise ValueError(f"config file {path}: {e}") from None


def _with_config(config, kwargs, func):
    """The keywords over the TOML file ``config`` (the command line's ``--config``: the
    options override the file). The file's keys are those of the command line's config
    file for ``func``; an unknown key is a ValueError naming it."""
    if config is None:
        return kwargs
    cfg = _read_toml(config)
    allowed = _PARAM_KEYS | (_SIMULATE_KEYS if func == "simulate" else frozenset())
    for key in cfg:
        if key not in allowed:
            raise ValueError(
                f"config file {config}: unknown field `{key}` (the keys are the options' "
                "names with underscores, see --help)")
    if func == "map":
        for key in ("omega", "mu_o"):
            if key in cfg:
                raise ValueError(
                    f"config file: '{key}' is a grid axis in a map; give it as "
                    f"--{key.replace('_', '-')} A:B:N")
    if func == "continue_backward_whirl_curves":
        # As on the command line, where the slices (--mu-o) and the lowest Omega (--omega)
        # replace these parameters.
        cfg = {k: v for k, v in cfg.items() if k not in ("omega", "mu_o")}
    return {**cfg, **kwargs}


class _Columns:
    """A result whose named columns are also attributes (``r.tau``, ``r.x``)."""

    columns: dict

    def __getattr__(self, name):
        cols = self.__dict__.get("columns", {})
        if name in cols:
            return cols[name]
        raise AttributeError(f"{type(self).__name__} has no attribute {name!r}")

    def __dir__(self):
        return sorted(set(super().__dir__()) | set(self.__dict__.get("columns", {})))


class Simulation(_Columns):
    """One simulation (``jeffcott simulate``).

    ``columns``: trajectory.csv's columns as 1-D float arrays, also attributes (full
    model: ``tau, x, y, theta, dx, dy, dtheta, rho, gamma_dot, v_rel, f_n``; rigid model:
    ``tau, x, y, theta, dtheta, gamma, gamma_dot, rho, v_rel, f_n``); ``summary``:
    summary.json as a dict; ``motion``, ``whirl_ratio`` (None when undefined),
    ``contact_fraction``, ``stick_fraction`` from it.
    """

    def __init__(self, columns, summary):
        self.columns = columns
        self.summary = summary
        self.model = summary["model"]
        self.motion = summary["motion"]
        self.whirl_ratio = summary["whirl_ratio"]
        self.contact_fraction = summary["contact_fraction"]
        self.stick_fraction = summary["stick_fraction"]

    def __repr__(self):
        return (
            f"Simulation(model={self.model!r}, motion={self.motion!r}, "
            f"samples={len(self.columns['tau'])})"
        )

    def plot(self):
        """The orbit in the stator and x, y over the run: a matplotlib Figure."""
        plt = _pyplot()
        fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4.8), width_ratios=[1, 1.6])
        a.plot(self.x, self.y, lw=0.8)
        t = _np.linspace(0, 2 * _np.pi, 400)
        a.plot(_np.cos(t), _np.sin(t), "k--", lw=0.8, label="clearance ρ = 1")
        a.set_aspect("equal")
        a.set_xlabel("x / δ (non-dimensional)")
        a.set_ylabel("y / δ (non-dimensional)")
        a.legend(loc="upper right", fontsize="small")
        b.plot(self.tau, self.x, lw=0.8, label="x")
        b.plot(self.tau, self.y, lw=0.8, ls="--", label="y")
        b.set_xlabel("τ = ω_b t (non-dimensional)")
        b.set_ylabel("x / δ, y / δ (non-dimensional)")
        b.legend(loc="upper right", fontsize="small")
        p = self.summary["parameters"]
        fig.suptitle(
            f"{self.model} model, {p['friction']}, μ₀ = {p['mu_o']}, Ω = {p['omega']}: "
            f"{self.motion}"
        )
        fig.tight_layout()
        return fig


class FrictionCurves(_Columns):
    """Fig. 2's friction coefficient over the slip speed (``jeffcott friction``).

    ``columns``: friction.csv's, 1-D float arrays, also attributes: ``v`` (slip speed,
    m/s) and one per law asked for, ``coulomb`` (Eq. 18) and ``cubic`` (Eq. 19); ``sign``:
    ``"exact"`` (0 at ``v = 0``, the middle of the set-valued interval) or
    ``"regularised"`` (Eq. 20) with ``delta_f`` (1/(m/s); None when exact).
    """

    def __init__(self, columns, sign):
        self.columns = columns
        self.sign = sign["mode"]
        self.delta_f = sign.get("delta_f")

    @property
    def laws(self):
        """The laws' column names, Coulomb first."""
        return [k for k in self.columns if k != "v"]

    def __repr__(self):
        return f"FrictionCurves(laws={self.laws!r}, sign={self.sign!r}, speeds={len(self.v)})"

    def plot(self):
        """mu(v) of each law, as Fig. 2: a matplotlib Figure."""
        plt = _pyplot()
        fig, ax = plt.subplots(figsize=(7, 4.8))
        for name in reversed(self.laws):
            ls = "--" if name == "coulomb" else "-"
            ax.plot(self.v, self.columns[name], ls, lw=1.2, label=name)
        ax.set_xlabel("relative speed v (m/s)")
        ax.set_ylabel("μ (non-dimensional)")
        how = "exact sign" if self.sign == "exact" else f"Eq. (20), δ_f = {self.delta_f} s/m"
        ax.set_title(f"Friction coefficient (Fig. 2), {how}")
        ax.legend(loc="lower right", fontsize="small")
        fig.tight_layout()
        return fig


def friction(**kwargs):
    """Fig. 2's friction laws mu(v) (``jeffcott friction``).

    Keywords (all optional, defaults as the command line's): ``v`` the slip speeds in m/s
    (a sequence or 1-D array of finite numbers; default 501 from -0.25 to 0.25),
    ``friction`` ("coulomb" or "cubic"; default both), ``mu_o`` (0.1), ``mu_m`` (0.05)
    and ``v_m`` (0.1 m/s) of the cubic law, ``delta_f`` (Eq. 20's regularisation, 1/(m/s);
    default the exact sign). Bad values raise ``ValueError`` with the command line's
    message. Returns a :class:`FrictionCurves`.
    """
    if kwargs.get("v") is not None:
        v = _np.asarray(kwargs["v"], dtype=float)
        if v.ndim != 1:
            raise ValueError(f"invalid --v: the slip speeds must be 1-D, got shape {v.shape}")
        kwargs["v"] = v.tolist()
    cols, sign = _jeffcott.friction(**kwargs)
    return FrictionCurves(cols, _json.loads(sign))


def simulate(config=None, **kwargs):
    """One simulation of the full or the rigid-contact model (``jeffcott simulate``).

    Keywords (all optional, defaults as the command line's): ``model`` ("full" or
    "rigid"), ``state`` (list), ``t_end``, ``transient``, ``dt``, ``rtol``, ``atol``,
    ``method`` ("auto", "dop853", "rodas", "radau5", "bdf", "taylor": the rigid model with
    exact friction only), ``stick_tol``, ``taylor_order`` (with ``method="taylor"``, 2 to
    40, default 24), and every parameter:
    ``omega, friction ("coulomb"/"cubic"), mu_o, mu_m, v_m, friction_mode
    ("exact"/"regularised"), delta_f, zeta_b, zeta_t, r, m_b, m_t, m_f, r_over_delta,
    kappa, v_scale``. Returns a :class:`Simulation`.
    """
    kwargs = _with_config(config, kwargs, "simulate")
    cols, summary = _jeffcott.simulate(**kwargs)
    return Simulation(cols, _json.loads(summary))


class Cycle(_Columns):
    """The steady backward-whirl cycle of the rigid model (``jeffcott cycle``).

    ``columns``: cycle.csv's (``tau, theta, dtheta, gamma_dot, v_rel, f_n, psi``);
    ``summary``: cycle.json as a dict; ``classification``, ``period``, ``stick_fraction``,
    ``whirl_ratio`` from it.
    """

    def __init__(self, columns, summary):
        self.columns = columns
        self.summary = summary
        self.classification = summary["classification"]
        self.period = summary["period"]
        self.stick_fraction = summary["stick_fraction"]
        self.whirl_ratio = summary["whirl_ratio"]

    def __repr__(self):
        return f"Cycle(classification={self.classification!r}, period={self.period})"

    def plot(self):
        """Phase portrait (θ, θ') and v_rel over one period: a matplotlib Figure."""
        plt = _pyplot()
        fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4.5))
        a.plot(self.theta, self.dtheta, lw=1)
        a.set_xlabel("θ (rad)")
        a.set_ylabel("θ' = dθ/dτ (rad per unit τ)")
        b.plot(self.tau, self.v_rel, lw=1, color="C1")
        b.set_xlabel("τ from the start of the period (non-dimensional)")
        b.set_ylabel("v_rel (non-dimensional, Eq. 17)")
        p = self.summary["parameters"]
        fig.suptitle(
            f"{self.classification} cycle, rigid model: Ω = {p['omega']}, μ₀ = {p['mu_o']}"
        )
        fig.tight_layout()
        return fig


def cycle(config=None, **kwargs):
    """The steady backward-whirl cycle of the rigid model at one point (``jeffcott cycle``).

    Keywords: ``state`` (gamma, theta, gamma', theta'), ``stick_tol``, ``samples``,
    ``section``, ``method``, ``rtol``, ``atol``, ``cycle_tol``, ``transient``, ``t_max``,
    ``max_period``, ``no_shooting``, and every parameter. Raises ``RuntimeError`` (the
    command line's exit status 1) when no cycle is found. Returns a :class:`Cycle`.
    """
    kwargs = _with_config(config, kwargs, "cycle")
    cols, summary = _jeffcott.cycle(**kwargs)
    return Cycle(cols, _json.loads(summary))


def _table(rows, names):
    """Rows (dicts) to a dict of 1-D arrays, one per name (str columns as str arrays)."""
    out = {}
    for n in names:
        vals = [r[n] for r in rows]
        if vals and isinstance(vals[0], str):
            out[n] = _np.array(vals, dtype=str)
        elif vals and isinstance(vals[0], bool):
            out[n] = _np.array(vals, dtype=bool)
        elif vals and isinstance(vals[0], int) and n in ("pt", "n_unstable"):
            out[n] = _np.array(vals, dtype=_np.int64)
        else:
            out[n] = _np.array([_np.nan if v is None else v for v in vals], dtype=float)
    return out


_SPECIAL_COLORS = {"HB": "C3", "LP": "C2", "LO": "C4", "PD": "C3", "NS": "C1", "EP": "0.4"}


def _special_marks(ax, x, y, kinds):
    for k in sorted(set(kinds) - {""}):
        m = kinds == k
        ax.plot(x[m], y[m], "o", color=_SPECIAL_COLORS.get(k, "k"), label=k, ms=6)


class EquilibriumBranch(_Columns):
    """A branch of forward-whirl equilibria (``jeffcott continue equilibria``).

    ``columns``: branch.csv's (``pt, omega, mu_o, type, stable, n_unstable, gamma_o,
    theta_o, f_n, max_re``); ``specials``: the special points (list of dicts, as
    branch.json's ``special_points``); ``end``: why the branch ended; ``branch``: the
    library's whole typed branch (states and eigenvalues of every point) as a dict.
    """

    NAMES = ["pt", "omega", "mu_o", "type", "stable", "n_unstable", "gamma_o", "theta_o",
             "f_n", "max_re"]

    def __init__(self, raw):
        b = raw["branch"]
        rows = [
            dict(pt=i, omega=q["omega"], mu_o=q["mu_o"], type=q["label"], stable=s,
                 n_unstable=q["n_unstable"], gamma_o=q["gamma_o"], theta_o=q["theta_o"],
                 f_n=q["f_n"], max_re=q["max_re"])
            for i, (q, s) in enumerate(zip(b["points"], raw["stable"]))
        ]
        self.columns = _table(rows, self.NAMES)
        self.param = b["param"].lower() if isinstance(b["param"], str) else b["param"]
        self.specials = b["specials"]
        self.end = b["end"]
        self.branch = b

    def __repr__(self):
        return f"EquilibriumBranch(points={len(self.pt)}, specials={[s['label'] for s in self.specials]})"

    def plot(self):
        """F_n along the branch, stable solid, unstable dashed, special points marked."""
        plt = _pyplot()
        fig, ax = plt.subplots(figsize=(8, 5))
        x = self.omega if self.param in ("omega", "Omega") else self.mu_o
        st = self.stable
        ax.plot(_np.where(st, x, _np.nan), _np.where(st, self.f_n, _np.nan), "C0-", label="stable")
        ax.plot(_np.where(~st, x, _np.nan), _np.where(~st, self.f_n, _np.nan), "C0--", label="unstable")
        _special_marks(ax, x, self.f_n, self.type)
        ax.set_xlabel("Ω (non-dimensional)" if x is self.omega else "μ₀ (non-dimensional)")
        ax.set_ylabel("F_n (non-dimensional)")
        ax.legend(fontsize="small")
        fig.tight_layout()
        return fig


def continue_equilibria(config=None, **kwargs):
    """A branch of forward-whirl equilibria (``jeffcott continue equilibria``).

    Keywords: ``range`` (A, B): from A towards B (required); ``param`` ("omega" or
    "mu_o"); ``model`` ("rigid", the default, or "full"); ``ds``, ``ds_max``,
    ``max_points``; every parameter. Returns an :class:`EquilibriumBranch`.
    """
    kwargs = _with_config(config, kwargs, "continue_equilibria")
    return EquilibriumBranch(_json.loads(_jeffcott.continue_equilibria(**kwargs)))


class Curve(_Columns):
    """A curve of special points in (Omega, mu_o) (``jeffcott continue *-curve``).

    ``columns``: curve.csv's (``pt, omega, mu_o, type``); ``specials``; ``closed``;
    ``ends``; ``curve``: the library's whole typed curve as a dict.
    """

    def __init__(self, kind, c):
        rows = [dict(pt=i, omega=q["omega"], mu_o=q["mu_o"], type=q["label"])
                for i, q in enumerate(c["points"])]
        self.columns = _table(rows, ["pt", "omega", "mu_o", "type"])
        self.kind = kind
        self.specials = c.get("specials", [])
        self.closed = c["closed"]
        self.ends = c["ends"]
        self.start = tuple(c["start"])
        self.curve = c

    def __repr__(self):
        return f"Curve({self.kind!r}, points={len(self.pt)}, closed={self.closed})"

    def plot(self):
        """The curve in the (Omega, mu_o) plane: a matplotlib Figure."""
        plt = _pyplot()
        fig, ax = plt.subplots(figsize=(7, 5))
        ax.plot(self.omega, self.mu_o, "C0-", label=self.kind)
        _special_marks(ax, self.omega, self.mu_o, self.type)
        ax.set_xlabel("Ω (non-dimensional)")
        ax.set_ylabel("μ₀ (non-dimensional)")
        ax.legend(fontsize="small")
        fig.tight_layout()
        return fig


def _curve(kind):
    def run(config=None, **kwargs):
        kwargs = _with_config(config, kwargs, kind)
        if "from" in kwargs:
            kwargs["from_"] = kwargs.pop("from")
        return Curve(kind, _json.loads(_jeffcott.curve(kind, **kwargs)))

    run.__name__ = kind.replace("-", "_")
    run.__doc__ = (
        f"The {kind} (``jeffcott continue {kind}``).\n\n"
        "Keywords: ``from_`` (Omega, mu_o) near the special point to start from (``from``\n"
        "is accepted too); ``omega`` (A, B) and ``mu_o`` (A, B), the box; ``model``;\n"
        "``ds``, ``ds_max``, ``max_points``; every other parameter; ``config`` (TOML file,\n"
        "as ``--config``). Returns a :class:`Curve`."
    )
    return run


hopf_curve = _curve("hopf-curve")
fold_curve = _curve("fold-curve")
lift_off_curve = _curve("lift-off-curve")
grazing_curve = _curve("grazing-curve")
pd_curve = _curve("pd-curve")
ns_curve = _curve("ns-curve")
lpc_curve = _curve("lpc-curve")


class CycleBranch(_Columns):
    """A branch of periodic orbits (``jeffcott continue cycles``), rigid or full model.

    ``columns``: branch.csv's (``pt, omega, mu_o, type, stable, n_unstable, period,
    f_n_min, amplitude_gamma, amplitude_theta, max_multiplier, switches,
    contact_fraction``); ``specials``; ``end``; ``kinks``; ``fixed_amplitude_points``
    (how many points at the head were solved at fixed amplitude: the start through
    grazing of the stator contact mode's Hopf point, 0 otherwise);
    ``branch_json``: branch.json's content (what ``continue_cycles(from_branch=...)``
    switches from).
    """

    NAMES = ["pt", "omega", "mu_o", "type", "stable", "n_unstable", "period", "f_n_min",
             "amplitude_gamma", "amplitude_theta", "max_multiplier", "switches",
             "contact_fraction"]

    def __init__(self, raw):
        # branch.csv's columns, in its order (the JSON rows' keys are sorted).
        self.columns = _table(raw["rows"], self.NAMES)
        self.specials = raw["specials"]
        self.end = raw["end"]
        self.kinks = raw["kinks"]
        self.fixed_amplitude_points = raw["fixed_amplitude_points"]
        self.parameters = raw["parameters"]
        # branch.json's content (what continue_cycles(from_branch=...) switches from).
        self.branch_json = _json.loads(raw["branch_json"])
        self._branch_text = raw["branch_json"]

    def __repr__(self):
        return f"CycleBranch(points={len(self.pt)})"

    def plot(self):
        """Amplitude of theta along the branch, stable solid, unstable dashed."""
        plt = _pyplot()
        fig, ax = plt.subplots(figsize=(8, 5))
        x = self.omega if _np.ptp(self.omega) > 0 else self.mu_o
        st = self.stable
        y = self.amplitude_theta
        ax.plot(_np.where(st, x, _np.nan), _np.where(st, y, _np.nan), "C0-", label="stable")
        ax.plot(_np.where(~st, x, _np.nan), _np.where(~st, y, _np.nan), "C0--", label="unstable")
        _special_marks(ax, x, y, self.type)
        ax.set_xlabel("Ω (non-dimensional)" if x is self.omega else "μ₀ (non-dimensional)")
        ax.set_ylabel("amplitude of θ (rad)")
        ax.legend(fontsize="small")
        fig.tight_layout()
        return fig


def continue_cycles(config=None, from_branch=None, **kwargs):
    """A branch of periodic orbits (``jeffcott continue cycles``): of the rigid model, or
    with ``model="full"`` of the full model (compliant stator), continued through grazing
    into partial rub (``f_n_min`` below 0 past ``GR``: the contact force continued,
    ``kappa (rho_min - 1)``). ``from_branch`` switches at the given branch's PD in that
    branch's own model (``model``, if given, must name it).

    Keywords: ``range`` (A, B) (required); the start, either ``from_hopf`` (the Hopf
    point of the forward whirl nearest this value) or ``from_branch`` with ``at="PD"``
    (switch to the doubled orbit at the branch's first period doubling; ``from_branch`` is
    a :class:`CycleBranch` returned by this function, or a directory written by
    ``jeffcott continue cycles``, as ``--from-branch D``, whose parameters it takes);
    ``param``; ``ds``, ``ds_max``, ``max_points``; every parameter; ``config`` (TOML
    file, as ``--config``). Returns a :class:`CycleBranch`.
    """
    kwargs = _with_config(config, kwargs, "continue_cycles")
    _switch_source(from_branch, CycleBranch, kwargs)
    return CycleBranch(_json.loads(_jeffcott.continue_cycles(**kwargs)))


def _switch_source(from_branch, cls, kwargs):
    """``from_branch`` (a ``cls`` result, or a directory a command wrote) as the text of
    its branch.json and its name in messages, into ``kwargs``; ``None`` leaves them."""
    if from_branch is None:
        return
    if isinstance(from_branch, cls):
        kwargs["from_branch"] = from_branch._branch_text
        kwargs["branch_name"] = f"the given {cls.__name__}"
        return
    import os

    path = os.path.join(os.fspath(from_branch), "branch.json")
    try:
        with open(path) as f:
            kwargs["from_branch"] = f.read()
    except OSError as e:
        raise ValueError(f"--from-branch: cannot read {path}: {e}") from None
    kwargs["branch_name"] = path


class Bifurcation(_Columns):
    """A one-parameter bifurcation diagram by direct integration (``jeffcott bifurcation``).

    ``columns``: one row per Poincare-section point, as bifurcation.csv's (``value`` of
    the swept parameter, also under its own name, ``section``, ``period``, ``event``,
    ``steady``, ``t_end``, ``returns``; ``direction`` too for a sweep both ways);
    ``transitions``: the located transitions (Hopf,
    period doubling, lift-off, contact loss); ``branch``: the library's branch points.
    """

    def __init__(self, raw):
        self.param = raw["param"]
        # Swept both ways: a ``direction`` column ("up"/"down"), as bifurcation.csv's.
        both = raw["direction"] == "both"
        self.branch = raw["branch"]
        self.transitions = raw["transitions"]
        self.parameters = raw["parameters"]
        rows = []
        for b in self.branch:
            st = b["steady"]
            # As bifurcation.csv: the section points of a settled motion (or of an
            # unconverged one), else one row without a section value.
            keep = st["kind"] in ("equilibrium", "cycle") or (
                st["kind"] == "unconverged" and st["points"])
            pts = st["points"] if keep else [None]
            for v in pts:
                rows.append(dict(value=b["value"], section=v, period=st["period"],
                                 event=b["event"] or "", direction=b["direction"],
                                 steady=st["kind"], t_end=st["t_end"],
                                 returns=st["returns"]))
        # As bifurcation.csv: a direction column when the sweep went both ways.
        names = ["value", "section", "period", "event"] + (["direction"] if both else [])
        self.columns = _table(rows, names + ["steady", "t_end", "returns"])
        self.columns[self.param] = self.columns["value"]

    def __repr__(self):
        return f"Bifurcation({self.param!r}, values={len(self.branch)}, transitions={[t['kind'] for t in self.transitions]})"

    def plot(self):
        """The section points against the swept parameter: a matplotlib Figure."""
        plt = _pyplot()
        fig, ax = plt.subplots(figsize=(8, 5))
        ax.plot(self.value, self.section, "k.", ms=2)
        for t in self.transitions:
            ax.axvline(t["estimate"], color="0.6", lw=0.8, ls=":")
        ax.set_xlabel(f"{self.param} (non-dimensional)")
        ax.set_ylabel("section value (rad)")
        fig.tight_layout()
        return fig


def bifurcation(config=None, **kwargs):
    """A one-parameter bifurcation diagram (``jeffcott bifurcation``).

    Keywords: ``range`` (A, B, N) (required; N values from A to B, the command line's
    A:B:N, given as a string "A:B:N" too), ``param`` (default "omega"), ``direction``
    ("up", "down", or "both": up, then down from the way up's last attractor; each
    transition and branch point then carries its ``direction``), ``model``, ``state``, ``perturbation``, ``max_steps``, the steady
    options ``section, method, rtol, atol, cycle_tol, transient, t_max, max_period,
    no_shooting``, every parameter. Returns a :class:`Bifurcation`.
    """
    kwargs = _with_config(config, kwargs, "bifurcation")
    r = kwargs.get("range")
    if isinstance(r, str):
        a, b, n = r.split(":")
        kwargs["range"] = (float(a), float(b), int(n))
    return Bifurcation(_json.loads(_jeffcott.bifurcation(**kwargs)))


from ._map import MAP_KINDS, Map, map  # noqa: E402  (after the helpers it uses)
from ._backward import (  # noqa: E402
    BackwardBranch,
    BackwardCascade,
    BackwardCurves,
    continue_backward_whirl,
    continue_backward_whirl_cascade,
    continue_backward_whirl_curves,
)
from ._basins import Basins, basins  # noqa: E402
