"""The Python package against the command line and tools nobody here wrote (cadquery,
build123d, OpenCASCADE, meshio, trimesh).

Needs the package installed (`pip install ./python`) and the binary built
(`cargo build --release`; `WELDMAP_BIN` overrides where it is).
"""

from __future__ import annotations

import gc
import os
import subprocess
import threading
import time
from pathlib import Path

import numpy as np
import pytest

import weldmap

REPO = Path(__file__).resolve().parents[2]
MODELS = REPO / "models"
BIN = Path(os.environ.get("WELDMAP_BIN", REPO / "target" / "release" / "weldmap"))


def cli(*args: str) -> subprocess.CompletedProcess:
    assert BIN.exists(), f"{BIN} not built: cargo build --release"
    return subprocess.run([str(BIN), *map(str, args)], capture_output=True, text=True)


def read_obj(path: Path):
    """Nodes (exactly as written: shortest round-trip decimals), quads, triangles and weld
    comments of an OBJ that weldmap wrote."""
    v, quads, tris, welds = [], [], [], {}
    for line in path.read_text().splitlines():
        if line.startswith("v "):
            v.append([float(c) for c in line.split()[1:4]])
        elif line.startswith("f "):
            ids = [int(c.split("//")[0]) - 1 for c in line.split()[1:]]
            (quads if len(ids) == 4 else tris).append(ids)
        elif line.startswith("# weld "):
            _, _, wid, _, node = line.split()
            welds[wid] = int(node) - 1
    as_ints = lambda rows, k: np.array(rows, dtype=np.int64).reshape(-1, k)  # noqa: E731
    return np.array(v).reshape(-1, 3), as_ints(quads, 4), as_ints(tris, 3), welds


def csv_rows(path: Path) -> list:
    """The rows of a weld CSV (its # comment lines left out), by column."""
    import csv

    return list(csv.DictReader(line for line in path.open() if not line.startswith("#")))


def assert_same_as_cli(m: weldmap.Mesh, obj: Path) -> None:
    points, quads, tris, welds = read_obj(obj)
    assert m.points.shape == points.shape
    assert np.array_equal(m.points, points), "nodes differ from the CLI's"
    assert np.array_equal(m.quads, quads), "quads differ from the CLI's"
    assert np.array_equal(m.triangles, tris), "triangles differ from the CLI's"
    assert m.weld_nodes == welds


def cadquery_panel():
    """The top face of a 120 x 80 plate with a 12 mm drain hole."""
    import cadquery as cq

    plate = cq.Workplane("XY").rect(120, 80).extrude(1).faces(">Z").workplane().hole(12)
    return plate.faces(">Z").val()


PANEL_WELDS = [("W1", -40.0, -25.0, 1.0), ("W2", 35.0, 20.0, 1.0), ("W3", 0.0, 28.0, 1.0)]


def test_cadquery_panel_in_memory_welds_on_nodes_and_same_as_cli(tmp_path, monkeypatch):
    import tempfile

    scratch = tmp_path / "scratch"
    scratch.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(scratch))
    face = cadquery_panel()
    m = weldmap.mesh(face, PANEL_WELDS, size=4)
    assert list(scratch.iterdir()) == [], "the temporary STEP file is left behind"
    assert len(m.quads) > 300 and len(m.triangles) == 0
    assert set(m.weld_nodes) == {"W1", "W2", "W3"}
    for wid, x, y, z in PANEL_WELDS:
        node = m.points[m.weld_nodes[wid]]
        assert np.linalg.norm(node - (x, y, z)) < 1e-6 * 4, (wid, node)
    # the same shape through a STEP file and the command line: the same mesh, bit for bit
    step, csv, obj = tmp_path / "panel.step", tmp_path / "welds.csv", tmp_path / "panel.obj"
    weldmap.write_step(face, step)
    csv.write_text("id,x,y,z\n" + "".join(f"{w},{x},{y},{z}\n" for w, x, y, z in PANEL_WELDS))
    r = cli("mesh", step, "--welds", csv, "--size", 4, "-o", obj)
    assert r.returncode == 0, r.stderr
    assert_same_as_cli(m, obj)


