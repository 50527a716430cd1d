"""``jeffcott.basins``: basins of attraction over a plane of initial states
(``jeffcott basins``, docs/basins.md)."""

import json as _json

import numpy as _np

from . import _jeffcott
from . import _Columns, _pyplot, _with_config
from ._map import _words

# The grid keywords, one per state component (full: x, y, theta, dx, dy, dtheta; rigid:
# gamma, theta, dgamma, dtheta), as the command line's --x, --dy, ...
GRID_KEYWORDS = ("x", "y", "theta", "dx", "dy", "dtheta", "gamma", "dgamma")

# The command line's colours of the attractors (its basins.png), in its legend's order.
_FILL = {
    "free-whirl": (158, 202, 225),
    "forward-whirl": (253, 174, 107),
    "backward-whirl": (239, 120, 120),
    "rub": (255, 237, 111),
    "lift-off": (189, 189, 189),
    "cycle": (161, 217, 155),
    "equilibrium": (188, 128, 189),
    "unsettled": (255, 255, 255),
    "error": (0, 0, 0),
}

_LABEL = {
    "x": "x (units of the clearance δ)",
    "y": "y (units of the clearance δ)",
    "theta": "θ (rad)",
    "gamma": "γ (rad)",
    "dx": "x' (units of δ ω_b)",
    "dy": "y' (units of δ ω_b)",
    "dtheta": "θ' (units of ω_b)",
    "dgamma": "γ' (units of ω_b)",
}


class Basins(_Columns):
    """The basins of a plane of initial states (``jeffcott basins``).

    ``axes``: the plane's two components, e.g. ``("x", "dy")``; ``a``, ``b``: their grid
    values (1-D float arrays; the first varies fastest in basins.csv). ``columns``:
    basins.csv's columns in its order, each a 2-D array of shape ``(len(b), len(a))``
    (``[j, i]`` is the cell ``(a[i], b[j])``), also attributes: the cell's coordinates
    (named by the components), ``attractor`` (str: ``free-whirl``, ``forward-whirl``,
    ``backward-whirl``, ``rub``, ``lift-off``, ``cycle``, ``equilibrium``,
    ``unsettled``, or ``error`` for a failed cell), ``t_settle``, ``t_end``, ``rule``
    (str), ``whirl_ratio``, ``contact_fraction``, ``stick_fraction``, ``rho_min``,
    ``rho_max``, ``windows``, ``steps``, ``end_<component>`` (the state at ``t_end``),
    ``error`` (str, the message of a failed cell); the numbers are float, NaN where
    basins.csv's field is empty. ``summary``: basins.json's keys (``model``,
    ``parameters``, ``plane``, ``settings``, ``window_length``, ``counts``,
    ``fractions``, ``t_settle`` (median and max per attractor), ``failures``,
    ``threads``, ``wall_time_s``) but the command line's ``sweep`` and
    ``attractor_cells``; ``counts``, ``fractions`` from it.
    """

    def __init__(self, raw):
        self.axes = tuple(raw["axes"])
        self.a = raw["a"]
        self.b = raw["b"]
        shape = (len(self.b), len(self.a))
        words = {k: _words(v, shape) for k, v in raw["words"].items()}
        nums = raw["columns"]
        self.columns = {n: (words[n] if n in words else nums[n]) for n in raw["names"]}
        self.summary = _json.loads(raw["summary"])
        self.model = self.summary["model"]
        self.counts = self.summary["counts"]
        self.fractions = self.summary["fractions"]
        self._plane = raw["plane"]

    def __getstate__(self):
        # Pickled without the native problem (which draws the attractors in .plot()).
        return {**self.__dict__, "_plane": None}

    def __repr__(self):
        reached = {k: v for k, v in self.counts.items() if v}
        return (
            f"Basins(model={self.model!r}, plane={self.axes!r}, "
            f"{len(self.a)} x {len(self.b)}, counts={reached})"
        )

    def plot(self, traces=True):
        """The attractor of every cell as coloured cells (the command line's colours and
        legend) and, with ``traces``, one window of each attractor reached (from the end
        state of its first cell, projected on the plane; a black dot at drive phase 0,
        where the attractor lies among the plane's initial states): a matplotlib Figure."""
        plt = _pyplot()
        from matplotlib.colors import ListedColormap
        from matplotlib.patches import Patch

        names = list(_FILL)
        code = _np.vectorize(names.index)(self.attractor)
        cmap = ListedColormap([tuple(c / 255 for c in _FILL[n]) for n in names])
        fig, ax = plt.subplots(figsize=(9, 6))
        ax.pcolormesh(self.a, self.b, code, cmap=cmap, shading="nearest",
                      vmin=-0.5, vmax=len(names) - 0.5)
        handles = [Patch(facecolor=cmap(i), edgecolor="0.5", label=n)
                   for i, n in enumerate(names) if self.counts.get(n)]
        if traces and self._plane is not None:
            names_end = [c for c in self.columns if c.startswith("end_")]
            flat = self.attractor.ravel()
            for n in names:
                if n in ("lift-off", "unsettled", "error") or n not in flat:
                    continue
                k = int(_np.argmax(flat == n))
                state = [float(self.columns[c].ravel()[k]) for c in names_end]
                try:
                    u, v = self._plane.trace(state)
                except RuntimeError:
                    continue
                dark = tuple(int(c * 0.45) / 255 for c in _FILL[n])
                ax.plot(u, v, color=dark, lw=1, label=f"{n}: one window of it, projected")
                ax.plot(u[:1], v[:1], "k.", ms=8)
            handles += ax.get_legend_handles_labels()[0]
        if len(self.a) > 1:
            ax.set_xlim(self.a.min(), self.a.max())
        if len(self.b) > 1:
            ax.set_ylim(self.b.min(), self.b.max())
        ax.set_xlabel(_LABEL.get(self.axes[0], self.axes[0]))
        ax.set_ylabel(_LABEL.get(self.axes[1], self.axes[1]))
        ax.legend(handles=handles, fontsize="small", loc="upper right")
        p = self.summary["parameters"]
        ax.set_title(
            f"Basins of attraction, {self.model} model: μ₀ = {p['mu_o']}, Ω = {p['omega']}, "
            f"ζ_t = {p['zeta_t']}")
        fig.tight_layout()
        return fig


