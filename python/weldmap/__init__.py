"""weldmap: structured quad meshes of CAD faces whose grid lines pass through spot welds.

``weldmap.mesh(shape, welds, size=5)`` meshes a STEP file, or a cadquery / build123d / OCP
shape, as ``weldmap mesh`` does, and returns a :class:`Mesh` whose arrays are numpy views of
the mesh (no copy). Errors raise :class:`Error` subclasses carrying the command line's
one-line message.

    >>> import cadquery as cq, weldmap
    >>> plate = cq.Workplane().box(100, 60, 1).faces(">Z").shell(-1)  # doctest: +SKIP
    >>> m = weldmap.mesh(plate, [(20, 10, 0.5), (-20, -10, 0.5)], size=5)  # doctest: +SKIP
    >>> m.points[m.weld_nodes["1"]]  # doctest: +SKIP
"""

from __future__ import annotations

import json
import os
import tempfile
import warnings as _warnings
from functools import cached_property
from pathlib import Path
from typing import Any, Iterable, Mapping, Optional, Sequence, Union

import numpy as np

from . import _weldmap
from ._weldmap import Error, InputError, MeshError, OptionsError, WeldError, __version__

__all__ = [
    "mesh",
    "assembly",
    "Mesh",
    "sweep",
    "HexMesh",
    "write_step",
    "Error",
    "InputError",
    "OptionsError",
    "WeldError",
    "MeshError",
    "MeshWarning",
    "__version__",
]

PathLike = Union[str, "os.PathLike[str]"]

#: Metres per unit of ``units=``.
UNITS = {"mm": 0.001, "cm": 0.01, "m": 1.0, "in": 0.0254, "inch": 0.0254}


class MeshWarning(UserWarning):
    """A face not meshed (the mesh holds the others), or a warning of the STEP reader."""


def _is_path(x: Any) -> bool:
    return isinstance(x, (str, os.PathLike))


def _topods(shape: Any) -> Any:
    """The OCP ``TopoDS_Shape`` of a cadquery Workplane or Shape, a build123d shape or
    builder, or an OCP shape."""
    if hasattr(shape, "part") and not hasattr(shape, "wrapped"):  # build123d BuildPart
        shape = shape.part
    if hasattr(shape, "vals") and callable(shape.vals):  # cadquery Workplane
        vals = [v for v in shape.vals() if hasattr(v, "wrapped")]
        if not vals:
            raise OptionsError("the cadquery Workplane holds no shape to mesh")
        if len(vals) == 1:
            return vals[0].wrapped
        from OCP.BRep import BRep_Builder
        from OCP.TopoDS import TopoDS_Compound

        compound, builder = TopoDS_Compound(), BRep_Builder()
        builder.MakeCompound(compound)
        for v in vals:
            builder.Add(compound, v.wrapped)
        return compound
    if hasattr(shape, "wrapped"):  # cadquery Shape, build123d Shape
        return shape.wrapped
    try:
        from OCP.TopoDS import TopoDS_Shape
    except ImportError as e:  # pragma: no cover - only without OCP
        raise OptionsError(
            f"cannot mesh a {type(shape).__name__}: give a STEP path, or install cadquery "
            "or build123d for shapes"
        ) from e
    if isinstance(shape, TopoDS_Shape):
        return shape
    raise OptionsError(
        f"cannot mesh a {type(shape).__name__}: give a STEP path, a cadquery Workplane or "
        "Shape, a build123d shape or an OCP TopoDS_Shape"
    )


def write_step(shape: Any, path: PathLike) -> None:
    """Write a cadquery / build123d / OCP shape to a STEP file (AP214, millimetres) with
    OpenCASCADE's writer: what :func:`mesh` reads when given a shape."""
    from OCP.IFSelect import IFSelect_RetDone
    from OCP.Interface import Interface_Static
    from OCP.STEPControl import STEPControl_AsIs, STEPControl_Writer

    writer = STEPControl_Writer()
    Interface_Static.SetCVal_s("write.step.schema", "AP214IS")
    Interface_Static.SetCVal_s("write.step.unit", "MM")
    if writer.Transfer(_topods(shape), STEPControl_AsIs) != IFSelect_RetDone:
        raise InputError("OpenCASCADE could not translate the shape to STEP")
    if writer.Write(os.fspath(path)) != IFSelect_RetDone:
        raise InputError(f"{os.fspath(path)}: OpenCASCADE could not write the STEP file")


