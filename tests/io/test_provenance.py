"""The provenance key of a run: the case text, the package source and the run options.

References: the definition itself (SHA-256 over the sorted source files, path + content),
checked on copied trees against hashlib, and the reuse policy of design.md ("Many
workers": a finished run is reused when its key matches; a failed run is a result; a
killed or interrupted run is run again). The end-to-end test runs the real pipeline from
a copied package in a subprocess, edits one source file of the copy, and checks the next
run of the same case is computed again (its stamp's source hash differs).
"""

import hashlib
import json
import os
import shutil
import subprocess
import sys
from datetime import datetime, timedelta
from pathlib import Path

import pytest

from fvkfem.io import provenance as pv

PKG = Path(pv.__file__).resolve().parents[1]


def _tree(tmp_path: Path) -> Path:
    root = tmp_path / "pkg"
    (root / "sub").mkdir(parents=True)
    (root / "a.py").write_text("x = 1\n")
    (root / "sub" / "b.py").write_text("y = 2\n")
    (root / "notes.txt").write_text("not source\n")
    return root


def test_source_hash_is_sha256_of_sorted_paths_and_contents(tmp_path):
    root = _tree(tmp_path)
    h = hashlib.sha256()
    for rel in ("a.py", "sub/b.py"):
        h.update(rel.encode() + b"\0" + (root / rel).read_bytes() + b"\0")
    assert pv.source_hash(root) == h.hexdigest()


def test_a_copy_has_the_same_hash_and_an_edit_changes_it(tmp_path):
    src = tmp_path / "copy1" / "fvkfem"
    shutil.copytree(PKG, src, ignore=shutil.ignore_patterns("__pycache__"))
    assert pv.source_hash(src) == pv.source_hash()
    edited = tmp_path / "copy2" / "fvkfem"
    shutil.copytree(src, edited)
    f = edited / "theory" / "closed_forms.py"
    f.write_text(f.read_text() + "\n# an edit\n")
    assert pv.source_hash(edited) != pv.source_hash()
    # a non-source file does not enter the hash
    other = tmp_path / "copy3" / "fvkfem"
    shutil.copytree(src, other)
    (other / "README.txt").write_text("docs\n")
    assert pv.source_hash(other) == pv.source_hash()


def test_run_key_depends_on_case_source_and_options():
    k = pv.run_key("name: a\n", {"allow_coarse": False}, source="s1")
    assert k == pv.run_key("name: a\n", {"allow_coarse": False}, source="s1")
    assert k != pv.run_key("name: b\n", {"allow_coarse": False}, source="s1")
    assert k != pv.run_key("name: a\n", {"allow_coarse": True}, source="s1")
    assert k != pv.run_key("name: a\n", {"allow_coarse": False}, source="s2")


@pytest.mark.parametrize("status,reason,reused", [
    ("ok", None, True),
    ("failed", "ConvergenceError: Newton did not converge", True),
    ("failed", None, False),            # a failure without its reason is not a result
    ("running", None, False),           # killed: run again
    ("interrupted", "interrupted by SIGINT", False),
])
def test_reuse_policy(tmp_path, status, reason, reused):
    (tmp_path / "summary.json").write_text(json.dumps({"status": status, "reason": reason}))
    pv.Stamp.now("k1", {}, status, 1.5).write(tmp_path)
    hit = pv.cached_summary(tmp_path, "k1")
    assert (hit is not None) is reused
    if reused:
        assert hit["provenance"]["reused"] is True and hit["provenance"]["key"] == "k1"
        assert hit["provenance"]["wall_s"] == 1.5 and hit["provenance"]["finished"]
    assert pv.cached_summary(tmp_path, "another key") is None


def _git(root: Path, *args: str) -> str:
    r = subprocess.run(["git", "-C", str(root), "-c", "user.name=t", "-c", "user.email=t@t",
                        *args], capture_output=True, text=True, check=True)
    return r.stdout.strip()


def _git_state(root: Path):
    pv._git_tree.cache_clear()      # computed once per process: recompute after an edit
    return pv.git_state(root)


@pytest.mark.skipif(shutil.which("git") is None, reason="needs git")
def test_git_state_names_the_commit_and_changes_to_the_sources(tmp_path):
    """Reference: git's own record of the commit made here (``git log``) and the
    definition of dirty (a changed or untracked *.py under the package root)."""
    repo = tmp_path / "repo"
    root = _tree(repo)                       # repo/pkg/{a.py, sub/b.py, notes.txt}
    (repo / "top.py").write_text("outside the package\n")
    assert _git_state(root) == (None, None)                 # not a checkout
    _git(repo, "init", "-q")
    assert _git_state(root) == (None, None)                 # a checkout, sources untracked
    _git(repo, "add", ".")
    _git(repo, "commit", "-qm", "first")
    head = _git(repo, "log", "-1", "--format=%H")
    assert _git_state(root) == (head, False)
    (root / "notes.txt").write_text("an edit that is no source\n")
    (repo / "top.py").write_text("a source outside the package root\n")
    assert _git_state(root) == (head, False)
    (root / "sub" / "b.py").write_text("y = 3\n")         # an edited source
    assert _git_state(root) == (head, True)
    _git(repo, "checkout", "-q", "--", ".")
    (root / "sub" / "c.py").write_text("z = 1\n")         # an untracked source
    assert _git_state(root) == (head, True)
    _git(repo, "add", ".")
    _git(repo, "commit", "-qm", "second")
    assert _git_state(root) == (_git(repo, "rev-parse", "HEAD"), False) != (head, False)


