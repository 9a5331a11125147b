"""The energetically preferred wrinkle number N* of a centred drop or an annulus.

A wrinkled state with m wrinkles lives on a cyclic sector of 360°/m. For each sampled m
the case runs on that sector, reached by continuation in bendability from ε⁻¹_start
(below the onset of every m, :func:`fvkfem.studies.onset.plan`) to the case's ε⁻¹: onset,
branch switch along the sector's m, the wrinkled branch followed, and at the end the
axisymmetric state solved on the same mesh. The energy gain of wrinkling per full sheet,

    ΔE(m) = (E_wrinkled − E_axisymmetric) · m      (the sector is 1/m of the sheet),

is minimal at the preferred number. The m are sampled on the geometric chain
m_k = round(m0 · r^k) (r = 1.25; m0 = the plan's estimate: the critical m at the onset
scaled by (ε⁻¹/ε⁻¹_onset)^{1/4}), starting with k = −1, 0, 1 and walking away from the
end that holds the minimum until it is interior (bracketed); N* is the vertex of the
parabola through the minimum and its two chain neighbours in ln m. A sector that does not
wrinkle has ΔE = 0; a failed run is left out (its row says why). On several workers a
walking round adds two chain points, and a worker left free while the round's slowest run
still goes on starts the next chain point early once the finished runs already fix the
walk's direction and the answer is that of waiting (ΔE unimodal in m:
:meth:`Scan._speculate`). Which sectors a scan runs can still depend on the order its runs
finish in (the walk adds two points per round on several workers); N* is bracketed by the
same rule either way.

When the case has a continuation section, the branch born at the onset (critical m of the
1D stability at the bisected onset) is followed on its own sector too: the path-followed
number, which far past the onset differs from N* (the pattern does not re-select its
wavelength along a path). ``refinement_check``: the bracket is repeated on meshes
``factor`` times finer, from m0 = round(N*).

Outputs in DIR: ``summary.json`` (``preferred_number``, ``scan``, ``bracketed``,
``path_followed``, ``refinement_check``, the onset plan, and the contract keys of the
state at N*), ``delta_energy.png``, ``points/m###/`` (one ordinary run folder per m) and
``state/`` (a copy of the run folder at m = round(N*)).
"""

from __future__ import annotations

import copy
import math
import shutil
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any, Callable

import numpy as np
import yaml

from fvkfem.io.provenance import describe
from fvkfem.io.results import write_json

from .executor import drive
from .runs import RunTask
from .sector import point_record

#: contract keys of a run summary copied from the state at N* into the scan's summary
STATE_KEYS = ("converged", "dofs", "newton_iterations", "center_deflection", "T_I", "T_O",
              "phi", "phi_method", "wrinkles", "theory", "drops", "hoop_stress",
              "stress_extent", "errors", "sector_deg", "element", "mesh", "scene")


@dataclass(frozen=True)
class ScanOptions:
    """How a scan samples m (module docstring) and what it adds."""

    ratio: float = 1.25
    max_points: int = 9            # chain points at most
    m0: int | None = None
    refinement_check: float | None = None   # factor (e.g. 1.4), None: not asked
    allow_coarse: bool = False
    fresh: bool = False
    ahead: int = 1                 # chain points added per walking round
    speculate: int = 0             # slots: a free one runs the next chain point early
    state: bool = True             # run (or copy) the state at N*
    path_followed: bool = True


def chain_m(m0: int, ratio: float, k: int) -> int | None:
    """m_k of the geometric chain: strictly increasing in k, ≥ 3 (None below 3)."""
    if k == 0:
        return int(m0)
    if k > 0:
        prev = chain_m(m0, ratio, k - 1)
        return max(int(round(m0 * ratio**k)), prev + 1)
    nxt = chain_m(m0, ratio, k + 1)
    if nxt is None:
        return None
    m = min(int(round(m0 * ratio**k)), nxt - 1)
    return m if m >= 3 else None


