"""``jeffcott.map``: steady-state maps over an (Omega, mu_o) grid (``jeffcott map``)."""

import json as _json

import numpy as _np

from . import _jeffcott
from . import _pyplot, _with_config

MAP_KINDS = ("forward-whirl", "forward-whirl-torsion", "backward-whirl-bound", "backward-whirl")


def _words(coded, shape):
    """A column of words from the native module's (codes, labels): a 2-D numpy str array,
    built by indexing the few distinct labels with the cells' codes (no str per cell)."""
    codes, labels = coded
    return _np.asarray(labels if labels else [""], dtype=str)[codes].reshape(shape)


class Map:
    """A map (``jeffcott map KIND``) over ``omega`` x ``mu_o``.

    ``omega``, ``mu_o``: the axes (1-D float arrays); ``region``: 2-D numpy array of str,
    shape ``(len(mu_o), len(omega))`` (row j is ``mu_o[j]``); ``columns``: map.csv's numeric
    columns, name to 2-D float array of that shape (NaN where a cell has no value);
    ``text_columns``: its other word columns; ``error``: the error message of each cell
    (empty for a good one); ``curves``: the boundary curves of curves.csv, name to an
    ``(n, 2)`` array of (Omega, mu_o) points; ``counts``: cells per region;
    ``log_omega``: whether ``plot()`` draws Omega on a log axis. With
    ``coexistence=True`` (backward-whirl): ``coexistence``, the continued rows (``mu_o``,
    ``range``, ``intervals`` with ``from``, ``to``, ``turns``, ``segments``, ``branches``,
    ``failures``), and ``coexisting``, a 2-D bool array of the cells inside an interval;
    otherwise both None.
    """

    def __init__(self, kind, raw):
        self.kind = kind
        self.omega = raw["omega"]
        self.mu_o = raw["mu_o"]
        self._shape = (len(self.mu_o), len(self.omega))
        self.region = _words(raw["region"], self._shape)
        self.curves = raw["curves"]
        self.counts = raw["counts"]
        self.failure_count = raw["failure_count"]
        self.wall_time_s = raw["wall_time_s"]
        if "coexistence" in raw:
            self.coexistence = _json.loads(raw["coexistence"])
            self.coexisting = _np.asarray(raw["coexisting"], dtype=bool).reshape(self._shape)
        else:
            self.coexistence = self.coexisting = None
        # map.csv's other columns stay typed in Rust until first asked for (one pass over
        # the cells builds them all): a map is often only looked at through its regions.
        self._cells = raw["cells"]
        self._built = None

    def _build(self):
        if self._built is None:
            cols, text, error = self._cells.columns()
            self._built = (
                cols,
                {k: _words(v, self._shape) for k, v in text.items()},
                _words(error, self._shape),
            )
        return self._built

    def __getstate__(self):
        # Pickled with its columns built (the native cells do not pickle).
        self._build()
        return {**self.__dict__, "_cells": None}

    @property
    def columns(self):
        """map.csv's numeric columns: name to 2-D float array, shape ``(len(mu_o),
        len(omega))`` (NaN where a cell has no value)."""
        return self._build()[0]

    @property
    def text_columns(self):
        """map.csv's other word columns (``lc_status``, ...): name to 2-D str array."""
        return self._build()[1]

    @property
    def error(self):
        """The error message of each cell (empty for a good one): 2-D str array."""
        return self._build()[2]

    def __repr__(self):
        return f"Map({self.kind!r}, {self.region.shape[0]} x {self.region.shape[1]}, counts={self.counts})"

    @property
    def log_omega(self):
        """Whether ``plot`` draws Omega on a log axis, as the command line does: for the
        backward-whirl map (Fig. 9) and for any positive Omega axis in equal ratios (the
        command line's ``A:B:N:log``, ``numpy.geomspace``)."""
        w = _np.asarray(self.omega, dtype=float)
        if len(w) < 2 or not w.min() > 0:
            return False
        if self.kind == "backward-whirl":
            return True
        steps = _np.diff(_np.log(w))
        return len(w) > 2 and bool(_np.allclose(steps, steps[0], rtol=1e-9, atol=0))

    def plot(self):
        """The regions as coloured cells, with the boundary curves: a matplotlib Figure
        (Omega on a log axis where :attr:`log_omega`)."""
        plt = _pyplot()
        from matplotlib.colors import ListedColormap

        names = sorted(set(self.region.flat))
        code = _np.vectorize({n: i for i, n in enumerate(names)}.get)(self.region)
        fig, ax = plt.subplots(figsize=(8, 5.5))
        cmap = ListedColormap(plt.get_cmap("tab20").colors[: max(len(names), 1)])
        mesh = ax.pcolormesh(self.omega, self.mu_o, code, cmap=cmap, shading="nearest",
                             vmin=-0.5, vmax=len(names) - 0.5)
        cb = fig.colorbar(mesh, ax=ax, ticks=range(len(names)))
        cb.ax.set_yticklabels(names)
        for name, pts in self.curves.items():
            if len(pts):
                ax.plot(pts[:, 0], pts[:, 1], "k.", ms=1.5)
        if self.coexisting is not None and self.coexisting.any():
            jj, ii = _np.nonzero(self.coexisting)
            ax.plot(self.omega[ii], self.mu_o[jj], "s", mfc="none", mec="m", ms=6,
                    label="two stable cycles coexist")
            ax.legend(fontsize="small")
        if self.log_omega:
            ax.set_xscale("log")
        ax.set_xlim(self.omega.min(), self.omega.max())
        ax.set_ylim(self.mu_o.min(), self.mu_o.max())
        ax.set_xlabel("Ω (non-dimensional)")
        ax.set_ylabel("μ₀ (non-dimensional)")
        ax.set_title(self.kind)
        fig.tight_layout()
        return fig


def map(kind, omega, mu_o, config=None, **params):  # noqa: A001 - the issue's name
    """A steady-state map (``jeffcott map KIND``) over the given axes, in memory.

    ``kind``: one of :data:`MAP_KINDS`; ``omega``, ``mu_o``: 1-D sequences of floats,
    strictly ascending. Keywords: every parameter option (``friction``, ``zeta_t``, ...);
    ``config``: a TOML file with parameter keys, as ``--config`` (keywords override it);
    ``stick_tol``, ``section``, ``method``, ``rtol``, ``atol``, ``cycle_tol``,
    ``transient``, ``t_max``, ``max_period``, ``no_shooting`` (backward-whirl);
    ``no_limit_cycles``, ``no_compliant``, ``lc_method`` ("continuation", the default, or
    "simulate"), ``lc_perturbation``, ``lc_growth_lengths``, ``lc_t_max``, ``lc_rtol``,
    ``lc_literal_start``,
    ``max_steps`` (forward-whirl-torsion); ``bartha_mass``, ``mass_ratio`` (backward
    kinds); ``coexistence`` (backward-whirl, as ``--coexistence``: each row's
    period-doubling cascade after the cells). Uses every core; Ctrl-C interrupts it (KeyboardInterrupt). Returns a
    :class:`Map`.
    """
    params = _with_config(config, params, "map")
    omega = [float(v) for v in _np.asarray(omega, dtype=float).ravel()]
    mu_o = [float(v) for v in _np.asarray(mu_o, dtype=float).ravel()]
    return Map(kind, _jeffcott.map(kind, omega=omega, mu_o=mu_o, **params))
