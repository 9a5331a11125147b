"""Line plots for runs, continuation paths and the validation report (matplotlib, Agg).

Pure functions of arrays; each writes one PNG atomically and returns what it drew:

* :func:`plot_profiles` -- radial profiles (angle-averaged sigma_rr, sigma_tt, w(r),
  wrinkle amplitude A(r)) with reference curves (tension-field theory) dashed and
  vertical markers (contact line, L_I, L_O).
* :func:`plot_spectrum` -- azimuthal Fourier spectrum, dominant mode marked.
* :func:`plot_convergence` -- log-log error against h / DOFs with the fitted slope in
  the legend; returns the slopes.
* :func:`plot_path` -- continuation path: one panel per quantity against the parameter,
  markers where the wrinkle number changes.

Figures are built with ``matplotlib.figure.Figure`` (no pyplot state, any backend).
``size`` is the picture size in pixels. Non-finite input raises ``ValueError`` naming the
series (a NaN would silently drop out of a line plot).
"""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np

from fvkfem.io.fields import atomic_path, check_finite

__all__ = ["plot_profiles", "plot_spectrum", "plot_convergence", "plot_path", "loglog_slope"]

_DPI = 120.0
_COLORS = ("C0", "C3", "C2", "C1", "C4", "C5", "C6", "C7", "C8", "C9")


def _figure(size: tuple[int, int], nrows: int = 1, sharex: bool = False):
    from matplotlib.figure import Figure

    fig = Figure(figsize=(size[0] / _DPI, size[1] / _DPI), dpi=_DPI)
    axes = fig.subplots(nrows, 1, sharex=sharex, squeeze=False)[:, 0]
    return fig, axes


def _save(fig, png_path: str | os.PathLike) -> Path:
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    png_path = Path(png_path)
    FigureCanvasAgg(fig)
    fig.tight_layout()
    with atomic_path(png_path, ".png") as tmp:
        fig.savefig(tmp, format="png", dpi=_DPI)
    return png_path


def _vector(name: str, values: Any, n: int | None = None) -> np.ndarray:
    arr = check_finite(name, values)
    if arr.ndim != 1:
        raise ValueError(f"series {name!r} must be one-dimensional, got shape {arr.shape}")
    if n is not None and arr.size != n:
        raise ValueError(f"series {name!r} has {arr.size} values, the abscissa {n}")
    return arr


def _vlines(vlines: Any) -> list[tuple[float, str | None]]:
    """dict label -> x, or a sequence of x or (x, label)."""
    if vlines is None:
        return []
    if isinstance(vlines, Mapping):
        items = [(v, k) for k, v in vlines.items()]
    else:
        items = [(v if isinstance(v, (tuple, list)) else (v, None)) for v in vlines]
    out = []
    for x, lab in items:
        if x is None:  # e.g. L_O of an unwrinkled state: nothing to mark
            continue
        out.append((float(check_finite(f"vline {lab or x}", x)), None if lab is None else str(lab)))
    return out


def _draw_vlines(ax, vl) -> None:
    styles = (":", "-.", "--")
    for i, (x, lab) in enumerate(vl):
        ax.axvline(x, color="0.45", ls=styles[i % len(styles)], lw=1.0, label=lab)


def _positive_for_log(name: str, y: np.ndarray) -> np.ndarray:
    if np.all(y <= 0):
        raise ValueError(f"series {name!r} has no positive value to draw on a log axis")
    return np.where(y > 0, y, np.nan)


def plot_profiles(png_path: str | os.PathLike, r: Any, series: Mapping[str, Any], *,
                  reference: Mapping[str, tuple[Any, Any]] | None = None,
                  xlabel: str = "r [m]", ylabel: str = "", vlines: Any = None,
                  logy: bool = False, logx: bool = False, title: str | None = None,
                  size: tuple[int, int] = (960, 720)) -> Path:
    """Radial profiles: ``series`` (label -> values on ``r``; a value may also be its own
    ``(r_i, y_i)`` pair) as solid lines with markers, ``reference`` (label -> (r, y), e.g.
    tension-field theory) as dashed lines, ``vlines`` (dict label -> r, or a sequence of
    r or (r, label); None entries are skipped) as vertical markers.

    With ``logy`` non-positive values are left out of the line (and a series with none
    positive is an error). Returns the path written.
    """
    if not series and not reference:
        raise ValueError("plot_profiles: nothing to plot (no series, no reference)")
    r = _vector("r", r)
    fig, (ax,) = _figure(size)
    for i, (lab, val) in enumerate(series.items()):
        if isinstance(val, tuple) and len(val) == 2:
            x = _vector(f"{lab} (r)", val[0])
            y = _vector(str(lab), val[1], x.size)
        else:
            x, y = r, _vector(str(lab), val, r.size)
        if logy:
            y = _positive_for_log(str(lab), y)
        ax.plot(x, y, "-", color=_COLORS[i % len(_COLORS)], lw=1.6,
                marker="o" if x.size <= 40 else None, ms=3, label=str(lab))
    for i, (lab, (xr, yr)) in enumerate((reference or {}).items()):
        x = _vector(f"{lab} (r)", xr)
        y = _vector(str(lab), yr, x.size)
        if logy:
            y = _positive_for_log(str(lab), y)
        ax.plot(x, y, "--", color="k" if i == 0 else _COLORS[(i + 5) % len(_COLORS)],
                lw=1.2, label=str(lab))
    _draw_vlines(ax, _vlines(vlines))
    if logy:
        ax.set_yscale("log")
    if logx:
        ax.set_xscale("log")
    elif not logy:
        ax.axhline(0.0, color="0.8", lw=0.8, zorder=0)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    if title:
        ax.set_title(title)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8, loc="best")
    return _save(fig, png_path)


