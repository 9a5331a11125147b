"""Field output for ParaView: VTU (default) or XDMF, through meshio.

Pure functions of arrays (no FEM objects), so the 2D code and the 1D axisymmetric solver
(revolved onto a disc) write the same files.

* :func:`write_fields` -- triangles in the plane z = 0 with point and cell data. A
  ``displacement`` vector (u_x, u_y, w) is composed from ``u`` / ``w`` (or ``deflection``)
  when the caller does not pass one, so ParaView's *Warp By Vector* shows the deformed
  sheet. Two-component vectors are padded to three (ParaView can only warp or glyph
  3-vectors). Writes are atomic (same-directory temp file + ``os.replace``), so an
  interrupted run never leaves a truncated file.
* :func:`read_fields` -- the inverse, for tests and post-processing.
* :func:`revolve_profiles` -- an axisymmetric (1D) solution w(r), u_r(r), sigma(r) put on a
  polar disc mesh, so it goes through the same files and pictures as a 2D result.

Non-finite values are refused (``ValueError`` naming the field): a file with NaN in it
would be a silently wrong result.
"""

from __future__ import annotations

import contextlib
import os
import sys
import tempfile
import types
from pathlib import Path
from typing import Any, Mapping, NamedTuple, Sequence

import numpy as np

__all__ = ["Fields", "write_fields", "read_fields", "revolve_profiles", "check_finite",
           "atomic_path", "DISPLACEMENT"]

#: name of the composed 3-vector field (u_x, u_y, w)
DISPLACEMENT = "displacement"
_DEFLECTION_KEYS = ("w", "deflection")
_INPLANE_KEYS = ("u", "u_inplane")
_FORMATS = {"vtu": ".vtu", "xdmf": ".xdmf"}


class Fields(NamedTuple):
    """What :func:`read_fields` returns (unpacks as a tuple, too)."""

    points: np.ndarray            #: (n, 2) when every z is 0, else (n, 3)
    triangles: np.ndarray         #: (t, 3) int
    point_data: dict[str, np.ndarray]
    cell_data: dict[str, np.ndarray]