def parabola_vertex(ms: list[int], dE: list[float]) -> float | None:
    """Vertex of the parabola through three (ln m, ΔE) points (None unless convex)."""
    x = np.log(np.asarray(ms, float))
    a, b, _ = np.polyfit(x, np.asarray(dE, float), 2)
    return float(np.exp(-b / (2 * a))) if a > 0 else None


def point_row(m: int, summary: dict[str, Any], roles: list[str]) -> dict[str, Any]:
    """One row of the scan: ΔE per full sheet [J] and the point's measurements (SI)."""
    rec = point_record(summary)
    sc = summary.get("scene") or {}
    unit = float(sc["Y"]) * float(sc["length_scale"]) ** 2 if sc.get("Y") else None
    dE = rec["dE_full"] if rec["switched"] else (0.0 if rec["status"] == "ok" else None)
    rel = (rec["dE_full"] / abs(rec["E_axisym_full"])
           if rec["switched"] and rec["E_axisym_full"] else (0.0 if dE == 0.0 else None))
    prov = summary.get("provenance") or {}
    return {"m": int(m), "roles": list(roles), "status": rec["status"], "reason": rec["reason"],
            "delta_energy": None if dE is None or unit is None else dE * unit,
            "delta_energy_relative": rel, "switched": rec["switched"],
            "number": rec["N"], "amplitude": rec["amplitude"], "T_I": rec["T_I"],
            "extent": {"L_I": rec["L_I"], "L_O": rec["L_O"],
                       "L_O_stress": rec["L_O_stress"]},
            "dofs": rec["dofs"], "wall_s": rec["wall_s"],
            "reused": bool(prov.get("reused")), "folder": prov.get("folder"),
            "_dE": dE, "sampled_number": _effective_number(m, rec),
            "_origin": describe(prov) if prov.get("reused") else None}


def _effective_number(m: int, rec: dict[str, Any]) -> int:
    """The wrinkle number a sector run samples: its measured number when the path
    switched along a harmonic k·m of the sector, else m."""
    n = rec.get("N")
    if m > 0 and rec.get("switched") and isinstance(n, int) and n > m and n % m == 0:
        return n
    return m