def plot_spectrum(png_path: str | os.PathLike, modes: Any, power: Any, *,
                  title: str | None = None, xlabel: str = "azimuthal wavenumber m",
                  ylabel: str = "power", logy: bool = True, mark: int | None | str = "auto",
                  size: tuple[int, int] = (960, 600)) -> Path:
    """Azimuthal spectrum as a stem plot. ``mark``: the mode to highlight (``'auto'``: the
    largest power among m >= 1; None: none). Returns the path written."""
    m = _vector("modes", modes)
    p = _vector("power", power, m.size)
    if np.any(p < 0):
        raise ValueError("series 'power' has negative values")
    fig, (ax,) = _figure(size)
    floor = None
    if logy:
        pos = p[p > 0]
        if pos.size == 0:
            raise ValueError("series 'power' has no positive value to draw on a log axis")
        floor = pos.min() * 0.1
        ax.set_yscale("log")
    base = floor if floor is not None else 0.0
    ax.vlines(m, base, np.where(p > 0, p, base) if logy else p, color="C0", lw=1.2)
    ax.plot(m, np.where(p > 0, p, np.nan) if logy else p, "o", color="C0", ms=3)
    if isinstance(mark, str):
        if mark != "auto":
            raise ValueError(f"mark must be 'auto', a mode or None, got {mark!r}")
        sel = m >= 1
        mark = int(m[sel][np.argmax(p[sel])]) if sel.any() and p[sel].max() > 0 else None
    if mark is not None:
        k = int(np.argmin(np.abs(m - mark)))
        ax.plot([m[k]], [p[k]], "o", color="C3", ms=8, mfc="none", mew=1.8, label=f"m = {int(m[k])}")
        ax.legend(fontsize=9)
    if logy:
        ax.set_ylim(bottom=base)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    if title:
        ax.set_title(title)
    ax.grid(True, alpha=0.3)
    return _save(fig, png_path)


def loglog_slope(x: Any, y: Any) -> tuple[float, float]:
    """Least-squares fit log y = log C + s log x; returns (s, C). Needs >= 2 points > 0."""
    x = np.asarray(x, float)
    y = np.asarray(y, float)
    ok = (x > 0) & (y > 0) & np.isfinite(x) & np.isfinite(y)
    if ok.sum() < 2:
        raise ValueError("a log-log fit needs at least two positive points")
    s, lc = np.polyfit(np.log(x[ok]), np.log(y[ok]), 1)
    return float(s), float(math.exp(lc))


def plot_convergence(png_path: str | os.PathLike, x: Any, y: Any, fit: Any = None,
                     labels: str | Sequence[str] | None = None, *, xlabel: str = "h",
                     ylabel: str = "error", title: str | None = None,
                     expected_slope: float | None = None,
                     size: tuple[int, int] = (900, 720)) -> dict[str, tuple[float, float]]:
    """Log-log convergence plot; returns ``{label: (slope, prefactor)}`` of the fits.

    ``y`` is one series, a list of series, or a dict label -> series, all on ``x``.
    ``fit``: None (no fit), True (fit all points), or ``(x_lo, x_hi)`` (fit only points
    in that range, e.g. the asymptotic regime); the fitted slope is in the legend and the
    fitted line is drawn over the fitted range. ``expected_slope`` adds a dotted
    reference line of that slope through the first series' point at the smallest x.
    """
    x = _vector("x", x)
    if np.any(x <= 0):
        raise ValueError("series 'x' must be positive on a log axis")
    if isinstance(y, Mapping):
        ys = {str(k): v for k, v in y.items()}
    else:
        arr = np.asarray(y, dtype=float)
        if arr.ndim == 1:
            arr = arr[None, :]
        if labels is None:
            labels = [ylabel or "error"] if arr.shape[0] == 1 else [f"series {i}" for i in range(arr.shape[0])]
        elif isinstance(labels, str):
            labels = [labels]
        if len(labels) != arr.shape[0]:
            raise ValueError(f"{len(labels)} labels for {arr.shape[0]} series")
        ys = dict(zip(labels, arr))
    fig, (ax,) = _figure(size)
    slopes: dict[str, tuple[float, float]] = {}
    for i, (lab, yv) in enumerate(ys.items()):
        yv = _vector(lab, yv, x.size)
        col = _COLORS[i % len(_COLORS)]
        yplot = _positive_for_log(lab, yv)
        text = lab
        if fit is not None and fit is not False:
            sel = np.ones(x.size, bool) if fit is True else (x >= min(fit)) & (x <= max(fit))
            s, c = loglog_slope(x[sel], yv[sel])
            slopes[lab] = (s, c)
            xf = np.geomspace(x[sel].min(), x[sel].max(), 50)
            ax.plot(xf, c * xf**s, "--", color=col, lw=1.0)
            text = f"{lab} (slope {s:.2f})"
        ax.plot(x, yplot, "o-", color=col, ms=4, lw=1.4, label=text)
    if expected_slope is not None:
        y0 = np.asarray(next(iter(ys.values())), float)
        k = int(np.argmin(x))
        xr = np.geomspace(x.min(), x.max(), 20)
        ax.plot(xr, y0[k] * (xr / x[k]) ** expected_slope, ":", color="0.4",
                label=f"slope {expected_slope:g}")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    if title:
        ax.set_title(title)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    _save(fig, png_path)
    return slopes


