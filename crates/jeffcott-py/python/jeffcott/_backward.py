"""The backward whirl continued: ``jeffcott continue backward-whirl`` and
``jeffcott continue backward-whirl-curves``."""

import json as _json

import numpy as _np

from . import (_jeffcott, _pyplot, _with_config, _Columns, _table, _special_marks,
               _switch_source)

_BRANCH_COLUMNS = ["pt", "omega", "mu_o", "type", "motion", "stable", "period",
                   "stick_fraction", "f_n_min", "max_multiplier"]


class BackwardBranch(_Columns):
    """The backward-whirl cycle of the rigid model with exact friction, continued
    (``jeffcott continue backward-whirl``).

    ``columns``: branch.csv's (``pt, omega, mu_o, type, motion, stable, period,
    stick_fraction, f_n_min, max_multiplier``), also attributes; ``specials``: branch.json's
    ``special_points``; ``summary``: the rest of branch.json (``kind``, ``param``,
    ``range``, ``parameters``, ``params_exact``, ``settings``, ``switched_at`` (None, or
    the PD switched at: ``at``, ``p``, ``turns``, ``period``), ``turns``, ``end``,
    ``pieces``, ``sequence_changes``).
    """

    def __init__(self, raw):
        rows = raw.pop("rows")
        self.columns = _table(rows, _BRANCH_COLUMNS)
        self.specials = raw.pop("special_points")
        self.param = raw["param"]
        self.end = raw["end"]
        self.summary = raw

    def __repr__(self):
        return (f"BackwardBranch({self.param!r}, points={len(self.pt)}, "
                f"specials={[s['type'] for s in self.specials]})")

    def plot(self):
        """Stick fraction, smallest F_n and largest |multiplier| along the branch (stable
        solid, unstable dashed, special points marked): a matplotlib Figure."""
        plt = _pyplot()
        fig, axes = plt.subplots(3, 1, figsize=(8, 9), sharex=True)
        x = self.omega if self.param == "omega" else self.mu_o
        st = self.stable
        for ax, (y, label) in zip(axes, [
                (self.stick_fraction, "stick fraction of the period (non-dimensional)"),
                (self.f_n_min, "min F_n over the orbit (non-dimensional)"),
                (self.max_multiplier, "largest |multiplier| (non-dimensional)")]):
            ax.plot(_np.where(st, x, _np.nan), _np.where(st, y, _np.nan), "C0-",
                    label="stable")
            ax.plot(_np.where(~st, x, _np.nan), _np.where(~st, y, _np.nan), "C0--",
                    label="unstable")
            _special_marks(ax, x, y, self.type)
            ax.set_ylabel(label)
        axes[0].legend(fontsize="small")
        axes[-1].set_xlabel("Ω (non-dimensional)" if self.param == "omega"
                            else "μ₀ (non-dimensional)")
        fig.suptitle("Backward whirl of the rigid model (exact friction), continued")
        fig.tight_layout()
        return fig


def continue_backward_whirl(config=None, from_branch=None, **kwargs):
    """The backward-whirl cycle of the rigid model with exact friction continued in
    ``param`` ("omega", the default, or "mu_o") over ``range`` (A, B), from A towards B
    (``jeffcott continue backward-whirl``). Keywords: ``ds``, ``ds_max``, ``max_points``
    (default 400), every parameter, ``config`` (TOML file, as ``--config``).

    ``from_branch`` with ``at="PD"`` (the first period doubling) or ``at="PD:N"`` (the
    N-th): the doubled cycle (twice the turns) switched onto at a period doubling of an
    earlier branch, a :class:`BackwardBranch` returned by this function or a directory
    written by ``jeffcott continue backward-whirl`` (``--from-branch D --at PD``), whose
    parameters and ``param`` it takes; ``range`` gives the bounds and must contain the PD.
    Returns a :class:`BackwardBranch`.
    """
    kwargs = _with_config(config, kwargs, "continue_backward_whirl")
    _switch_source(from_branch, BackwardBranch, kwargs)
    text = _jeffcott.continue_backward_whirl(**kwargs)
    branch = BackwardBranch(_json.loads(text))
    branch._branch_text = text
    return branch


class BackwardCascade(_Columns):
    """The backward whirl's period-doubling cascade along one parameter, every PD switched
    at, and where stable cycles coexist (``jeffcott continue backward-whirl-cascade``).

    ``columns``: branches.csv's (``branch``, ``parent`` (-1 for the period-1 branch),
    ``turns``, then branch.csv's ``pt, omega, mu_o, type, motion, stable, period,
    stick_fraction, f_n_min, max_multiplier``), also attributes; ``branches``: each
    branch's summary (``branch``, ``parent``, ``switched_at``, ``generation``, ``turns``,
    ``end``, ``points``, ``special_points``); ``segments``: where each branch is stable
    (``branch``, ``turns``, ``from``, ``to``); ``coexistence``: the intervals where distinct
    stable cycles coexist (``from``, ``to``, ``turns``, ``segments``); ``failures``: the PDs
    not switched at, with the reason; ``summary``: the rest of cascade.json.
    """

    def __init__(self, raw):
        rows = raw.pop("rows")
        for r in rows:
            if r["parent"] is None:
                r["parent"] = -1
        self.columns = _table(rows, ["branch", "parent", "turns"] + _BRANCH_COLUMNS)
        self.branches = raw.pop("branches")
        self.segments = raw.pop("segments")
        self.coexistence = raw.pop("coexistence")
        raw.pop("coexistence_rows")
        self.failures = raw.pop("failures")
        self.param = raw["param"]
        self.summary = raw

    def __repr__(self):
        return (f"BackwardCascade({self.param!r}, branches={len(self.branches)}, "
                f"coexistence={[(c['from'], c['to'], c['turns']) for c in self.coexistence]})")

    def plot(self):
        """Smallest F_n along every branch (stable solid, unstable dashed), the coexistence
        intervals as black bars along the bottom: a matplotlib Figure."""
        plt = _pyplot()
        fig, ax = plt.subplots(figsize=(9, 5.5))
        x_all = self.omega if self.param == "omega" else self.mu_o
        for k, b in enumerate(self.branches):
            m = self.branch == b["branch"]
            x, y, st = x_all[m], self.f_n_min[m], self.stable[m]
            c = f"C{k % 10}"
            ax.plot(_np.where(st, x, _np.nan), _np.where(st, y, _np.nan), "-", color=c,
                    label=f"branch {b['branch']}: {b['turns']} turns")
            ax.plot(_np.where(~st, x, _np.nan), _np.where(~st, y, _np.nan), "--", color=c)
        y0 = _np.nanmin(self.f_n_min)
        for c in self.coexistence:
            ax.plot([c["from"], c["to"]], [y0, y0], "k-", lw=3)
        ax.set_xlabel("Ω (non-dimensional)" if self.param == "omega"
                      else "μ₀ (non-dimensional)")
        ax.set_ylabel("min F_n over the orbit (non-dimensional)")
        ax.legend(fontsize="small")
        ax.set_title("Backward whirl: the period-doubling cascade")
        fig.tight_layout()
        return fig