def check_finite(name: str, values: Any) -> np.ndarray:
    """``values`` as a float array; ``ValueError`` naming ``name`` if any entry is not finite."""
    arr = np.asarray(values, dtype=float)
    bad = ~np.isfinite(arr)
    if bad.any():
        n_bad = int(bad.sum()) if arr.ndim <= 1 else int(bad.reshape(arr.shape[0], -1).any(axis=1).sum())
        kind = "NaN" if np.isnan(arr).any() else "infinite"
        raise ValueError(
            f"field {name!r} has {n_bad} non-finite ({kind}) entr{'y' if n_bad == 1 else 'ies'} "
            f"of {arr.shape[0] if arr.ndim else 1}; refusing to write a wrong result"
        )
    return arr


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike, suffix: str | None = None):
    """Yield a temporary path next to ``path``; on success rename it onto ``path``.

    On any exception the temporary file is removed and ``path`` is left untouched (the
    previous complete file, if any, survives). The file gets the usual permissions
    (0666 minus the umask), not ``mkstemp``'s 0600.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.stem}.",
                               suffix=path.suffix if suffix is None else suffix)
    os.close(fd)
    try:
        yield Path(tmp)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def _check_mesh(points: Any, triangles: Any) -> tuple[np.ndarray, np.ndarray]:
    pts = check_finite("points", points)
    if pts.ndim != 2 or pts.shape[1] not in (2, 3):
        raise ValueError(f"points must have shape (n, 2) or (n, 3), got {pts.shape}")
    tri = np.asarray(triangles)
    if tri.ndim != 2 or tri.shape[1] != 3:
        raise ValueError(f"triangles must have shape (t, 3), got {tri.shape}")
    if not np.issubdtype(tri.dtype, np.integer):
        if not np.all(np.equal(np.mod(tri, 1), 0)):
            raise ValueError("triangles must hold integer point indices")
    tri = tri.astype(np.int64)
    if tri.size and (tri.min() < 0 or tri.max() >= pts.shape[0]):
        raise ValueError(
            f"triangles index points 0..{pts.shape[0] - 1} but hold {tri.min()}..{tri.max()}"
        )
    if pts.shape[1] == 2:
        pts = np.column_stack([pts, np.zeros(pts.shape[0])])
    return pts, tri


def _as_field(name: str, values: Any, n: int, what: str) -> np.ndarray:
    raw = np.asarray(values)
    arr = raw if np.issubdtype(raw.dtype, np.integer) else check_finite(name, raw)
    if arr.ndim == 0 or arr.shape[0] != n:
        raise ValueError(f"{what} field {name!r} has shape {arr.shape}; expected ({n},) or ({n}, k)")
    if arr.ndim > 2:
        arr = arr.reshape(n, -1)
    if arr.ndim == 2 and arr.shape[1] == 1:
        arr = arr[:, 0]
    if arr.ndim == 2 and arr.shape[1] == 2:  # ParaView warps/glyphs only 3-vectors
        arr = np.column_stack([arr, np.zeros(n)])
    return arr


def _compose_point_data(point_data: Mapping[str, Any], n: int) -> dict[str, np.ndarray]:
    out = {str(k): _as_field(str(k), v, n, "point") for k, v in point_data.items()}
    if DISPLACEMENT not in out:
        wkey = next((k for k in _DEFLECTION_KEYS if k in out and out[k].ndim == 1), None)
        ukey = next((k for k in _INPLANE_KEYS if k in out and out[k].ndim == 2), None)
        if wkey is not None or ukey is not None:
            disp = np.zeros((n, 3))
            if ukey is not None:
                disp[:, :2] = out[ukey][:, :2]
            if wkey is not None:
                disp[:, 2] = out[wkey]
            out[DISPLACEMENT] = disp
    elif out[DISPLACEMENT].ndim != 2 or out[DISPLACEMENT].shape[1] != 3:
        raise ValueError(f"point field {DISPLACEMENT!r} must have shape ({n}, 3)")
    return out


@contextlib.contextmanager
def _h5py_optional():
    """meshio's XDMF reader/writer ``import h5py`` even for inline XML data; if h5py is not
    installed, let that import succeed with an empty stand-in for the duration of the call
    (the XML path never touches it)."""
    try:
        import h5py  # noqa: F401
    except ImportError:
        stub = types.ModuleType("h5py")
        sys.modules["h5py"] = stub
        try:
            yield
        finally:
            if sys.modules.get("h5py") is stub:
                del sys.modules["h5py"]
    else:
        yield


def write_fields(path: str | os.PathLike, points: Any, triangles: Any,
                 point_data: Mapping[str, Any] | None = None,
                 cell_data: Mapping[str, Any] | None = None, *,
                 fmt: str | None = None) -> Path:
    """Write a triangulated sheet and its fields for ParaView; return the path written.

    Parameters
    ----------
    path : output file. Its suffix picks the format when ``fmt`` is None (``.xdmf`` ->
        XDMF, anything else -> VTU).
    points : (n, 2) [m] (z = 0 is added) or (n, 3).
    triangles : (t, 3) point indices (linear triangles: pass the vertices of P2/Morley
        meshes and nodal values there).
    point_data : name -> (n,) scalar or (n, k) array. ``u``/``u_inplane`` (n, 2) and
        ``w``/``deflection`` (n,) are combined into ``displacement`` (n, 3) =
        (u_x, u_y, w) unless ``displacement`` is given. (n, 2) arrays are written as
        (n, 3) with a zero third component.
    cell_data : name -> (t,) or (t, k) per triangle (e.g. element stress, quality).
    fmt : ``'vtu'`` (binary, zlib-compressed) or ``'xdmf'`` (one self-contained XML file
        with inline data; no HDF5 side file, so the write stays atomic).

    Raises ``ValueError`` (naming the field) for non-finite values or wrong shapes.
    """
    path = Path(path)
    if fmt is None:
        fmt = "xdmf" if path.suffix.lower() == ".xdmf" else "vtu"
    fmt = fmt.lower()
    if fmt not in _FORMATS:
        raise ValueError(f"fmt must be one of {sorted(_FORMATS)}, got {fmt!r}")
    pts, tri = _check_mesh(points, triangles)
    pdata = _compose_point_data(point_data or {}, pts.shape[0])
    cdata = {str(k): [_as_field(str(k), v, tri.shape[0], "cell")] for k, v in (cell_data or {}).items()}

    import meshio

    mesh = meshio.Mesh(pts, [("triangle", tri)], point_data=pdata, cell_data=cdata)
    with atomic_path(path, _FORMATS[fmt]) as tmp:
        if fmt == "vtu":
            meshio.write(tmp, mesh, file_format="vtu", binary=True, compression="zlib")
        else:
            from meshio.xdmf import write as xdmf_write

            with _h5py_optional():
                xdmf_write(tmp, mesh, data_format="XML")
    return path


def read_fields(path: str | os.PathLike) -> Fields:
    """Read a file written by :func:`write_fields` (any meshio triangle mesh works)."""
    import meshio

    path = Path(path)
    if path.suffix.lower() == ".xdmf":
        from meshio.xdmf import read as xdmf_read

        with _h5py_optional():
            mesh = xdmf_read(path)
    else:
        mesh = meshio.read(path)
    blocks = [i for i, c in enumerate(mesh.cells) if c.type == "triangle"]
    if not blocks:
        raise ValueError(f"{path}: no triangle cells")
    tri = np.concatenate([mesh.cells[i].data for i in blocks]).astype(np.int64)
    pts = np.asarray(mesh.points, dtype=float)
    if pts.shape[1] == 3 and not np.any(pts[:, 2]):
        pts = pts[:, :2].copy()
    pdata = {k: np.asarray(v) for k, v in mesh.point_data.items()}
    cdata = {k: np.concatenate([np.asarray(v[i]) for i in blocks]) for k, v in mesh.cell_data.items()}
    return Fields(pts, tri, pdata, cdata)


def revolve_profiles(r: Any, profiles: Mapping[str, Any], *, n_theta: int = 128,
                     center: Sequence[float] = (0.0, 0.0),
                     radial_vectors: Mapping[str, str] | None = None
                     ) -> tuple[np.ndarray, np.ndarray, dict[str, np.ndarray]]:
    """Put axisymmetric profiles on a polar disc (or annulus) mesh.

    ``r`` (k,) increasing radii [m] (``r[0] == 0`` gives one centre node and a fan);
    ``profiles`` name -> (k,) values, copied round each ring. ``radial_vectors`` maps a
    radial-component profile to the name of the in-plane vector made from it (default
    ``{'u_r': 'u'}``: u = u_r e_r), so :func:`write_fields` composes the displacement.
    Returns ``(points (n, 2), triangles (t, 3), point_data)``.
    """
    r = check_finite("r", r).reshape(-1)
    if r.size < 2 or np.any(np.diff(r) <= 0) or r[0] < 0:
        raise ValueError("r must hold at least two increasing radii >= 0")
    n_theta = int(n_theta)
    if n_theta < 3:
        raise ValueError("n_theta must be >= 3")
    radial_vectors = {"u_r": "u"} if radial_vectors is None else dict(radial_vectors)
    c = np.asarray(center, dtype=float)[:2]
    th = 2.0 * np.pi * np.arange(n_theta) / n_theta
    ring_r = r[1:] if r[0] == 0.0 else r
    pts = [c[None, :]] if r[0] == 0.0 else []
    pts += [c + np.column_stack([rr * np.cos(th), rr * np.sin(th)]) for rr in ring_r]
    points = np.vstack(pts)
    j = np.arange(n_theta)
    jn = (j + 1) % n_theta
    off = 1 if r[0] == 0.0 else 0
    tris = []
    if off:
        tris.append(np.column_stack([np.zeros(n_theta, np.int64), 1 + j, 1 + jn]))
    for k in range(ring_r.size - 1):
        a, b = off + k * n_theta, off + (k + 1) * n_theta
        tris.append(np.column_stack([a + j, b + j, b + jn]))
        tris.append(np.column_stack([a + j, b + jn, a + jn]))
    triangles = np.vstack(tris).astype(np.int64)
    cos_t = np.concatenate([[1.0] * off, np.tile(np.cos(th), ring_r.size)])
    sin_t = np.concatenate([[0.0] * off, np.tile(np.sin(th), ring_r.size)])
    out: dict[str, np.ndarray] = {}
    for name, prof in profiles.items():
        v = check_finite(str(name), prof).reshape(-1)
        if v.size != r.size:
            raise ValueError(f"profile {name!r} has {v.size} values for {r.size} radii")
        vals = np.concatenate([v[:1], np.repeat(v[1:], n_theta)]) if off else np.repeat(v, n_theta)
        out[str(name)] = vals
        if name in radial_vectors:
            out[radial_vectors[name]] = np.column_stack([vals * cos_t, vals * sin_t])
    return points, triangles, out