def _is_integer_series(v: np.ndarray) -> bool:
    return v.size > 0 and bool(np.all(v == np.round(v)))


def plot_path(png_path: str | os.PathLike, param: Any, values: Mapping[str, Any] | Sequence[Any],
              labels: Sequence[str] | None = None, *, xlabel: str = r"bendability $\epsilon^{-1}$",
              logx: bool = True, logy: Sequence[str] | bool = False,
              mark_changes: str | None | bool = "auto", title: str | None = None,
              size: tuple[int, int] = (960, 0)) -> list[float]:
    """Continuation path: one panel per quantity (``values``: dict label -> series, or a
    list of series with ``labels``) against ``param``, sharing the x axis.

    ``mark_changes``: the label of an integer series (the wrinkle number) whose changes
    get a dotted vertical line through every panel (annotated ``a→b`` when there are at
    most 10 changes); ``'auto'`` takes the
    first all-integer series; None/False marks nothing. ``logy``: True or the labels to
    draw on a log axis. ``size`` height 0 means 300 px per panel. Returns the parameter
    values where the marked series changes (midpoint between the two steps).
    """
    p = _vector("param", param)
    if isinstance(values, Mapping):
        vals = {str(k): v for k, v in values.items()}
    else:
        if labels is None or len(labels) != len(values):
            raise ValueError("plot_path: give one label per series")
        vals = dict(zip([str(s) for s in labels], values))
    if not vals:
        raise ValueError("plot_path: nothing to plot")
    arrays = {k: _vector(k, v, p.size) for k, v in vals.items()}
    if logx and np.any(p <= 0):
        raise ValueError("series 'param' must be positive on a log axis")
    if mark_changes == "auto":
        mark_changes = next((k for k, v in arrays.items() if _is_integer_series(v)), None)
    elif mark_changes is True:
        raise ValueError("mark_changes must be 'auto', a series label or None")
    if mark_changes and mark_changes not in arrays:
        raise ValueError(f"mark_changes={mark_changes!r} is not one of {list(arrays)}")
    changes: list[tuple[float, float, float]] = []
    if mark_changes:
        mv = arrays[mark_changes]
        for i in np.nonzero(np.diff(mv) != 0)[0]:
            xm = math.sqrt(p[i] * p[i + 1]) if logx else 0.5 * (p[i] + p[i + 1])
            changes.append((xm, mv[i], mv[i + 1]))
    n = len(arrays)
    W, H = int(size[0]), int(size[1]) or 120 + 300 * n
    fig, axes = _figure((W, H), nrows=n, sharex=True)
    log_labels = set(arrays) if logy is True else set(logy or ())
    for i, (ax, (lab, v)) in enumerate(zip(axes, arrays.items())):
        col = _COLORS[i % len(_COLORS)]
        is_int = _is_integer_series(v)
        ax.plot(p, _positive_for_log(lab, v) if lab in log_labels else v,
                drawstyle="steps-mid" if is_int and lab == mark_changes else "default",
                color=col, lw=1.4, marker="o", ms=3)
        if lab in log_labels:
            ax.set_yscale("log")
        ax.set_ylabel(lab)
        ax.grid(True, alpha=0.3)
        for j, (xm, a, b) in enumerate(changes):
            ax.axvline(xm, color="0.55", ls=":", lw=0.9)
            if i == 0 and len(changes) <= 10:  # more labels than that only clutter
                ax.annotate(f"{a:g}→{b:g}", (xm, 1.0), xycoords=("data", "axes fraction"),
                            xytext=(2, -10 - 9 * (j % 2)), textcoords="offset points", fontsize=7,
                            color="0.3")
    if logx:
        axes[-1].set_xscale("log")
    axes[-1].set_xlabel(xlabel)
    if title:
        axes[0].set_title(title)
    _save(fig, png_path)
    return [c[0] for c in changes]