class Scan:
    """A sector scan as a study (:class:`fvkfem.studies.executor.Study`): tasks out,
    summaries in; :attr:`summary` when :attr:`done`."""

    def __init__(self, case: dict[str, Any], out: Path, options: ScanOptions = ScanOptions(),
                 *, label: str = "scan", refinement: float | None = None,
                 plan: dict[str, Any] | None = None, log: Callable[[str], None] = print):
        self.case = copy.deepcopy(case)
        self.out = Path(out)
        self.opts = options
        self.label = label
        disc = self.case.get("discretization") or {}
        self.refinement = float(refinement if refinement is not None else
                                disc.get("refinement", 1.0))
        self.plan = plan
        self.log = log
        self.rows: dict[int, dict[str, Any]] = {}
        self.summaries: dict[int, dict[str, Any]] = {}
        self.chain: dict[int, int] = {}          # k -> m
        self.roles: dict[int, list[str]] = {}   # m -> roles it was requested for
        self.m0: int | None = None
        self.outstanding: set[str] = set()
        self.child: Scan | None = None
        self.state_m: int | None = None
        self.summary: dict[str, Any] | None = None
        self.n_star: float | None = None
        self.m_best: int | None = None
        self.bracketed = False
        self.blocked: str | None = None
        self.trio: dict[str, list] | None = None
        self._note: str | None = None
        self._phase = "plan"

    # ------------------------------------------------------------------ study protocol
    @property
    def done(self) -> bool:
        return self.summary is not None

    def start(self) -> list[RunTask]:
        if self.plan is not None:
            return self._after_plan()
        return self._issue([RunTask(yaml.safe_dump(self.case, sort_keys=False),
                                    str(self.out), fresh=self.opts.fresh,
                                    label=f"{self.label}/plan", kind="plan")])

    def feed(self, task: RunTask, summary: dict[str, Any]) -> list[RunTask]:
        if self.child is not None and task.label.startswith(self.child.label + "/"):
            new = self.child.feed(task, summary)
            if self.child.done:
                self._finish()
            return new
        self.outstanding.discard(task.label)
        if task.kind == "plan":
            self.plan = summary
            return self._after_plan()
        m = _parse_label(task.label)
        self.rows[m] = point_row(m, summary, self.roles[m])
        self.summaries[m] = summary
        self.log(f"  {self.label}: m = {m:4d} ({', '.join(self.roles[m])}): "
                 f"{summary.get('status')}" + _gain_text(self.rows[m]))
        if self.outstanding:
            return self._issue(self._speculate())
        return self._advance()

    # ------------------------------------------------------------------ the algorithm
    def _issue(self, tasks: list[RunTask | None]) -> list[RunTask]:
        tasks = [t for t in tasks if t is not None]
        self.outstanding.update(t.label for t in tasks)
        return tasks

    def _point(self, m: int, role: str) -> RunTask | None:
        """The run of sector m (None if m was already requested: the role is added)."""
        if m in self.roles:
            self.roles[m].append(role)
            if m in self.rows:
                self.rows[m]["roles"] = list(self.roles[m])
            return None
        self.roles[m] = [role]
        c = copy.deepcopy(self.case)
        c["name"] = f"{self.case.get('name', 'scan')}_m{m:03d}"
        disc = dict(c.get("discretization") or {})
        disc["sector"] = 360.0 / m
        disc["refinement"] = self.refinement
        c["discretization"] = disc
        c["model"] = {**(c.get("model") or {}), "stability": True, "axisymmetric": False}
        cont = {k: v for k, v in (self.case.get("continuation") or {}).items()
                if k in ("spacing", "initial_steps", "max_steps")}
        cont.update(parameter="bendability", start=float(self.plan["eps_start"]))
        if (self.case.get("continuation") or {}).get("stop"):
            cont["stop"] = float(self.plan["eps_end"])
        c["continuation"] = cont
        return RunTask(yaml.safe_dump(c, sort_keys=False),
                       str(self.out / "points" / f"m{m:03d}"),
                       options={"allow_coarse": self.opts.allow_coarse},
                       fresh=self.opts.fresh, label=f"{self.label}/m{m}")

    def _after_plan(self) -> list[RunTask]:
        p = self.plan
        if p.get("status") == "failed":
            self._finish(reason=f"onset plan failed: {p.get('reason')}")
            return []
        if not p.get("wrinkled"):
            self._note = (f"the axisymmetric state is stable at eps^-1 = {p['eps_end']:.4g} "
                          "(1D per-m stability): no wrinkles, no preferred number; the state "
                          "is the case run on the full sheet")
            if self.opts.state:             # the case as it is, on the full sheet
                self._phase, self.state_m = "full", 0
                self.roles[0] = ["state"]
                c = copy.deepcopy(self.case)
                c["discretization"] = {**(c.get("discretization") or {}), "sector": "none",
                                       "refinement": self.refinement}
                return self._issue([RunTask(
                    yaml.safe_dump(c, sort_keys=False), str(self.out / "points" / "full"),
                    options={"allow_coarse": self.opts.allow_coarse},
                    fresh=self.opts.fresh, label=f"{self.label}/m0")])
            self._finish(note=self._note)
            return []
        self._phase = "bracket"
        self.m0 = int(self.opts.m0 or p.get("m_estimate") or
                      max(4, round(0.55 * int(p["critical_m_end"]))))
        tasks = []
        for k in (-1, 0, 1):
            m = chain_m(self.m0, self.opts.ratio, k)
            if m is not None:
                self.chain[k] = m
                tasks.append(self._point(m, "chain"))
        onset = p.get("onset")
        if self.opts.path_followed and p.get("path_followed") and onset:
            tasks.append(self._point(int(onset["critical_m"]), "path_followed"))
        return self._issue(tasks)

    def samples(self) -> dict[int, float]:
        """ΔE per full sheet by wrinkle number, from the chain's runs.

        A sector of 360°/m admits m, 2m, ...: where its path switched along a harmonic
        (the measured number is k·m, k ≥ 2) the run samples ΔE(k·m), not ΔE(m). A sector
        that did not wrinkle samples ΔE(m) = 0; failed runs sample nothing. Where two
        sectors sample one number, the run on that number's own sector is kept.
        """
        out: dict[int, tuple[bool, float]] = {}
        for m in self.chain.values():
            r = self.rows.get(m)
            if r is None or r["_dE"] is None:
                continue
            n = r["sampled_number"]
            own = n == m
            if n not in out or (own and not out[n][0]):
                out[n] = (own, r["_dE"])
        return {n: v for n, (_, v) in out.items()}

    def _advance(self) -> list[RunTask]:
        if self._phase == "bracket":
            new = self._walk()
            if new:
                return self._issue(new)
            self._phase = "state"
            if self.opts.state and self.n_star is not None:
                self.state_m = int(round(self.n_star))
                new = self._issue([self._point(self.state_m, "state")])
                if new:
                    return new
            elif self.opts.state and self.m_best is not None:
                self.state_m = self.m_best
        if self._phase == "full":             # a stable scene's full-sheet state ran
            self._finish(note=self._note)
            return []
        if self._phase == "state":
            self._phase = "refine"
            f = self.opts.refinement_check
            if f and self.n_star is not None:
                self.child = Scan(self.case, self.out / f"refinement_x{f:g}",
                                  replace(self.opts, refinement_check=None, state=False,
                                          path_followed=False,
                                          m0=int(round(self.n_star))),
                                  label=f"{self.label}/refine", plan=self.plan,
                                  refinement=self.refinement * f, log=self.log)
                new = self.child.start()
                if not self.child.done:
                    return new
        self._finish()
        return []

    def _speculate(self) -> list[RunTask]:
        """The next chain point, issued while other runs of the round still go on.

        Only with a free slot (``opts.speculate`` > outstanding runs), and only where the
        answer cannot differ from the walk that waits for the round (:meth:`_walk`):
        reading the chain from one edge inward, the finished consecutive points
        (own-sector samples, no failure) put the edge strictly lowest, so for ΔE unimodal
        in m the minimum lies beyond the edge whatever the running points give.
        Downward that holds with chain points still running above: they, or a harmonic
        k·m they may switch to, lie higher still. Upward it holds only when no chain
        point is running: a lower sector that comes back on a harmonic would sample a
        number near the new point and could change the bracketing trio. So a slow
        path-followed run, or the slow wide sectors above a downward walk, no longer
        hold a free worker idle.
        """
        if self._phase != "bracket" or len(self.outstanding) >= self.opts.speculate or \
                len(self.chain) >= self.opts.max_points:
            return []
        known: dict[int, float | None] = {}
        for k, m in self.chain.items():
            r = self.rows.get(m)
            if r is not None and (r["_dE"] is None or r["sampled_number"] != m):
                return []             # a failure or a harmonic: the round decides
            known[k] = None if r is None else float(r["_dE"])
        ks = sorted(self.chain)
        chain_running = any(v is None for v in known.values())
        for direction, inward in ((-1, ks), (+1, ks[::-1])):
            if direction > 0 and chain_running:
                continue
            vals = []
            for k in inward:
                if known[k] is None:
                    break
                vals.append(known[k])
            if len(vals) >= 2 and vals[0] < min(vals[1:]):
                k_new = inward[0] + direction
                m = chain_m(self.m0, self.opts.ratio, k_new)
                if m is None or k_new in self.chain:
                    return []
                self.chain[k_new] = m
                task = self._point(m, "chain")
                if task is not None:
                    self.log(f"  {self.label}: m = {m:4d} (chain) started early: the "
                             f"lowest energy so far is at the chain's edge m = "
                             f"{self.chain[inward[0]]}")
                return [task] if task is not None else []
        return []

    def _walk(self) -> list[RunTask]:
        """Next chain points, or [] when bracketed (N* set) or out of points."""
        S = self.samples()
        if not S or all(v == 0.0 for v in S.values()):
            return []                       # no sector wrinkled: nothing to bracket
        ns = sorted(S)
        best = min(ns, key=lambda n: (S[n], n))
        self.m_best = best
        step = -1 if best == ns[0] else (+1 if best == ns[-1] else 0)
        if step < 0:
            # below the lowest chain sector only harmonics would follow: cannot walk on
            low = self.rows.get(min(self.chain.values()))
            if low is not None and low["sampled_number"] != low["m"]:
                self.blocked = (f"sectors of m <= {low['m']} follow a harmonic of m "
                                f"(measured N = {low['sampled_number']}): the low side of the minimum "
                                "cannot be sampled on sectors")
                return []
        if step and len(self.chain) < self.opts.max_points:
            edge = min(self.chain) if step < 0 else max(self.chain)
            new = []
            for j in range(1, self.opts.ahead + 1):
                if len(self.chain) >= self.opts.max_points:
                    break
                k = edge + step * j
                m = chain_m(self.m0, self.opts.ratio, k)
                if m is None:
                    break
                self.chain[k] = m
                new.append(self._point(m, "chain"))
            if new:
                # a point run already (for another role) is in self.rows: walk on
                return [t for t in new if t is not None] or self._walk()
        i = ns.index(best)
        if 0 < i < len(ns) - 1 and S[best] < 0:
            trio = ns[i - 1:i + 2]
            self.trio = {"number": trio, "delta_energy_relative": [
                next(r["delta_energy_relative"] for m, r in self.rows.items()
                     if m in self.chain.values() and r["sampled_number"] == n) for n in trio]}
            self.n_star = parabola_vertex(trio, [S[n] for n in trio])
            self.bracketed = self.n_star is not None
        return []

    # ------------------------------------------------------------------ outputs
    def _finish(self, reason: str | None = None, note: str | None = None) -> None:
        """Write the summary (``reason``: why the scan failed; ``note``: a diagnostic)."""
        rows = sorted((r for m, r in self.rows.items() if m > 0), key=lambda r: r["m"])
        scan = [{k: v for k, v in r.items() if not k.startswith("_")} for r in rows]
        pf = None
        onset = (self.plan or {}).get("onset") if (self.plan or {}).get("path_followed") \
            else None
        if onset and int(onset["critical_m"]) in self.rows:
            r = self.rows[int(onset["critical_m"])]
            pf = {"number": r["number"], "sector_m": r["m"], "status": r["status"],
                  "delta_energy": r["delta_energy"],
                  "onset_bendability_bracket": onset["bracket"]}
        elif onset:
            pf = {"number": None, "sector_m": int(onset["critical_m"]),
                  "onset_bendability_bracket": onset["bracket"]}
        out: dict[str, Any] = {
            "name": self.case.get("name"), "kind": "scan",
            "status": "ok" if reason is None else "failed", "reason": reason,
            "preferred_number": self.n_star, "bracketed": self.bracketed,
            "m_best": self.m_best, "bracket": self.trio, "m0": self.m0, "ratio": self.opts.ratio,
            "refinement": self.refinement, "scan": scan, "path_followed": pf,
            "plan": self.plan, "diagnostics": [note] if note else [],
        }
        if reason is None and (self.plan or {}).get("wrinkled") and not self.bracketed:
            why = self.blocked or (f"not within {self.opts.max_points} sector wavenumbers")
            out["diagnostics"].append(
                f"the minimum of the wrinkling energy over m is not bracketed: {why} "
                f"(sectors m = {', '.join(str(m) for m in sorted(self.chain.values()))}); "
                f"preferred_number is null, m_best is the sampled argmin")
        if self.child is not None and self.child.summary is not None:
            cs = self.child.summary
            out["refinement_check"] = {
                "factor": self.opts.refinement_check, "refinement": self.child.refinement,
                "preferred_number": cs["preferred_number"], "bracketed": cs["bracketed"],
                "difference": None if cs["preferred_number"] is None or self.n_star is None
                else cs["preferred_number"] - self.n_star, "scan": cs["scan"]}
        if self.state_m is not None and self.opts.state:
            st = self.summaries.get(self.state_m)
            if st is not None:
                src = Path((st.get("provenance") or {}).get("folder") or
                           self.out / "points" / (f"m{self.state_m:03d}" if self.state_m
                                                  else "full"))
                dst = self.out / "state"
                if src.is_dir():
                    shutil.rmtree(dst, ignore_errors=True)
                    shutil.copytree(src, dst, ignore=shutil.ignore_patterns("checkpoints"))
                out["state"] = {"m": self.state_m, "status": st.get("status"),
                                "folder": str(dst) if src.is_dir() else None}
                for k in STATE_KEYS:
                    if k in st:
                        out[k] = st[k]
                if isinstance(out.get("wrinkles"), dict):
                    out["wrinkles"] = {**out["wrinkles"], "preferred_number": self.n_star}
        out["wall_time_s"] = float(sum((r.get("wall_s") or 0.0) for r in self.rows.values()))
        self.summary = out
        self.out.mkdir(parents=True, exist_ok=True)
        write_json(self.out / "summary.json", out)
        if scan:
            from .plots import plot_delta_energy  # lazy: matplotlib only when plotting

            plot_delta_energy(self.out / "delta_energy.png", out)


