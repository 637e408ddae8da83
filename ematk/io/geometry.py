"""Test geometry of a lab file: nodes, their coordinate systems, and the lines between them.

:class:`Geometry` is what a test-side report draws the mode shapes on: node
labels and global coordinates [m] (UFF 15 / 2411, scaled by the file's
dataset 164), for each node the rotation from its displacement coordinate
system to the global axes (UFF 18 / 2420 cartesian systems; identity
otherwise), and the straight lines of the wireframe, from trace lines
(UFF 82; a node label 0 lifts the pen) and element edges (UFF 2412).

:func:`geometry_from_records` builds it from UFF records,
:func:`read_geometry` from a file (a UFF file, or any FRF file whose reader
puts ``metadata["nodes"]``), :func:`read_frf_and_geometry` reads an FRF file
once and returns both.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..errors import DataError
from ..frf import FRF

__all__ = ["Geometry", "geometry_from_records", "geometry_from_nodes", "read_geometry", "read_frf_and_geometry"]

#: Edges (local node indices) of the solid elements of UFF 2412 by descriptor (linear corner nodes).
_SOLID_EDGES = {
    111: ((0, 1), (1, 2), (2, 0), (0, 3), (1, 3), (2, 3)),  # linear tetrahedron
    112: ((0, 1), (1, 2), (2, 0), (3, 4), (4, 5), (5, 3), (0, 3), (1, 4), (2, 5)),  # linear wedge
    115: ((0, 1), (1, 2), (2, 3), (3, 0), (4, 5), (5, 6), (6, 7), (7, 4), (0, 4), (1, 5), (2, 6), (3, 7)),  # brick
}
#: Element descriptors whose nodes are a chain (rods, beams, springs): no closing edge.
_CHAIN = frozenset({11, 21, 22, 23, 24, 31, 32, 51, 61, 121, 122, 136, 137, 138, 139, 141, 161, 171, 172})


@dataclass
class Geometry:
    """Nodes and wireframe lines of a test (or FE) model.

    Attributes
    ----------
    node : ndarray of int, shape (n_nodes,)
        Node labels.
    xyz : ndarray of float, shape (n_nodes, 3)
        Global coordinates [m].
    lines : ndarray of int, shape (n_lines, 2)
        Node labels of the end points of each wireframe line (each line once).
    rotation : ndarray of float, shape (n_nodes, 3, 3)
        Columns: the displacement coordinate system's unit axes in global
        coordinates, so that ``rotation[k] @ u_local`` is the global
        displacement of node k (identity where none is given).
    source : str
        File the geometry came from.
    notes : list of str
        What was not understood (e.g. a cylindrical coordinate system taken as global).
    """

    node: Any
    xyz: Any
    lines: Any = None
    rotation: Any = None
    source: str = ""
    notes: list = field(default_factory=list)

    def __post_init__(self) -> None:
        self.node = np.asarray(self.node, dtype=np.int64).reshape(-1)
        self.xyz = np.asarray(self.xyz, dtype=float).reshape(-1, 3)
        if self.xyz.shape[0] != self.node.size:
            raise DataError(f"geometry: {self.node.size} node labels but {self.xyz.shape[0]} coordinate rows")
        if not np.all(np.isfinite(self.xyz)):
            raise DataError("geometry: non-finite node coordinates")
        self.lines = (np.zeros((0, 2), dtype=np.int64) if self.lines is None
                      else np.asarray(self.lines, dtype=np.int64).reshape(-1, 2))
        if self.rotation is None:
            self.rotation = np.broadcast_to(np.eye(3), (self.node.size, 3, 3)).copy()
        self.rotation = np.asarray(self.rotation, dtype=float).reshape(self.node.size, 3, 3)

    @property
    def n_nodes(self) -> int:
        """Number of nodes."""
        return int(self.node.size)

    @property
    def n_lines(self) -> int:
        """Number of wireframe lines."""
        return int(self.lines.shape[0])

    def index(self) -> dict[int, int]:
        """Row of each node label."""
        return {int(n): i for i, n in enumerate(self.node.tolist())}

    def line_index(self) -> np.ndarray:
        """Lines as rows into :attr:`node` (lines with an unknown node left out), shape (n, 2)."""
        idx = self.index()
        rows = [(idx[a], idx[b]) for a, b in self.lines.tolist() if a in idx and b in idx and a != b]
        return np.array(rows, dtype=np.int64).reshape(-1, 2)

    def to_dict(self) -> dict:
        """Plain arrays (for the HDF5 store)."""
        return {"type": "Geometry", "node": self.node, "xyz": self.xyz, "lines": self.lines,
                "rotation": self.rotation, "source": self.source}

    @classmethod
    def from_dict(cls, d: dict) -> "Geometry":
        """Inverse of :meth:`to_dict`."""
        src = d.get("source", "")
        return cls(d["node"], d["xyz"], d.get("lines"), d.get("rotation"),
                   source=src.decode() if isinstance(src, bytes) else str(src))


def _cs_rotations(records: Sequence[Any], notes: list) -> dict[int, tuple[np.ndarray, np.ndarray]]:
    """Cartesian coordinate systems of UFF 18 / 2420: ``{label: (origin, R)}``, R's columns the unit axes."""
    out: dict[int, tuple[np.ndarray, np.ndarray]] = {}
    for r in records:
        d = r.data or {}
        if r.number == 18 and "cs_num" in d:
            for k, label in enumerate(np.asarray(d["cs_num"]).tolist()):
                if int(np.asarray(d["cs_type"])[k]) != 0:
                    notes.append(f"coordinate system {label} is not cartesian: taken as the global axes")
                    continue
                o = np.asarray(d["origin"][k], float)
                ex = np.asarray(d["x_point"][k], float) - o
                exz = np.asarray(d["xz_point"][k], float) - o
                nx = np.linalg.norm(ex)
                if nx == 0:
                    continue
                ex = ex / nx
                ez = exz - (exz @ ex) * ex
                nz = np.linalg.norm(ez)
                if nz == 0:
                    continue
                ez = ez / nz
                ey = np.cross(ez, ex)
                out[int(label)] = (o, np.column_stack([ex, ey, ez]))
        elif r.number == 2420 and "cs_label" in d:
            for k, label in enumerate(np.asarray(d["cs_label"]).tolist()):
                if int(np.asarray(d["cs_type"])[k]) != 0:
                    notes.append(f"coordinate system {label} is not cartesian: taken as the global axes")
                    continue
                m = np.asarray(d["matrix"][k], float).reshape(4, 3)
                # rows 1-3: the unit vectors of the local axes in global coordinates, row 4: the origin
                out[int(label)] = (m[3], m[:3].T.copy())
    return out