def fixtures_with_welds():
    for w in sorted(MODELS.glob("*_welds.*")):
        stem = w.name.split("_welds.")[0]
        steps = [MODELS / f"{stem}.step"]
        if not steps[0].exists():
            steps = sorted(MODELS.glob(f"{stem}_*.step"))
        yield pytest.param(steps, w, id=w.name)


@pytest.mark.parametrize("steps,welds", list(fixtures_with_welds()))
def test_every_fixture_with_welds_same_as_cli(tmp_path, steps, welds):
    obj = tmp_path / "cli.obj"
    r = cli("mesh", *steps, "--welds", welds, "--size", 5, "-o", obj)
    if r.returncode == 2:  # the CLI refuses it: so does the package, with its message
        with pytest.raises(weldmap.Error) as e:
            weldmap.mesh(steps if len(steps) > 1 else steps[0], welds, size=5)
        assert r.stderr.strip().endswith(str(e.value)), (r.stderr, str(e.value))
        return
    assert r.returncode in (0, 3), r.stderr
    with pytest.warns() if r.returncode == 3 else _nothing():
        m = weldmap.mesh(steps if len(steps) > 1 else steps[0], welds, size=5)
    assert (r.returncode == 3) == bool(m.failed)
    assert_same_as_cli(m, obj)


class _nothing:
    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False


@pytest.mark.parametrize(
    "stem", ["bearing_sector", "bspline_top_block", "lofted_block", "holed_block", "l_ring", "t_arc"]
)
def test_sweep_same_as_cli(tmp_path, stem):
    step, loads = MODELS / f"{stem}.step", MODELS / f"{stem}_loads.csv"
    vtu, py_vtu = tmp_path / "cli.vtu", tmp_path / "py.vtu"
    r = cli("sweep", step, "--welds", loads, "--size", 5, "-o", vtu)
    assert r.returncode == 0, r.stderr
    h = weldmap.sweep(step, loads, size=5)
    h.write(py_vtu)
    assert py_vtu.read_bytes() == vtu.read_bytes()
    import meshio

    back = meshio.read(vtu)
    assert np.array_equal(back.points, h.points)
    assert np.array_equal(back.cells_dict["hexahedron"], h.hexes)
    assert sorted(h.load_nodes) == sorted(r["id"] for r in csv_rows(loads))
    assert h.quality["scaled_jacobian"].min() > 0


def test_sweep_of_a_cadquery_solid_and_its_source():
    """A cadquery block with a bore, passed as the shape: swept top to bottom, every hex the
    right way round, its volume OpenCASCADE's; a source that is none of its faces is refused."""
    import cadquery as cq

    block = cq.Workplane("XY").box(60, 40, 30).faces(">Z").workplane().hole(16).val()
    h = weldmap.sweep(block, size=5)
    assert h.quality["scaled_jacobian"].min() > 0.5
    p = h.points[h.hexes]
    # hex volumes by the divergence theorem over the 12 triangles of each hex's faces
    faces = [[0, 3, 2, 1], [4, 5, 6, 7], [0, 1, 5, 4], [1, 2, 6, 5], [2, 3, 7, 6], [3, 0, 4, 7]]
    vol = 0.0
    for f in faces:
        c = p[:, f].mean(axis=1)
        for k in range(4):
            a, b = p[:, f[k]], p[:, f[(k + 1) % 4]]
            vol += np.einsum("ij,ij->i", c, np.cross(a, b)).sum() / 6.0
    assert abs(vol - block.Volume()) <= 0.01 * block.Volume()
    with pytest.raises(weldmap.Error, match="--source 99 is not one of its faces"):
        weldmap.sweep(block, size=5, source=99)


def test_meshio_round_trip(tmp_path):
    m = weldmap.mesh(MODELS / "hat_channel.step", MODELS / "hat_channel_welds.csv", size=5)
    import meshio

    mm = m.to_meshio()
    mm.write(tmp_path / "a.vtu")
    back = meshio.read(tmp_path / "a.vtu")
    assert np.array_equal(back.points, m.points)
    assert np.array_equal(back.cells_dict["quad"], m.quads)
    assert np.allclose(back.cell_data_dict["distortion"]["quad"], m.quality["distortion"])
    # and weldmap's own VTU and msh, read by meshio
    for ext in ("vtu", "msh"):
        m.write(tmp_path / f"b.{ext}")
        b = meshio.read(tmp_path / f"b.{ext}")
        assert len(b.points) == len(m.points)
        assert sum(len(c.data) for c in b.cells if c.type == "quad") == len(m.quads)