def continue_backward_whirl_cascade(config=None, **kwargs):
    """The period-1 backward-whirl branch over ``range`` (A, B) from the rolling start at A,
    the doubled branches switched onto at every period doubling down to ``depth``
    doublings (default 3), at most ``max_branches`` branches (default 16), and the
    intervals where distinct stable cycles coexist (``jeffcott continue
    backward-whirl-cascade``). Keywords: ``param``, ``ds``, ``ds_max``, ``max_points``,
    every parameter, ``config``. Returns a :class:`BackwardCascade`.
    """
    kwargs = _with_config(config, kwargs, "continue_backward_whirl_cascade")
    return BackwardCascade(_json.loads(_jeffcott.continue_backward_whirl_cascade(**kwargs)))


class BackwardCurves(_Columns):
    """Fig. 9's backward-whirl boundaries in (Omega, mu_o), continued in two parameters
    (``jeffcott continue backward-whirl-curves``).

    ``columns``: curves.csv's (``curve`` ("stick-onset" or "lift-off"), ``omega``,
    ``mu_o``, ``how``: "SS", "stability" or, below the lift-off curve's GS point,
    "grazing-sliding"), also attributes; ``curves``: curves.json's curves (each with its points,
    labels and ends); ``failures``: the curves that could not be continued, with the
    reason; ``summary``: the rest of curves.json.
    """

    def __init__(self, raw):
        self.curves = raw.pop("curves")
        pts = [p for c in self.curves for p in c["points"]]
        self.columns = _table(pts, ["curve", "omega", "mu_o", "how"])
        self.failures = raw.pop("failures")
        self.summary = raw

    def __repr__(self):
        return f"BackwardCurves(points={len(self.omega)}, failed={len(self.failures)})"

    def plot(self):
        """Both curves in the (Omega, mu_o) plane: a matplotlib Figure."""
        plt = _pyplot()
        fig, ax = plt.subplots(figsize=(7, 5.5))
        for name, color in [("stick-onset", "C0"), ("lift-off", "C1")]:
            m = self.curve == name
            if m.any():
                ax.plot(self.omega[m], self.mu_o[m], "-", color=color, label=name)
        ax.set_xlabel("Ω (non-dimensional)")
        ax.set_ylabel("μ₀ (non-dimensional)")
        ax.legend(fontsize="small")
        ax.set_title("Backward whirl: stick-onset and lift-off curves")
        fig.tight_layout()
        return fig


def _interval(name, v, top=None):
    """``--mu-o A:B`` / ``--omega A[:B]`` as on the command line (``A`` alone: up to
    ``top``), or a pair of numbers."""
    bad = ValueError(f"invalid --{name.replace('_', '-')} '{v}': expected A:B")
    if isinstance(v, str):
        parts = v.split(":")
        try:
            vals = [float(x) for x in parts]
        except ValueError:
            raise bad from None
        if len(vals) == 1 and top is not None:
            vals.append(top)
        if len(vals) != 2:
            raise bad
        return tuple(vals)
    if top is not None and _np.ndim(v) == 0:
        return (float(v), top)
    vals = [float(x) for x in _np.asarray(v, dtype=float).ravel()]
    if len(vals) != 2:
        raise bad
    return tuple(vals)


def continue_backward_whirl_curves(config=None, **kwargs):
    """Fig. 9's stick-onset and lift-off curves, each continued in (Omega, mu_o) from one
    located point until it leaves the box (``jeffcott continue backward-whirl-curves``).

    Keywords: ``mu_o`` (required): "A:B" as on the command line, or a pair; ``omega``:
    "A:B", "A" (up to 10) or a pair (default 0.1 to 10, Fig. 9's map); ``ds``,
    ``ds_max``, ``max_points`` (default 300); every other parameter; ``config`` (TOML
    file, as ``--config``). Returns a :class:`BackwardCurves`.
    """
    kwargs = _with_config(config, kwargs, "continue_backward_whirl_curves")
    if "mu_o" in kwargs:
        kwargs["mu_o"] = _interval("mu_o", kwargs["mu_o"])
    if "omega" in kwargs:
        kwargs["omega"] = _interval("omega", kwargs["omega"], top=10.0)
    return BackwardCurves(_json.loads(_jeffcott.continue_backward_whirl_curves(**kwargs)))