def _element_lines(data: dict) -> list[tuple[int, int]]:
    conn = np.asarray(data["connectivity"], dtype=np.int64)
    off = np.asarray(data["offsets"], dtype=np.int64)
    desc = np.asarray(data["fe_descriptor"], dtype=np.int64)
    out: list[tuple[int, int]] = []
    for k in range(desc.size):
        nodes = conn[off[k]:off[k + 1]].tolist()
        dk = int(desc[k])
        if dk in _SOLID_EDGES and len(nodes) >= 1 + max(max(e) for e in _SOLID_EDGES[dk]):
            out += [(nodes[a], nodes[b]) for a, b in _SOLID_EDGES[dk]]
        elif dk in _CHAIN or len(nodes) <= 2:
            out += list(zip(nodes[:-1], nodes[1:]))
        else:  # a face (shell, plate, membrane): its boundary, closed
            out += list(zip(nodes, nodes[1:] + nodes[:1]))
    return out


def _trace_lines(nodes: Sequence[int]) -> list[tuple[int, int]]:
    out = []
    for a, b in zip(nodes[:-1], nodes[1:]):
        if a != 0 and b != 0 and a != b:
            out.append((int(a), int(b)))
    return out


def _unique_lines(pairs: list[tuple[int, int]]) -> np.ndarray:
    if not pairs:
        return np.zeros((0, 2), dtype=np.int64)
    a = np.sort(np.array(pairs, dtype=np.int64).reshape(-1, 2), axis=1)
    a = a[a[:, 0] != a[:, 1]]
    return np.unique(a, axis=0)