@pytest.mark.skipif(shutil.which("git") is None, reason="needs git")
def test_the_commit_is_the_one_of_the_hashed_sources_not_of_the_end_of_the_run(tmp_path):
    """A run hashes its sources at its start; a commit made while it runs (the checkout
    moves on) must not be named as the code that ran."""
    repo = tmp_path / "repo"
    root = _tree(repo)
    _git(repo, "init", "-q")
    _git(repo, "add", ".")
    _git(repo, "commit", "-qm", "first")
    first = _git(repo, "rev-parse", "HEAD")
    pv._git_tree.cache_clear()
    pv._hash_tree.cache_clear()
    hashed = pv.source_hash(root)                  # the run starts
    (root / "sub" / "b.py").write_text("y = 4\n")
    _git(repo, "commit", "-qam", "second")         # the checkout moves on meanwhile
    assert _git(repo, "rev-parse", "HEAD") != first
    assert pv.git_state(root) == (first, False)    # the stamp at the run's end
    assert pv.source_hash(root) == hashed


def test_the_stamp_names_commit_and_dates_and_old_stamps_still_read(tmp_path):
    pv._git_tree.cache_clear()
    stamp = pv.Stamp.now("k2", {}, "ok", 2.0, started="2026-01-02T03:04:05+00:00")
    assert (stamp.commit, stamp.dirty) == pv.git_state()
    if shutil.which("git") and (PKG.parent / ".git").exists():
        assert stamp.commit == _git(PKG, "rev-parse", "HEAD")   # this tree is a checkout
    assert stamp.computed == "2026-01-02T03:04:05+00:00"
    when = datetime.fromisoformat(stamp.finished)
    assert when.utcoffset() == timedelta(0) and datetime.fromisoformat(
        pv.Stamp.now("k3", {}, "ok", 60.0).computed) < when          # default: end - wall
    stamp.write(tmp_path)
    (tmp_path / "summary.json").write_text(json.dumps({"status": "ok"}))
    prov = pv.cached_summary(tmp_path, "k2")["provenance"]
    assert prov["commit"] == stamp.commit and prov["computed"] == stamp.computed
    text = pv.describe({**prov, "commit": "9a05119c1d2e3f", "dirty": True})
    assert text == "run k2 of commit 9a05119c1d2e (dirty), computed 2026-01-02T03:04:05+00:00"
    # a stamp written before the commit and the date were recorded is still a stamp
    old = {k: v for k, v in json.loads((tmp_path / pv.STAMP).read_text()).items()
           if k not in ("commit", "dirty", "computed")}
    (tmp_path / pv.STAMP).write_text(json.dumps(old))
    back = pv.Stamp.read(tmp_path)
    assert back is not None and back.commit is None and back.key == "k2"
    assert pv.describe(back.__dict__).startswith("run k2 of source ")


_RUN = """
import json, sys
from pathlib import Path
import fvkfem
from fvkfem.studies.runs import run_folder
s = run_folder(Path(sys.argv[1]).read_text(), Path(sys.argv[2]))
print(json.dumps({"pkg": fvkfem.__file__, "status": s["status"],
                  "provenance": s["provenance"]}))
"""


def _run_in(tree: Path, case: Path, out: Path, cwd: Path) -> dict:
    env = {**os.environ, "PYTHONPATH": str(tree), "MPLBACKEND": "Agg"}
    r = subprocess.run([sys.executable, "-c", _RUN, str(case), str(out)], cwd=cwd, env=env,
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr[-2000:]
    return json.loads(r.stdout.strip().splitlines()[-1])


@pytest.mark.slow   # three subprocess runs of the pipeline (~30-90 s)
def test_a_source_change_invalidates_the_cache(tmp_path):
    """The same case run by a copy of the package is reused; after one source file of
    the copy is edited it is computed again, with the new source hash in its stamp."""
    import yaml

    from fvkfem.studies.sector import AnnulusGroups

    tree = tmp_path / "tree"
    shutil.copytree(PKG, tree / "fvkfem", ignore=shutil.ignore_patterns("__pycache__"))
    case = tmp_path / "taut.yaml"
    case.write_text(yaml.safe_dump(AnnulusGroups(1e-3, 1.5, 1e2, R_out=3.0).case(
        "taut", sector="none", refinement=0.5, stability=False), sort_keys=False))
    out = tmp_path / "run"
    first = _run_in(tree, case, out, tmp_path)
    assert first["pkg"].startswith(str(tree))          # the copy ran, not the install
    assert first["status"] == "ok" and first["provenance"]["reused"] is False
    again = _run_in(tree, case, out, tmp_path)
    assert again["provenance"]["reused"] is True
    assert again["provenance"]["key"] == first["provenance"]["key"]
    # the copy is no git checkout: no commit to name, the date it was computed is kept
    assert again["provenance"]["commit"] is None and again["provenance"]["dirty"] is None
    assert again["provenance"]["computed"] == first["provenance"]["computed"]
    f = tree / "fvkfem" / "theory" / "closed_forms.py"
    f.write_text(f.read_text() + "\n# a change of the source (a comment is enough)\n")
    third = _run_in(tree, case, out, tmp_path)
    assert third["provenance"]["reused"] is False
    assert third["provenance"]["key"] != first["provenance"]["key"]
    assert third["provenance"]["source_hash"] == pv.source_hash(tree / "fvkfem")
    assert third["provenance"]["source_hash"] != first["provenance"]["source_hash"]