def basins(plane, config=None, **kwargs):
    """Basins of attraction over a plane of initial states (``jeffcott basins``).

    ``plane``: the two state components on the axes, ``"x,dy"`` or ``("x", "dy")``
    (full model: ``x, y, theta, dx, dy, dtheta``; rigid: ``gamma, theta, dgamma,
    dtheta``). Keywords (defaults as the command line's): the grid of each component of
    the plane, named by it (``x=(A, B, N)`` or ``x="A:B:N"``: N values from A to B
    inclusive; default ``x``, ``y`` (-1.5, 1.5, 51), ``dx``, ``dy`` (-25, 25, 51),
    ``theta`` (-0.5, 0.5, 51), ``dtheta`` (-5, 5, 51), ``gamma`` (-3.1416, 3.1416, 51),
    ``dgamma`` (-30, 30, 51)); ``model`` ("full", the default, or "rigid"); ``state`` (the
    whole state, the plane's two replaced; default the model's default start); the
    settling rules ``t_max``, ``window_periods``, ``confirm``, ``sig_tol``,
    ``strobe_tol``; ``rtol``, ``atol`` (default 1e-6, 1e-8), ``method``, ``stick_tol``,
    ``max_steps``; every parameter; ``config`` (a TOML file of parameter keys, as
    ``--config``). Bad input raises ``ValueError`` with the command line's message; a
    cell that fails is an ``error`` cell (its message in ``error``), as a failure row.
    Uses every core; Ctrl-C interrupts it (KeyboardInterrupt). Returns a
    :class:`Basins`.
    """
    kwargs = _with_config(config, kwargs, "basins")
    if not isinstance(plane, str):
        plane = ",".join(plane)
    for k in GRID_KEYWORDS:
        v = kwargs.get(k)
        if v is not None and not isinstance(v, str):
            kwargs[k] = tuple(v)
    if kwargs.get("state") is not None:
        kwargs["state"] = [float(v) for v in kwargs["state"]]
    return Basins(_jeffcott.basins(plane=plane, **kwargs))