def test_trimesh_area_matches_opencascade():
    from OCP.BRepGProp import BRepGProp
    from OCP.GProp import GProp_GProps

    face = cadquery_panel()
    m = weldmap.mesh(face, size=3)
    t = m.to_trimesh()
    props = GProp_GProps()
    BRepGProp.SurfaceProperties_s(face.wrapped, props)
    assert abs(t.area - props.Mass()) < 0.01 * props.Mass()
    assert len(t.vertices) == len(m.points)


def test_build123d_shape():
    import build123d as bd

    with bd.BuildPart() as part:
        bd.Box(80, 50, 2)
        with bd.Locations((20, 0, 0)):
            bd.Hole(6)
    top = part.part.faces().sort_by(bd.Axis.Z)[-1]
    m = weldmap.mesh(top, {"A": (-20, 10, 1), "B": (-20, -10, 1)}, size=4)
    assert set(m.weld_nodes) == {"A", "B"}
    assert np.linalg.norm(m.points[m.weld_nodes["A"]] - (-20, 10, 1)) < 1e-5
    assert len(m.quads) > 100
    # a whole build123d part, every face of the solid as it is
    whole = weldmap.mesh(part, size=6, skin="all")
    assert len(np.unique(whole.quad_faces)) == len(part.part.faces())
    assert whole.report["sheet"] is None


def test_a_sheet_solid_is_meshed_as_its_mid_surface(tmp_path):
    import build123d as bd

    # a 2 mm plate with a hole: a sheet solid, its mid-surface z = 0 (build123d centres the box)
    with bd.BuildPart() as part:
        bd.Box(80, 50, 2)
        with bd.Locations((20, 0, 0)):
            bd.Hole(6)
    m = weldmap.mesh(part, {"A": (-20, 10, 1), "B": (-20, -10, -1)}, size=4)
    sheet = m.report["sheet"]
    assert sheet["skin"] == "mid" and np.allclose(sheet["thickness"], 2.0, atol=1e-9)
    assert np.abs(m.points[:, 2]).max() < 1e-9
    hole = np.pi * 6.0**2  # Hole(6) is a radius
    area = 0.5 * np.linalg.norm(np.cross(m.points[m.quads[:, 2]] - m.points[m.quads[:, 0]],
                                         m.points[m.quads[:, 3]] - m.points[m.quads[:, 1]]), axis=1).sum()
    assert abs(area / (80 * 50 - hole) - 1) < 0.01
    # the welds given on either skin are on the mid-surface's nodes below them
    assert np.linalg.norm(m.points[m.weld_nodes["A"]] - (-20, 10, 0)) < 1e-6
    assert np.linalg.norm(m.points[m.weld_nodes["B"]] - (-20, -10, 0)) < 1e-6
    # the deck's PSHELL T is the measured thickness, as the CLI writes it
    out = tmp_path / "plate.bdf"
    m.write(out)
    assert {float(l[24:32]) for l in open(out) if l.startswith("PSHELL ")} == {2.0}
    assert weldmap.mesh(part, size=4, skin="outer").report["sheet"]["skin"] == "outer"
    assert m.thickness is None  # not tapered: the PSHELL's thickness holds
    with pytest.raises(weldmap.OptionsError, match="unknown skin 'middle'"):
        weldmap.mesh(part, size=4, skin="middle")


def test_a_tapered_sheet_has_its_thickness_at_the_nodes():
    # the wedge: its top rises from 1.0 at x = 0 to 1.5 at x = 120 over a flat bottom
    m = weldmap.mesh(MODELS / "sheet_wedge.step", size=5)
    t = m.thickness
    assert t is not None and t.shape == (len(m.points),)
    want = 1.0 + 0.5 * m.points[:, 0] / 120
    assert np.abs(t / want - 1).max() < 0.02
    assert np.abs(m.points[:, 2] / (0.5 * want) - 1).max() < 0.05