def _weld_rows(welds: Any) -> Optional[list]:
    """(id, x, y, z) rows of welds given as an N x 3 array, (x, y, z) or (id, x, y, z)
    tuples, or a mapping of id to point. Unnamed welds are named 1, 2, ... in order."""
    if welds is None:
        return None
    if isinstance(welds, Mapping):
        items = [(str(k), v) for k, v in welds.items()]
    else:
        arr = welds if isinstance(welds, np.ndarray) else None
        if arr is not None and arr.dtype != object:
            if arr.ndim != 2 or arr.shape[1] != 3:
                raise WeldError(f"welds as an array must be N x 3, got shape {arr.shape}")
            items = [(str(k + 1), p) for k, p in enumerate(arr.tolist())]
        else:
            items = []
            for k, row in enumerate(welds):
                row = list(row)
                if len(row) == 4:
                    items.append((str(row[0]), row[1:]))
                elif len(row) == 3:
                    items.append((str(k + 1), row))
                else:
                    raise WeldError(
                        f"weld {k + 1}: give (x, y, z) or (id, x, y, z), got {len(row)} values"
                    )
    rows = []
    for wid, p in items:
        try:
            x, y, z = (float(c) for c in p)
        except (TypeError, ValueError) as e:
            raise WeldError(f"weld {wid}: a point is three numbers, got {p!r}") from e
        if not all(np.isfinite((x, y, z))):
            raise WeldError(f"weld {wid}: coordinates must be finite, got {x}, {y}, {z}")
        rows.append((wid, x, y, z))
    return rows


def _listed(v: Any) -> list:
    return list(v) if isinstance(v, (list, tuple)) else [v]


def _metres(units: Optional[str]) -> Optional[float]:
    """Metres per unit of ``units=`` (None: the STEP file's)."""
    if units is None:
        return None
    if units not in UNITS:
        raise OptionsError(f"unknown units '{units}' (mm, cm, m, in)")
    return UNITS[units]


def _welds_arg(welds: Any) -> tuple:
    """Welds as the extension takes them: a file's path, or rows (id, x, y, z)."""
    if _is_path(welds):
        return os.fspath(welds), None
    return None, _weld_rows(welds)


