"""Progress of a run a person can follow: an observer of the run's solver context.

* continuation steps: ``step k of ~n, <parameter> = v (f % of the range), ETA`` after
  every converged step — the fraction is measured in the path's own spacing (log or
  linear) from its start to its stop, the ETA extrapolates the time per fraction so far;
* Newton and energy-descent solves that take longer than ``slow_after`` seconds: a line
  per iteration after that (|R| and the elapsed time), so a long single solve is not
  silent;
* on a terminal the continuation is also a progress bar (tqdm, on stderr); in logs and
  CI (no terminal) only the plain lines, which go to ``run.log`` as well.

``fvkfem run --quiet`` and the runs of a study print nothing; the plain lines still go
to their ``run.log`` (so a scan point can be followed with ``tail -f``).
"""

from __future__ import annotations

import math
import sys
import time
from typing import Any, Callable

from fvkfem.numerics.context import Observer


class Progress(Observer):
    """Prints the progress of continuation steps and long solves (module docstring).

    ``log``: where plain lines go (the run's log: file and console). ``path(...)`` tells
    it the range of the continuation the run follows.
    """

    def __init__(self, log: Callable[[str], None], *, slow_after: float = 5.0,
                 bar: bool | None = None):
        self.log = log
        self.slow_after = float(slow_after)
        self.bar_wanted = sys.stderr.isatty() if bar is None else bool(bar)
        self._bar: Any = None
        self._range: tuple[str, float, float, bool, Callable[[Any], float]] | None = None
        self._t_path: float | None = None
        self._k = 0
        self._solve_t0: dict[str, float] = {}
        self._last_line = 0.0

    # ------------------------------------------------------------------ configuration
    def path(self, name: str, start: float, stop: float, log_spacing: bool,
             value: Callable[[Any], float]) -> None:
        """The continuation to follow: parameter ``name`` from ``start`` to ``stop``;
        ``value(step)`` reads a step's parameter value (same units as start/stop)."""
        self._range = (name, float(start), float(stop), bool(log_spacing), value)
        self._t_path, self._k = time.perf_counter(), 0

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()
            self._bar = None

    # ------------------------------------------------------------------ observer hooks
    def on_iteration(self, solver: str, iteration: int, info: dict) -> None:
        now = time.perf_counter()
        if iteration == 0:
            self._solve_t0[solver] = now
            return
        t0 = self._solve_t0.get(solver)
        if t0 is None or now - t0 < self.slow_after:
            return
        res = info.get("residual")
        self._line(f"  {solver}: iteration {iteration}"
                   + (f", |R| = {res:.3e}" if res is not None else "")
                   + f" ({now - t0:.0f} s in this solve)")

    def on_step(self, step: Any, x: Any, state: Any) -> None:
        if self._range is None or state is None:
            return
        name, a, b, logs, value = self._range
        v = float(value(step))
        self._k += 1
        f = self._fraction(a, b, v, logs)
        elapsed = time.perf_counter() - (self._t_path or time.perf_counter())
        eta = elapsed * (1.0 - f) / f if 0.0 < f < 1.0 else 0.0
        n_est = max(self._k, round(self._k / f)) if f > 0 else None
        text = (f"step {self._k}" + (f" of ~{n_est}" if n_est else "")
                + f", {name} = {v:.5g} ({100 * f:.0f} % of {a:.4g} -> {b:.4g})"
                + (f", ETA {_duration(eta)}" if 0.0 < f < 1.0 else ""))
        if self.bar_wanted:
            self._update_bar(f, text)
        self.log(f"progress: {text}")

    # ------------------------------------------------------------------ helpers
    @staticmethod
    def _fraction(a: float, b: float, v: float, logs: bool) -> float:
        if logs and a > 0 and b > 0 and v > 0:
            span = math.log(b / a)
            f = math.log(v / a) / span if span else 1.0
        else:
            f = (v - a) / (b - a) if b != a else 1.0
        return min(max(f, 0.0), 1.0)

    def _update_bar(self, f: float, text: str) -> None:
        try:
            from tqdm import tqdm   # a terminal only: the bar library stays off the import path
        except ImportError:         # pragma: no cover - tqdm is a dependency
            self.bar_wanted = False
            return
        if self._bar is None:
            self._bar = tqdm(total=1000, file=sys.stderr, leave=False,
                             bar_format="{l_bar}{bar}| {postfix}")
        self._bar.n = int(1000 * f)
        self._bar.set_postfix_str(text, refresh=True)

    def _line(self, text: str) -> None:
        now = time.perf_counter()
        if now - self._last_line >= 1.0:      # at most a line a second
            self._last_line = now
            self.log(text)


def _duration(seconds: float) -> str:
    if seconds < 90:
        return f"{seconds:.0f} s"
    if seconds < 5400:
        return f"{seconds / 60:.1f} min"
    return f"{seconds / 3600:.1f} h"