def test_welds_as_arrays_tuples_and_dicts_agree():
    step = MODELS / "hat_channel.step"
    rows = csv_rows(MODELS / "hat_channel_welds.csv")
    pts = np.array([[float(r["x"]), float(r["y"]), float(r["z"])] for r in rows])
    a = weldmap.mesh(step, pts, size=5)
    b = weldmap.mesh(step, [tuple(p) for p in pts], size=5)
    c = weldmap.mesh(step, {str(k + 1): p for k, p in enumerate(pts)}, size=5)
    assert np.array_equal(a.points, b.points) and np.array_equal(a.points, c.points)
    assert a.weld_nodes == b.weld_nodes == c.weld_nodes
    assert len(a.weld_nodes) == len(rows)


def test_assembly_of_placed_parts_has_connectors(tmp_path):
    step, welds = MODELS / "placed_plates.step", MODELS / "placed_plates_welds.csv"
    m = weldmap.mesh(step, welds, size=5)
    assert len(m.parts) == 2 and len(m.connectors) > 0
    assert sum(len(p["quads"]) for p in m.parts) == len(m.quads)
    obj = tmp_path / "cli.obj"
    assert cli("mesh", step, "--welds", welds, "--size", 5, "-o", obj).returncode == 0
    assert_same_as_cli(m, obj)


def test_bad_input_raises_the_cli_message(tmp_path):
    missing = tmp_path / "missing.step"
    r = cli("mesh", missing, "--size", 5, "-o", tmp_path / "x.obj")
    with pytest.raises(weldmap.InputError) as e:
        weldmap.mesh(missing, size=5)
    assert r.returncode == 2 and r.stderr.strip() == f"weldmap: {e.value}"
    with pytest.raises(weldmap.OptionsError, match="give a size or counts"):
        weldmap.mesh(MODELS / "hat_channel.step")
    with pytest.raises(weldmap.OptionsError, match="unknown method 'nearest'"):
        weldmap.mesh(MODELS / "hat_channel.step", size=5, method="nearest")
    with pytest.raises(weldmap.OptionsError, match="limit max_skwe"):
        weldmap.mesh(MODELS / "hat_channel.step", size=5, limits={"max_skwe": 40})
    with pytest.raises(weldmap.WeldError, match="weld 2: give"):
        weldmap.mesh(MODELS / "hat_channel.step", [(0, 0, 0), ("a", 1)], size=5)
    with pytest.raises(weldmap.WeldError, match="weld 2: a point is three numbers"):
        weldmap.mesh(MODELS / "hat_channel.step", [(0, 0, 0), ("a", 1, 2)], size=5)
    # a weld far from every face: its nearest face is not meshed, naming the weld, as the
    # CLI reports it (exit 3, the other faces written)
    far = tmp_path / "far.csv"
    far.write_text("id,x,y,z\nFAR,1000,1000,1000\n")
    r = cli("mesh", MODELS / "hat_channel.step", "--welds", far, "--size", 5, "-o", tmp_path / "y.obj")
    with pytest.warns(weldmap.MeshWarning, match="weld FAR"):
        m = weldmap.mesh(MODELS / "hat_channel.step", far, size=5)
    assert r.returncode == 3 and len(m.failed) == 1
    assert f"weldmap: {m.failed[0]}" in r.stderr.splitlines()
    # a weld file with a bad number: refused with the file and line
    bad = tmp_path / "bad.csv"
    bad.write_text("id,x,y,z\nA,0,0,0\nB,x,1,2\n")
    r = cli("mesh", MODELS / "hat_channel.step", "--welds", bad, "--size", 5, "-o", tmp_path / "z.obj")
    with pytest.raises(weldmap.InputError) as e:
        weldmap.mesh(MODELS / "hat_channel.step", bad, size=5)
    assert r.returncode == 2 and r.stderr.strip() == f"weldmap: {e.value}"
    assert str(e.value).startswith(f"{bad}:3:")
    with pytest.raises(weldmap.OptionsError, match="cannot mesh a dict"):
        weldmap.mesh({"not": "a shape"}, size=5)
    # nothing is left behind by a write that fails
    m = weldmap.mesh(MODELS / "hat_channel.step", size=5)
    with pytest.raises(weldmap.OptionsError, match="unknown output format"):
        m.write(tmp_path / "x.stl")
    assert not (tmp_path / "x.stl").exists()