def mesh(
    shape: Any,
    welds: Any = None,
    *,
    size: Optional[float] = None,
    counts: Optional[Sequence[int]] = None,
    method: Optional[str] = None,
    fallback: str = "quad",
    units: Optional[str] = None,
    faces: Optional[Iterable[int]] = None,
    corners: Optional[Sequence[int]] = None,
    skip_bad_welds: bool = False,
    max_nodes: int = 20_000_000,
    smooth: int = 20,
    blocks: bool = True,
    skin: str = "mid",
    node_tol: Optional[float] = None,
    edge_tol: Optional[float] = None,
    merge_tol: Optional[float] = None,
    weld_tol: Optional[float] = None,
    limits: Optional[Mapping[str, float]] = None,
    thickness: Union[None, float, Sequence[float]] = None,
    material: Union[str, Sequence[str]] = "steel",
    connect: str = "cweld",
    weld_diameter: float = 5.0,
    colour_by: str = "node",
) -> "Mesh":
    """Mesh ``shape`` with structured quads whose grid lines pass through ``welds``.

    The same job as ``weldmap mesh`` with the same options (the flags' names with ``_`` for
    ``-``): the same nodes and quads, bit for bit, for the same STEP file.

    shape
        A STEP path; a list of STEP paths (an assembly, each file's shells its parts); or a
        cadquery Workplane or Shape, a build123d shape or an OCP ``TopoDS_Shape`` (written to
        a temporary STEP file with :func:`write_step`, always removed).
    welds
        A weld file (CSV, MCF, xMCF); an N x 3 array (welds named 1..N); a list of (x, y, z) or
        (id, x, y, z); or a dict of id to point. In model units.
    size, counts
        The element size in model units, or counts (M, N) along the two pairs of sides.
    method
        ``constrained`` (the default with welds), ``snap`` or ``plain`` (the default without).
    fallback
        A face no block layout covers: ``quad`` (all-quad fill), ``tri`` or ``none`` (left out).
    units
        The model's length unit (``mm``, ``cm``, ``m``, ``in``), overriding the STEP file's.
    faces, corners
        Mesh only these faces (STEP file order); the corner vertices of a single face.
    limits
        Quality limits by key (``min_distortion``, ``max_skew``, ...), as in the report.
    skin
        A sheet solid (two skins at a thickness joined by narrow strips): ``mid`` (its
        mid-surface, the default), ``outer``, ``inner``, or ``all`` (every face as it is).
    thickness, material, connect, weld_diameter, colour_by
        For the files :meth:`Mesh.write` writes (decks, glTF), as on the command line; the
        thickness defaults to a sheet solid's measured one, else 1.0.

    Raises :class:`InputError`, :class:`OptionsError`, :class:`WeldError` or
    :class:`MeshError`. Faces that could not be meshed are listed in :attr:`Mesh.failed` and
    warned of with :class:`MeshWarning`; the mesh holds the others.
    """
    options = {
        "size": None if size is None else float(size),
        "counts": None if counts is None else tuple(int(c) for c in counts),
        "method": method,
        "fallback": fallback,
        "units": _metres(units),
        "faces": [int(f) for f in faces] if faces is not None else [],
        "corners": None if corners is None else [int(c) for c in corners],
        "skip_bad_welds": bool(skip_bad_welds),
        "max_nodes": int(max_nodes),
        "smooth": int(smooth),
        "blocks": bool(blocks),
        "skin": str(skin),
        "node_tol": node_tol,
        "edge_tol": edge_tol,
        "merge_tol": merge_tol,
        "weld_tol": weld_tol,
        "limits": [(str(k), float(v)) for k, v in (limits or {}).items()],
        "thickness": [] if thickness is None else [float(t) for t in _listed(thickness)],
        "material": [str(m) for m in _listed(material)],
        "connect": connect,
        "colour_by": colour_by,
        "weld_diameter": float(weld_diameter),
    }
    if counts is not None and len(options["counts"]) != 2:
        raise OptionsError(f"counts takes M, N, got {len(options['counts'])} values")
    weld_file, rows = _welds_arg(welds)
    shapes = shape if isinstance(shape, (list, tuple)) else [shape]
    with tempfile.TemporaryDirectory(prefix="weldmap-") as tmp:
        files = [_step_file(s, tmp, k) for k, s in enumerate(shapes)]
        raw = _weldmap.mesh(files, weld_file, rows, options)
    result = Mesh(raw)
    for w in result.warnings:
        _warnings.warn(w, MeshWarning, stacklevel=2)
    for f in result.failed:
        _warnings.warn(f, MeshWarning, stacklevel=2)
    return result


def assembly(parts: Sequence[Any], welds: Any = None, **options: Any) -> "Mesh":
    """Mesh ``parts`` (STEP paths or shapes, each file's shells its parts) as one assembly:
    each weld on every part within the weld tolerance, a connector per weld and pair of
    sheets (:attr:`Mesh.connectors`, written as CWELD / RBE2 / CBAR by ``connect=``), as
    ``weldmap mesh A.step B.step`` does. ``thickness`` and ``material`` take one value or one
    per part. The options are :func:`mesh`'s."""
    if isinstance(parts, (str, os.PathLike)) or not isinstance(parts, Sequence):
        raise OptionsError("assembly takes a list of parts (STEP paths or shapes)")
    if not parts:
        raise OptionsError("assembly takes at least one part")
    return mesh(list(parts), welds, **options)