def geometry_from_records(records: Sequence[Any], *, source: str = "") -> Geometry | None:
    """The geometry in a list of UFF records (None when they hold no node).

    Parameters
    ----------
    records : sequence of UFFRecord
        Records of one file (:func:`ematk.io.read_uff`).
    source : str
        File name kept in :attr:`Geometry.source`.

    Returns
    -------
    Geometry or None
        Nodes of every 15/2411 record (later ones win), coordinates scaled to
        metres with the file's 164 length factor (SI value = file value /
        factor) and transformed to global axes through their definition
        coordinate system; the displacement coordinate system of each node
        as :attr:`Geometry.rotation`; lines from 82 and 2412.
    """
    lf = 1.0
    for r in records:
        if r.number == 164 and r.header.get("length"):
            lf = float(r.header["length"])
            break
    labels: dict[int, tuple[np.ndarray, int, int]] = {}
    for r in records:
        if r.number in (15, 2411) and r.data and "xyz" in r.data:
            d = r.data
            xyz = np.asarray(d["xyz"], float).reshape(-1, 3)
            n = np.asarray(d["node"]).reshape(-1)
            dcs = np.asarray(d.get("def_cs", np.zeros(n.size)), dtype=np.int64).reshape(-1)
            pcs = np.asarray(d.get("disp_cs", np.zeros(n.size)), dtype=np.int64).reshape(-1)
            for k in range(n.size):
                labels[int(n[k])] = (xyz[k], int(dcs[k]), int(pcs[k]))
    if not labels:
        return None
    notes: list[str] = []
    cs = _cs_rotations(records, notes)
    node = np.array(sorted(labels), dtype=np.int64)
    xyz = np.zeros((node.size, 3))
    rot = np.broadcast_to(np.eye(3), (node.size, 3, 3)).copy()
    missing: set[int] = set()
    for i, n in enumerate(node.tolist()):
        p, dcs, pcs = labels[n]
        p = p / lf
        if dcs and dcs in cs:
            o, R = cs[dcs]
            p = o / lf + R @ p
        elif dcs:
            missing.add(dcs)
        xyz[i] = p
        if pcs and pcs in cs:
            rot[i] = cs[pcs][1]
        elif pcs:
            missing.add(pcs)
    if missing:
        notes.append(f"coordinate systems {sorted(missing)[:8]} are referenced by nodes but not defined: "
                     "taken as the global axes")
    pairs: list[tuple[int, int]] = []
    for r in records:
        if r.number == 82 and r.data and "nodes" in r.data:
            pairs += _trace_lines(np.asarray(r.data["nodes"]).tolist())
        elif r.number == 2412 and r.data and "connectivity" in r.data:
            pairs += _element_lines(r.data)
    return Geometry(node, xyz, _unique_lines(pairs), rot, source=source, notes=list(dict.fromkeys(notes)))


def geometry_from_nodes(nodes: dict | None, *, source: str = "") -> Geometry | None:
    """A geometry of points only from ``FRF.metadata["nodes"]`` (``{label: [x, y, z]}`` [m]); None if empty."""
    if not nodes:
        return None
    items = sorted((int(k), v) for k, v in nodes.items())
    return Geometry([k for k, _ in items], [list(map(float, v)) for _, v in items], source=source)


def read_geometry(path: str | os.PathLike, *, strict: bool = True, max_bytes: int | str | None = None) -> Geometry:
    """The geometry of a file: UFF nodes, coordinate systems, trace lines and elements.

    Parameters
    ----------
    path : path-like
        A UFF file (any datasets; e.g. a Test.Lab geometry export), or any
        FRF file whose reader fills ``metadata["nodes"]``.
    strict, max_bytes
        As for :func:`ematk.io.read_uff`.

    Raises
    ------
    DataError
        The file holds no node.
    """
    from ._source import open_input
    from .formats import file_format, read_frf
    from .uff import read_uff

    src = open_input(path, max_bytes=max_bytes)
    if file_format(src) == "uff":
        geom = geometry_from_records(read_uff(src, strict=strict, max_bytes=max_bytes), source=os.fspath(path))
    else:
        geom = geometry_from_nodes(read_frf(path, max_bytes=max_bytes).metadata.get("nodes"),
                                   source=os.fspath(path))
    if geom is None:
        raise DataError(f"{os.fspath(path)}: no node coordinates (UFF 15 or 2411) in the file")
    return geom


def read_frf_and_geometry(
    path: str | os.PathLike, *, strict: bool = True, max_bytes: int | str | None = None, **kwargs: Any
) -> tuple[FRF, Geometry | None]:
    """Read an FRF file once: its :class:`ematk.FRF` and its :class:`Geometry` (None without nodes).

    A UFF file is parsed once for both (so a pipe works too); other formats
    give a points-only geometry from ``metadata["nodes"]``.  Keywords as
    :func:`ematk.io.read_frf`.
    """
    from ._source import open_input
    from .formats import file_format, read_frf
    from .uff import read_uff
    from .uff_frf import records_to_frf

    src = open_input(path, max_bytes=max_bytes)
    if file_format(src) == "uff":
        records = read_uff(src, strict=strict, max_bytes=max_bytes)
        frf = records_to_frf(records, source=os.fspath(path), strict=strict, **kwargs)
        return frf, geometry_from_records(records, source=os.fspath(path))
    frf = read_frf(src if src.is_stream else path, max_bytes=max_bytes, strict=strict, **kwargs)
    return frf, geometry_from_nodes(frf.metadata.get("nodes"), source=os.fspath(path))