def test_arrays_are_read_only_views_that_keep_the_mesh():
    pts = weldmap.mesh(MODELS / "hat_channel.step", size=5).points
    gc.collect()
    assert pts.shape[1] == 3 and np.isfinite(pts).all()
    assert not pts.flags.writeable and not pts.flags.owndata
    with pytest.raises(ValueError):
        pts[0, 0] = 1.0


def test_meshing_releases_the_gil():
    """Python threads run while a mesh is made: the meshing holds no GIL. A thread holding
    it would let the other run at most once per switch interval (5 ms) at its start, so the
    ticks counted are those well inside the call."""
    ticks = []
    done = threading.Event()

    def tick():
        while not done.is_set():
            ticks.append(time.perf_counter())
            done.wait(0.001)

    t = threading.Thread(target=tick)
    t.start()
    t0 = time.perf_counter()
    m = weldmap.mesh(MODELS / "bspline_panel.step", size=0.2, method="plain")
    t1 = time.perf_counter()
    done.set()
    t.join()
    assert len(m.quads) == 600_000
    inside = sum(1 for x in ticks if t0 + 0.02 < x < t1)
    assert inside >= 3, f"the other thread ticked {inside} times in {t1 - t0:.3f} s of meshing"


def test_write_every_format(tmp_path):
    m = weldmap.mesh(MODELS / "hat_channel.step", MODELS / "hat_channel_welds.csv", size=5)
    for ext in ("obj", "glb", "gltf", "bdf", "inp", "vtu", "msh", "json"):
        m.write(tmp_path / f"hat.{ext}")
        assert (tmp_path / f"hat.{ext}").stat().st_size > 0
    import trimesh

    scene = trimesh.load(tmp_path / "hat.glb")
    faces = [g for n, g in scene.geometry.items() if n.startswith("face") and hasattr(g, "faces")]
    area = sum(g.area for g in faces)
    assert sum(len(g.faces) for g in faces) == 2 * len(m.quads)
    assert abs(area - m.to_trimesh().area * 1e-6) < 1e-6 * area  # metres, f32
    assert m.report["quads"] == len(m.quads)


def test_readme_example_runs_as_written(tmp_path, monkeypatch):
    """The README's Python block, run as written in a fresh directory: it writes a GLB the
    Khronos-conformant reader (trimesh's) loads, with the welds on nodes."""
    import re

    readme = (REPO / "README.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", readme, flags=re.S)
    assert len(blocks) == 1, "one Python example in the README"
    code = blocks[0]
    assert len(code.strip().splitlines()) <= 12
    monkeypatch.chdir(tmp_path)
    scope: dict = {}
    exec(compile(code, "README.md", "exec"), scope)
    import trimesh

    scene = trimesh.load(tmp_path / "floor.glb")
    assert "welds" in scene.geometry
    # and the Khronos validator finds no error in it (scripts/validate_gltf.mjs, npm ci)
    r = subprocess.run(
        ["node", str(REPO / "scripts" / "validate_gltf.mjs"), str(tmp_path / "floor.glb")],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 0 and '"errors":0' in r.stdout, r.stdout + r.stderr
    assert len(scope["m"].weld_nodes) == 3 and len(scope["m"].triangles) == 0


def test_assembly_of_two_files_same_as_cli(tmp_path):
    hat, floor = MODELS / "hat_floor_hat.step", MODELS / "hat_floor_floor.step"
    welds = MODELS / "hat_floor_welds.csv"
    m = weldmap.assembly([hat, floor], welds, size=5, thickness=[1.2, 0.8])
    assert [p["name"] for p in m.parts] == ["P1_hat_floor_hat", "P2_hat_floor_floor"]
    assert len(m.connectors) == len(csv_rows(welds))
    obj, bdf = tmp_path / "cli.obj", tmp_path / "cli.bdf"
    r = cli("mesh", hat, floor, "--welds", welds, "--size", 5, "--thickness", "1.2,0.8", "-o", obj, "-o", bdf)
    assert r.returncode == 0, r.stderr
    assert_same_as_cli(m, obj)
    m.write(tmp_path / "py.bdf")
    assert (tmp_path / "py.bdf").read_bytes() == bdf.read_bytes()
    with pytest.raises(weldmap.OptionsError, match="list of parts"):
        weldmap.assembly(hat, welds, size=5)