def _step_file(shape: Any, tmp: str, k: int) -> str:
    """A STEP path for ``shape``: itself if a path, else written into ``tmp``."""
    if _is_path(shape):
        return os.fspath(shape)
    path = Path(tmp) / f"shape{k + 1}.step"
    write_step(shape, path)
    return str(path)


def sweep(
    shape: Any,
    points: Any = None,
    *,
    solid: int = 0,
    size: Optional[float] = None,
    counts: Optional[Sequence[int]] = None,
    source: Optional[int] = None,
    method: Optional[str] = None,
    units: Optional[str] = None,
    skip_bad_welds: bool = False,
    max_nodes: int = 20_000_000,
    merge_tol: Optional[float] = None,
    weld_tol: Optional[float] = None,
    limits: Optional[Mapping[str, float]] = None,
    material: str = "steel",
) -> "HexMesh":
    """Mesh a solid with hexahedra whose wall grid lines pass through ``points`` (loads,
    welds on its faces), as ``weldmap sweep`` does.

    shape
        A STEP path, or a cadquery / build123d / OCP shape; ``solid`` picks its closed shell.
    points
        As ``welds`` of :func:`mesh`: a file, an N x 3 array, tuples or a dict.
    size, counts
        The element size, or the hexes (L, M, N) along a hex block's three directions.
    source
        A sweep's source face (its index in the file); by default the caps are found. A solid
        that is no hex block but runs from one face to another through 4-sided walls is swept.

    The other options are :func:`mesh`'s. Raises :class:`Error` subclasses.
    """
    if counts is not None and len(counts) != 3:
        raise OptionsError(f"counts takes L, M, N, got {len(counts)} values")
    options = {
        "solid": int(solid),
        "size": None if size is None else float(size),
        "counts": None if counts is None else [int(c) for c in counts],
        "source": None if source is None else int(source),
        "method": method,
        "units": _metres(units),
        "skip_bad_welds": bool(skip_bad_welds),
        "max_nodes": int(max_nodes),
        "merge_tol": merge_tol,
        "weld_tol": weld_tol,
        "limits": [(str(k), float(v)) for k, v in (limits or {}).items()],
        "material": str(material),
    }
    point_file, rows = _welds_arg(points)
    with tempfile.TemporaryDirectory(prefix="weldmap-") as tmp:
        raw = _weldmap.sweep(_step_file(shape, tmp, 0), point_file, rows, options)
    result = HexMesh(raw)
    for w in result.warnings:
        _warnings.warn(w, MeshWarning, stacklevel=2)
    return result


class _Made:
    """What both meshes have: the extension's object, its report, warnings, files, repr."""

    def __init__(self, raw: Any) -> None:
        self._raw = raw

    @property
    def points(self) -> np.ndarray:
        """Node coordinates, N x 3 float64, model units."""
        return self._raw.points

    @cached_property
    def quality(self) -> dict:
        """Per-element quality: metric key (as in the report) to a float64 array."""
        return self._raw.quality

    @cached_property
    def report(self) -> dict:
        """The JSON report (as ``--report`` writes it)."""
        return json.loads(self._raw.report_json)

    @property
    def warnings(self) -> list:
        """The run's warnings (STEP reader, faces, assembly)."""
        return self._raw.warnings

    def write(self, path: PathLike) -> None:
        """Write the mesh to ``path``, the format by extension (every format the command
        line writes for it), or the report to a ``.json``. Nothing is left behind when it
        fails."""
        self._raw.write(os.fspath(path))

    def __repr__(self) -> str:
        return repr(self._raw)


class HexMesh(_Made):
    """A hex mesh made by :func:`sweep`; the arrays are read-only numpy views. Its points
    are the skin's nodes first, then the interior's; it writes .vtu .inp .bdf .msh, or
    .glb/.gltf of the skin."""

    @property
    def hexes(self) -> np.ndarray:
        """Hexahedra, H x 8 int64 node indices in VTK order."""
        return self._raw.hexes

    @property
    def skin_quads(self) -> np.ndarray:
        """The six walls' quads, S x 4 int64 indices into ``points``."""
        return self._raw.skin_quads

    @property
    def counts(self) -> tuple:
        """Hexes (L, M, N) along the block's three directions."""
        return tuple(self._raw.counts)

    @cached_property
    def load_nodes(self) -> dict:
        """Each point (load, weld) on a node: id to node index."""
        return self._raw.load_nodes

    def to_meshio(self) -> Any:
        """A ``meshio.Mesh`` of hexahedron cells with each metric as cell data."""
        import meshio

        return meshio.Mesh(
            np.asarray(self.points),
            [("hexahedron", np.asarray(self.hexes))],
            cell_data={k: [v] for k, v in self.quality.items()},
        )