def _parse_label(label: str) -> int:
    """m of a point's label ``<scan label>/m<m>``."""
    return int(label.rsplit("/", 1)[1][1:])


def _gain_text(row: dict[str, Any]) -> str:
    if row["delta_energy_relative"] is None:
        return f" ({row['reason']})" if row.get("reason") else ""
    return (f", dE/|E| = {row['delta_energy_relative']:+.4e}, N = {row['number']}, "
            f"{row['dofs']} DOFs" + (f", from the cache: {row['_origin']}" if row["reused"]
                                      else ""))


def run_scan(case: dict[str, Any], out: Path, executor: Any,
             options: ScanOptions = ScanOptions(), *,
             log: Callable[[str], None] = print) -> dict[str, Any]:
    """Run the scan of ``case`` (a case dict) into ``out`` on ``executor``
    (:mod:`fvkfem.studies.executor`); returns its summary (also in ``out/summary.json``)."""
    if executor.slots > 1:
        options = replace(options, ahead=2 if options.ahead == 1 else options.ahead,
                          speculate=options.speculate or executor.slots)
    sc = Scan(case, out, options, log=log)
    counter = {"runs": 0}

    def on_run(task: RunTask, summary: dict[str, Any]) -> None:
        counter["runs"] += 1
        if task.kind == "plan" and summary.get("status") == "ok":
            o = summary.get("onset")
            path = (f"eps^-1 {summary['eps_start']:.4g} (stable) -> {summary['eps_end']:.4g}"
                    if summary.get("eps_start") is not None else
                    f"stable up to eps^-1 {summary['eps_end']:.4g}, no wrinkles")
            log(f"  plan: {path}; critical m at the end {summary['critical_m_end']}"
                + (f"; onset in eps^-1 {o['bracket'][0]:.4g}..{o['bracket'][1]:.4g}, "
                   f"critical m {o['critical_m']}" if o else "")
                + (f" (from the cache: {describe(summary['provenance'])})"
                   if (summary.get("provenance") or {}).get("reused") else ""))

    drive([sc], executor, on_run=on_run)
    return sc.summary