class Mesh(_Made):
    """A mesh made by :func:`mesh`. The arrays are read-only numpy views of weldmap's mesh;
    :attr:`quality` is per quad; it writes .obj .glb .gltf .bdf .inp .vtu .msh."""

    @property
    def quads(self) -> np.ndarray:
        """Quads, M x 4 int64 node indices (0-based), counter-clockwise about the normal."""
        return self._raw.quads

    @property
    def triangles(self) -> np.ndarray:
        """Triangles of faces filled with triangles (``fallback="tri"``), T x 3 int64."""
        return self._raw.triangles

    @property
    def normals(self) -> np.ndarray:
        """Unit outward surface normals at the nodes, N x 3 float64."""
        return self._raw.normals

    @property
    def thickness(self) -> Optional[np.ndarray]:
        """A tapered sheet's thickness at each node (N float64, NaN on other parts' nodes),
        as the decks write it; None when no part is a tapered sheet."""
        t = self._raw.thickness
        return None if t is None else t.reshape(-1)

    @property
    def uv(self) -> np.ndarray:
        """Each node's (u, v) on its face's surface, N x 2 float64."""
        return self._raw.uv

    @cached_property
    def weld_nodes(self) -> dict:
        """Each weld on a node: id to node index."""
        return self._raw.weld_nodes


    @property
    def summary(self) -> dict:
        """The quality summary of the quads against the limits (the report's ``quality``)."""
        return self.report["quality"]

    @cached_property
    def parts(self) -> list:
        """The parts: ``{"name": str, "quads": indices into quads}`` each, in part order."""
        of = self._raw.quad_parts
        return [
            {"name": n, "quads": np.flatnonzero(of == k)}
            for k, n in enumerate(self._raw.part_names)
        ]

    @property
    def quad_faces(self) -> np.ndarray:
        """The STEP face each quad was meshed on (its index in the file), M int64."""
        return self._raw.quad_faces

    @property
    def connectors(self) -> np.ndarray:
        """Connectors between the sheets of an assembly: C x 2 node indices."""
        return self._raw.connectors

    @property
    def failed(self) -> list:
        """One message per face not meshed."""
        return self._raw.failed


    def to_meshio(self) -> Any:
        """A ``meshio.Mesh``: quad and triangle cells, normals, and each metric as cell
        data (NaN on triangles)."""
        import meshio

        cells, data = [], {}
        nq, nt = len(self.quads), len(self.triangles)
        if nq:
            cells.append(("quad", np.asarray(self.quads)))
        if nt:
            cells.append(("triangle", np.asarray(self.triangles)))
        for key, values in self.quality.items():
            data[key] = ([values] if nq else []) + ([np.full(nt, np.nan)] if nt else [])
        return meshio.Mesh(
            np.asarray(self.points),
            cells,
            point_data={"normals": np.asarray(self.normals)},
            cell_data=data,
        )

    def to_trimesh(self) -> Any:
        """A ``trimesh.Trimesh`` of the surface: each quad split along its 0-2 diagonal, the
        triangles as they are; nodes kept in order (no merging)."""
        import trimesh

        q = np.asarray(self.quads)
        tris = np.concatenate(
            [q[:, [0, 1, 2]], q[:, [0, 2, 3]], np.asarray(self.triangles)]
        ).reshape(-1, 3)
        return trimesh.Trimesh(
            vertices=np.asarray(self.points),
            faces=tris,
            vertex_normals=np.asarray(self.normals),
            process=False,
        )
