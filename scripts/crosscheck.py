#!/usr/bin/env python3
"""Cross-check weldmap's output with tools nobody here wrote.

For every fixture in models/ (with its welds where it has them) this runs
`weldmap mesh ... -o` in every format, then checks:
  * meshio reads .bdf .inp .vtu .msh with the report's node and quad counts;
  * trimesh loads the .glb and .obj with 2 triangles per quad;
  * gmsh's minSIGE quality on our .msh equals our scaled Jacobian per element (1e-6);
  * OpenCASCADE (cadquery's OCP) finds every node on the face (distance <= 1e-6 x face size,
    inside or on the face), every weld on a node, and the mesh area within 1% of the face's;
  * on the multi-face shells: no duplicate node, every edge in one or two elements, and every
    edge in one element only on the free boundary OpenCASCADE finds (ShapeAnalysis_FreeBounds);
  * faces filled with triangles (--fallback tri): meshio and trimesh count them, and gmsh's
    maxEdge / (2 sqrt3 innerRadius) equals our triangle aspect ratio;
  * the Khronos glTF validator (npm gltf-validator) reports 0 errors on every .glb and .gltf;
  * tolerant STEP reading: on files made from a fixture the way parser-robustness corpora are
    (a comment before the header, a malformed entity the geometry does not need, a missing end,
    a BOM, CRLF, ...), weldmap reads at least the faces OpenCASCADE's STEP reader reads;
  * sheet solids (scripts/make_sheets.py): every node of the mid-surface inside the solid at
    t/2 from its boundary (OpenCASCADE distance), its area, PSHELL T, the lap's CWELD gaps;
  * the stamped panels (scripts/panels.py) at sizes 5 and 8: quads only, conforming, every
    weld placed, element centres within 0.1 x size of the CAD surface (OpenCASCADE distance)
    and the failing share of PANEL_TARGETS, with gmsh's quad-dominant figures printed beside.

Usage: python scripts/crosscheck.py [--weldmap target/release/weldmap] [--size 2.5]
Needs: pip install -r scripts/requirements.txt; (cd scripts && npm install)
"""
import argparse
import csv
import json
import os
import re
import subprocess
import sys
import tempfile

import cadquery as cq
import gmsh
import meshio
import numpy as np
import trimesh
from OCP.BRep import BRep_Tool
from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeVertex
from OCP.BRepExtrema import BRepExtrema_DistShapeShape
from OCP.ShapeAnalysis import ShapeAnalysis_FreeBounds
from OCP.BRepClass import BRepClass_FaceClassifier
from OCP.GeomAPI import GeomAPI_ProjectPointOnSurf
from OCP.gp import gp_Pnt
from OCP.TopAbs import TopAbs_IN, TopAbs_ON

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
MODELS = os.path.join(ROOT, "models")
FIXTURES = [
    "semi_annulus",
    "bspline_panel",
    "trimmed_bspline",
    "six_edges",
    "three_sided",
    "quarter_cylinder",
    "full_cylinder",
    "cone_sector",
    # multi-face shells: one conforming mesh over all faces
    "bent_flange",
    "hat_channel",
    "patch_panel",
    "t_flange",
    # a section of a cone: edges on HYPERBOLA entities (read as rational B-splines)
    "hyperbola_face",
    # a band of a cylinder written as two circles and no seam (weldmap adds one)
    "seamless_band",
    # sphere faces round and through a pole (a chart of their own), a flat ring of two circles
    "domed_can",
    "domed_can_no_seam",
    "washer_seat",
    # faces with holes: a washer round each
    "plate_with_hole",
    "holed_flange",
    # faces that cannot be mapped, filled with triangles (--fallback tri)
    "twin_holes",
    "twin_hole_flange",
]
EXTRA = {"twin_holes": ["--fallback", "tri"], "twin_hole_flange": ["--fallback", "tri"]}
FORMATS = ["obj", "glb", "gltf", "bdf", "inp", "vtu", "msh"]


class Checks:
    def __init__(self):
        self.failed = []
        self.passed = 0

    def check(self, name, ok, detail=""):
        if ok:
            self.passed += 1
        else:
            self.failed.append(f"{name}: {detail}")
        print(f"  {'ok  ' if ok else 'FAIL'} {name}{(' — ' + detail) if detail else ''}")


def quads_of(mesh):
    return sum(len(c.data) for c in mesh.cells if c.type == "quad")


def tris_of(mesh):
    return sum(len(c.data) for c in mesh.cells if c.type == "triangle")


def occ_shape(name):
    return cq.importers.importStep(os.path.join(MODELS, f"{name}.step")).val()


def free_boundary_distance(shape, pts):
    """Distance from each point to the shell's free boundary as OpenCASCADE finds it."""
    free = ShapeAnalysis_FreeBounds(shape.wrapped, 1e-6)
    bounds = cq.Compound.makeCompound([cq.Shape.cast(free.GetClosedWires()), cq.Shape.cast(free.GetOpenWires())])
    out = []
    for p in pts:
        v = BRepBuilderAPI_MakeVertex(gp_Pnt(*map(float, p))).Vertex()
        d = BRepExtrema_DistShapeShape(v, bounds.wrapped)
        out.append(d.Value() if d.IsDone() else float("inf"))
    return np.array(out)


def mutated_step_files(tmp):
    """A fixture's STEP text changed the ways parser-robustness corpora change files."""
    s = open(os.path.join(MODELS, "semi_annulus.step"), encoding="utf-8").read()
    k = s.rindex("ENDSEC;")
    cases = {
        "comment_before_header": "/* written by hand */\n" + s,
        "malformed_unit_context": s.replace("SI_UNIT($,.RADIAN.) );", "SI_UNIT($,.RADIAN.) ;", 1),
        "malformed_product": s.replace("#100 = PRODUCT_RELATED_PRODUCT_CATEGORY('part',$,(#7));",
                                       "#100 = PRODUCT_RELATED_PRODUCT_CATEGORY('part',$,(#7,,));", 1),
        "dollar_in_list": s.replace("('part',$,(#7));", "('part',$,(#7,$));", 1),
        "missing_end_iso": s.replace("END-ISO-10303-21;", ""),
        "missing_endsec": s[:k],
        "utf8_bom": "\ufeff" + s,
        "crlf": s.replace("\n", "\r\n"),
        "x2_escape": s.replace("FILE_NAME('", "FILE_NAME('\\X2\\00E4\\X0\\", 1),
        "ap203_schema": s.replace("AUTOMOTIVE_DESIGN { 1 0 10303 214 1 1 1 1 }", "CONFIG_CONTROL_DESIGN", 1),
        "long_string": s[:k] + "#900=PRODUCT_CATEGORY('" + "x" * 40000 + "','');\n" + s[k:],
        "malformed_header": s.replace("FILE_NAME('", "FILE_NAME(,,'", 1),
        "deep_list_unused": s[:k] + "#900=PRODUCT_CATEGORY(" + "(" * 200 + "1" + ")" * 200 + ");\n" + s[k:],
    }
    out = []
    for name, text in cases.items():
        path = os.path.join(tmp, f"tolerant_{name}.step")
        with open(path, "w", encoding="utf-8", newline="") as f:
            f.write(text)
        out.append((name, path))
    return out


def occ_faces(path):
    """Faces OpenCASCADE's STEP reader gets from a file (0 when it reads none), each distinct
    face once: a placed instance (its own location) counts, the same face reached again through
    a second root does not (AP209 files give one solid as the roots of two representations,
    and an explorer would count its faces twice)."""
    from OCP.IFSelect import IFSelect_RetDone
    from OCP.STEPControl import STEPControl_Reader
    from OCP.TopAbs import TopAbs_FACE
    from OCP.TopExp import TopExp
    from OCP.TopTools import TopTools_IndexedMapOfShape
    r = STEPControl_Reader()
    if r.ReadFile(path) != IFSelect_RetDone:
        return 0
    r.TransferRoots()
    faces = TopTools_IndexedMapOfShape()
    TopExp.MapShapes_s(r.OneShape(), TopAbs_FACE, faces)
    return faces.Extent()


def occ_part_vertices(path):
    """Each placed shell's vertices as OpenCASCADE's STEP reader places them (n x 3 arrays),
    every placed shell once (a solid's voids are shells of their own, as weldmap lists them; a
    shell reached again through a second root, as AP209 files give one solid, is the same
    placed shell); None when a shell has none (OpenCASCADE reads AP242's faces of triangles as
    triangulations without vertices: nothing to compare with)."""
    from OCP.BRep import BRep_Tool
    from OCP.IFSelect import IFSelect_RetDone
    from OCP.STEPControl import STEPControl_Reader
    from OCP.TopAbs import TopAbs_SHELL, TopAbs_VERTEX
    from OCP.TopExp import TopExp
    from OCP.TopoDS import TopoDS
    from OCP.TopTools import TopTools_IndexedMapOfShape
    r = STEPControl_Reader()
    if r.ReadFile(path) != IFSelect_RetDone:
        return None
    r.TransferRoots()
    shells = TopTools_IndexedMapOfShape()
    TopExp.MapShapes_s(r.OneShape(), TopAbs_SHELL, shells)
    out = []
    for k in range(1, shells.Extent() + 1):
        vs = TopTools_IndexedMapOfShape()
        TopExp.MapShapes_s(shells.FindKey(k), TopAbs_VERTEX, vs)
        pts = [BRep_Tool.Pnt_s(TopoDS.Vertex_s(vs.FindKey(i))) for i in range(1, vs.Extent() + 1)]
        if not pts:
            return None
        out.append(np.array([[p.X(), p.Y(), p.Z()] for p in pts]))
    return out


def boxes_of(vertices):
    """The box round each array of vertices, sorted (None stays None)."""
    if vertices is None:
        return None
    return sorted(tuple(v.min(axis=0)) + tuple(v.max(axis=0)) for v in vertices)


def occ_part_boxes(path):
    """The box round each placed shell's vertices as OpenCASCADE's STEP reader places them,
    sorted; None when a shell has no vertex (`occ_part_vertices`)."""
    return boxes_of(occ_part_vertices(path))


PART_LINE = re.compile(r"part (.+?): faces (\d+)\.\.(\d+), origin \(([^)]*)\), vertices within \(([^)]*)\) . \(([^)]*)\)")
VERTEX_LINE = re.compile(r"^  vertex \d+: \(([^)]*)\)", re.M)
FACE_LINE = re.compile(r"^face (\d+) ", re.M)


def inspect_parts(stdout):
    """The parts `weldmap inspect` lists: (name, box round its vertices, its faces' vertices
    as an n x 3 array) each, in mm (weldmap gives the file's unit, which its first line
    states; OpenCASCADE millimetres)."""
    unit = re.search(r"length unit ([0-9.eE+-]+) mm", stdout)
    k = float(unit.group(1)) if unit else 1.0
    # each face's block of lines, from its "face N" line to the next
    starts = [(int(m.group(1)), m.start()) for m in FACE_LINE.finditer(stdout)]
    ends = [s for _, s in starts[1:]] + [len(stdout)]
    verts = {}
    for (face, a), b in zip(starts, ends):
        verts[face] = [[k * float(x) for x in m.group(1).split(",")]
                       for m in VERTEX_LINE.finditer(stdout, a, b)]
    out = []
    for m in PART_LINE.finditer(stdout):
        lo = [k * float(x) for x in m.group(5).split(",")]
        hi = [k * float(x) for x in m.group(6).split(",")]
        pts = [p for f in range(int(m.group(2)), int(m.group(3))) for p in verts.get(f, [])]
        out.append((m.group(1), tuple(lo) + tuple(hi), np.array(pts, dtype=float).reshape(-1, 3)))
    return out


def weldmap_part_boxes(weldmap, path):
    """weldmap inspect's parts: (name, box round the vertices) each, or None if it fails."""
    run = subprocess.run([weldmap, "inspect", path], capture_output=True, text=True)
    if run.returncode != 0:
        return None
    return [(name, box) for name, box, _ in inspect_parts(run.stdout)]


def match_parts(ours, theirs, tol):
    """Is every part of ours placed as one of OpenCASCADE's shells, each shell used once: every
    vertex of the part within tol of a vertex of that shell? (OpenCASCADE's shells may hold
    more vertices: its ShapeFix splits closed edges and seams, so boxes round the vertices can
    differ where the placements agree.) Returns the names of the parts that match none (all
    of ours when the counts differ)."""
    if ours is None or theirs is None or len(ours) != len(theirs):
        return [name for name, _ in ours or []] or ["(no part)"]
    free = list(range(len(theirs)))
    unmatched = []
    for name, pts in ours:
        # the nearest fit among the shells not yet taken, the smaller shell on a tie
        fits = []
        for j in free:
            d = np.sqrt(((pts[:, None, :] - theirs[j][None, :, :]) ** 2).sum(axis=2)).min(axis=1)
            worst = float(d.max()) if len(d) else 0.0
            if worst <= tol:
                fits.append((worst, len(theirs[j]), j))
        hit = min(fits)[2] if fits else None
        if hit is None:
            unmatched.append(name)
        else:
            free.remove(hit)
    return unmatched


def compare_boxes(ours, theirs):
    """Largest difference between two lists of boxes, each of ours matched to the nearest of
    theirs not yet matched (inf when their counts differ). Not by sorting: a coordinate of
    -1e-16 against 0 would pair boxes that are not the same."""
    if ours is None or theirs is None or len(ours) != len(theirs):
        return float("inf")
    if not len(ours):
        return 0.0
    a, b = np.array(ours, dtype=float), np.array(theirs, dtype=float)
    d = np.abs(a[:, None, :] - b[None, :, :]).max(axis=2)
    worst, free = 0.0, np.ones(len(b), dtype=bool)
    # the closest pairs first, so a near-miss cannot take another box's match
    for i in np.argsort(d.min(axis=1)):
        j = int(np.argmin(np.where(free, d[i], np.inf)))
        worst, free[j] = max(worst, float(d[i, j])), False
    return worst


def check_placements(c, weldmap):
    """Every instance of a STEP assembly where OpenCASCADE puts it: the box round each placed
    part's vertices equal within 1e-6 x the model's size, one part per OpenCASCADE solid."""
    print("STEP assemblies placed as OpenCASCADE places them:")
    for f in PLACED:
        path = os.path.join(MODELS, f)
        theirs = occ_part_boxes(path)
        ours = weldmap_part_boxes(weldmap, path)
        size = max(np.ptp(np.array(theirs)[:, :3].tolist() + np.array(theirs)[:, 3:].tolist(), axis=0)) if theirs else 1.0
        diff = compare_boxes([b for _, b in ours] if ours is not None else None, theirs)
        c.check(f"{f}: {len(ours or [])} parts placed as OpenCASCADE's {len(theirs or [])}",
                diff <= 1e-6 * size, f"largest difference {diff:.2e} (model size {size:.1f})")


def check_tolerant_reading(c, weldmap, tmp):
    print("tolerant STEP reading against OpenCASCADE:")
    both = occ_only = 0
    for name, path in mutated_step_files(tmp):
        occ = occ_faces(path)
        run = subprocess.run([weldmap, "inspect", path], capture_output=True, text=True)
        first = run.stdout.splitlines()[0] if run.returncode == 0 and run.stdout else ""
        ours = int(first.split(": ")[1].split(" ")[0]) if " face(s)" in first else 0
        both += occ > 0 and ours > 0
        occ_only += occ > 0 and ours == 0
        c.check(f"{name}: weldmap reads {ours} face(s), OpenCASCADE {occ}", ours >= occ,
                f"weldmap {ours}: {run.stderr.strip()[:200]}")
    print(f"  OpenCASCADE and weldmap both read {both} file(s); OpenCASCADE alone {occ_only}")


# The stamped panels (issue #19) and the targets each meets today (scripts/panels.py measures
# them and gmsh's quad-dominant meshes the same way): (panel, size, largest failing share).
PANEL_TARGETS = [("stamped_pan", 8.0, 0.01), ("stamped_pan", 5.0, 0.01),
                 ("rounded_plate", 8.0, 0.01), ("rounded_plate", 5.0, 0.01),
                 ("pan_flange", 8.0, 0.01), ("pan_flange", 5.0, 0.01),
                 ("hat_end_flanges", 8.0, 0.01), ("hat_end_flanges", 5.0, 0.01)]


def check_panels(c, weldmap, tmp):
    """Each panel against OpenCASCADE: quads only, conforming, every weld on a node, element
    centres within 0.1 x size of the CAD surface, failing share; gmsh's figures printed beside."""
    import panels
    for name, size, most in PANEL_TARGETS:
        print(f"{name} at size {size:g}:")
        shape = occ_shape(name)
        mesh, report, _ = panels.run_weldmap(weldmap, name, size, tmp)
        ours = panels.measure(mesh.points, mesh.cells, shape)
        ours.update(panels.conformity(mesh.points, mesh.cells, shape, size))
        gm, _ = panels.run_gmsh(name, size, tmp)
        theirs = panels.measure(gm.points, gm.cells, shape)
        print(f"  gmsh quad-dominant: {theirs['quads']} quads + {theirs['triangles']} triangles, "
              f"{100 * theirs['failing_share']:.2f} % failing, min angle {theirs['min_angle']:.1f}, "
              f"centre deviation {theirs['centre_deviation'] / size:.3f} x size (no weld honoured)")
        c.check("quads only", ours["triangles"] == 0, f"{ours['triangles']} triangles")
        c.check("conforming", ours["duplicate_nodes"] == 0 and ours["crack_edges"] == 0
                and ours["over_shared_edges"] == 0, str({k: ours[k] for k in ("duplicate_nodes", "crack_edges", "over_shared_edges")}))
        c.check("element centres within 0.1 x size of the surface (OCC)", ours["centre_deviation"] <= 0.1 * size,
                f"{ours['centre_deviation']:.3f}")
        c.check(f"failing share <= {100 * most:g} %", ours["failing_share"] <= most,
                f"{ours['failing']} of {ours['elements']} ({100 * ours['failing_share']:.2f} %)")
        c.check("min corner angle >= 30 deg", ours["min_angle"] >= 30.0, f"{ours['min_angle']:.1f}")
        welds = [w for f in report["faces"] for w in f["welds"]]
        skipped = sum(len(f["skipped_welds"]) for f in report["faces"])
        c.check("every weld placed", skipped == 0 and len(welds) > 0, f"{len(welds)} placed, {skipped} skipped")
        print(f"  weldmap: {ours['quads']} quads, {100 * ours['failing_share']:.2f} % failing, "
              f"min angle {ours['min_angle']:.1f}, centre deviation {ours['centre_deviation'] / size:.3f} x size")


SOLIDS = ["bearing_sector", "lofted_block", "bspline_top_block", "holed_block", "l_ring", "holed_bracket", "t_arc"]
HEX_SIGN = np.array([[-1, -1, -1], [1, -1, -1], [1, 1, -1], [-1, 1, -1],
                     [-1, -1, 1], [1, -1, 1], [1, 1, 1], [-1, 1, 1]], float)
HEX_CORNERS = [[0, 1, 3, 4], [1, 2, 0, 5], [2, 3, 1, 6], [3, 0, 2, 7],
               [4, 7, 5, 0], [5, 4, 6, 1], [6, 5, 7, 2], [7, 6, 4, 3]]


def hex_det_j(P, r, s, t):
    """det J of trilinear hexes P (n x 8 x 3, VTK order) at (r, s, t) in [-1, 1]^3."""
    a, b, c = HEX_SIGN[:, 0], HEX_SIGN[:, 1], HEX_SIGN[:, 2]
    jr = np.einsum("ekd,k->ed", P, a * (1 + b * s) * (1 + c * t) / 8)
    js = np.einsum("ekd,k->ed", P, b * (1 + a * r) * (1 + c * t) / 8)
    jt = np.einsum("ekd,k->ed", P, c * (1 + a * r) * (1 + b * s) / 8)
    return np.einsum("ed,ed->e", jr, np.cross(js, jt))


def hex_scaled_jacobian(P):
    """Verdict's: min over the corners of e1.(e2 x e3) / (|e1||e2||e3|)."""
    out = []
    for c, a, b, d in HEX_CORNERS:
        e1, e2, e3 = P[:, a] - P[:, c], P[:, b] - P[:, c], P[:, d] - P[:, c]
        out.append(np.einsum("ed,ed->e", e1, np.cross(e2, e3))
                   / (np.linalg.norm(e1, axis=1) * np.linalg.norm(e2, axis=1) * np.linalg.norm(e3, axis=1)))
    return np.min(out, axis=0)


def check_solids(c, weldmap, tmp, gltf_files):
    """Hex blocks: every deck read by meshio with the report's counts; our scaled Jacobian
    recomputed; gmsh's minSJ per hex (for trilinear hexes gmsh gives min det J at the corners
    over det J at the centre, not Verdict's corner measure: both are checked); every node in or
    on the solid (BRepClass3d_SolidClassifier); volume and points against OpenCASCADE."""
    from OCP.BRepClass3d import BRepClass3d_SolidClassifier
    from OCP.BRepGProp import BRepGProp
    from OCP.GProp import GProp_GProps
    for name in SOLIDS:
        print(f"{name} ({'hex block' if name in SOLIDS[:3] else 'sweep'}):")
        out = {e: os.path.join(tmp, f"{name}_hex.{e}") for e in ["vtu", "inp", "bdf", "msh", "glb"]}
        report = os.path.join(tmp, f"{name}_hex.json")
        cmd = [weldmap, "sweep", os.path.join(MODELS, f"{name}.step"), "--welds",
               os.path.join(MODELS, f"{name}_loads.csv"), "--size", "5", "--compare", "--report", report]
        for e in out.values():
            cmd += ["-o", e]
        run = subprocess.run(cmd, capture_output=True, text=True)
        c.check("weldmap sweep", run.returncode == 0, run.stderr.strip())
        if run.returncode != 0:
            continue
        rep = json.load(open(report))
        for e in ["vtu", "inp", "bdf", "msh"]:
            m = meshio.read(out[e])
            hexes = sum(len(cl.data) for cl in m.cells if cl.type == "hexahedron")
            c.check(f"meshio {e}: hexes and nodes as the report", len(m.points) == rep["nodes"]
                    and hexes == rep["hexes"], f"{len(m.points)} / {hexes}, report {rep['nodes']} / {rep['hexes']}")
        vtu = meshio.read(out["vtu"])
        P = vtu.points[vtu.cells[0].data]
        sj = hex_scaled_jacobian(P)
        ours = np.ravel(vtu.cell_data["scaled_jacobian"][0])
        c.check("scaled Jacobian recomputed (numpy)", np.abs(sj - ours).max() <= 1e-9,
                f"max difference {np.abs(sj - ours).max():.2e}")
        gmsh.clear()
        gmsh.open(out["msh"])
        _, etags, _ = gmsh.model.mesh.getElements(3)
        tags = np.sort(np.asarray(etags[0]))
        g = np.asarray(gmsh.model.mesh.getElementQualities(tags, "minSJ"))
        corner_over_centre = np.min([hex_det_j(P, *HEX_SIGN[k]) for k in range(8)], axis=0) / hex_det_j(P, 0, 0, 0)
        c.check("gmsh minSJ = min corner det J / centre det J", np.abs(g - corner_over_centre).max() <= 1e-9,
                f"max difference {np.abs(g - corner_over_centre).max():.2e}")
        c.check("gmsh: no inverted hex", g.min() > 0, f"min {g.min():.4f}")
        runs = {r["method"]: r for r in rep["compare"]}
        print(f"  gmsh minSJ min {g.min():.4f}; weldmap scaled Jacobian min: plain "
              f"{runs['plain']['quality']['scaled_jacobian']['min']:.4f}, snap "
              f"{runs['snap']['quality']['scaled_jacobian']['min']:.4f}, constrained "
              f"{rep['quality']['scaled_jacobian']['min']:.4f}")
        c.check("constrained min SJ >= snap's", rep["quality"]["scaled_jacobian"]["min"]
                >= runs["snap"]["quality"]["scaled_jacobian"]["min"])
        if name == "bearing_sector":
            c.check("bearing: constrained min SJ >= 0.9", rep["quality"]["scaled_jacobian"]["min"] >= 0.9,
                    f"{rep['quality']['scaled_jacobian']['min']:.4f}")
        if name not in SOLIDS[:3]:
            # a sweep (issue #32's floor): every hex, constrained min SJ at least 0.5
            c.check("sweep: constrained min SJ >= 0.5", rep["quality"]["scaled_jacobian"]["min"] >= 0.5,
                    f"{rep['quality']['scaled_jacobian']['min']:.4f}")
        shape = occ_shape(name)
        solid = shape.Solids()[0].wrapped
        size = shape.BoundingBox().DiagonalLength
        outside = 0
        for p in vtu.points:
            cl = BRepClass3d_SolidClassifier(solid, gp_Pnt(*map(float, p)), 1e-6 * size)
            if cl.State() not in (TopAbs_IN, TopAbs_ON):
                outside += 1
        c.check("OCC: every node in or on the solid", outside == 0, f"{outside} of {len(vtu.points)} outside")
        props = GProp_GProps()
        BRepGProp.VolumeProperties_s(shape.wrapped, props)
        vol = float(np.sum(np.abs([hex_volume(h) for h in P])))
        rel = abs(vol - props.Mass()) / props.Mass()
        c.check("OCC: volume within 1%", rel < 0.01, f"{vol:.1f} vs {props.Mass():.1f} ({100 * rel:.3f}%)")
        far = 0
        for pt in rep["points"]:
            d = BRepExtrema_DistShapeShape(BRepBuilderAPI_MakeVertex(gp_Pnt(*vtu.points[pt["node"] - 1])).Vertex(),
                                           shape.wrapped)
            q = gp_Pnt(*pt["position"])
            if d.Value() > 1e-6 * size or q.Distance(gp_Pnt(*vtu.points[pt["node"] - 1])) > 1e-6 * size:
                far += 1
        c.check("OCC: every point on a wall node", far == 0 and len(rep["points"]) == 3,
                f"{far} of {len(rep['points'])} off")
        keep = os.path.join(tmp, f"keep_{name}_skin.glb")
        os.replace(out["glb"], keep)
        gltf_files.append(keep)


ASSEMBLIES = [(["lap_joint.step"], "lap_joint_welds.csv", "cweld"),
              (["hat_floor_hat.step", "hat_floor_floor.step"], "hat_floor_welds.csv", "rbe2"),
              (["stack3.step"], "stack3_welds.csv", "bar"),
              # its plates are 1 mm sheet solids: here their skins as they are (the sheets'
              # mid-surfaces are check_sheets')
              (["placed_plates.step"], "placed_plates_welds.csv", "cweld", "--skin", "all")]
# STEP assemblies whose instances weldmap must place where OpenCASCADE places them
PLACED = ["placed_plates.step", "nested_assembly.step"]


def deck_connectors(bdf):
    """(card, GA, GB) of every CWELD / RBE2 / CBAR of a small-field Nastran deck, and its GRID
    ids with their coordinates (GRID* large field)."""
    grids, conns = {}, []
    lines = open(bdf).read().splitlines()
    for k, l in enumerate(lines):
        f = [l[i:i + 8].strip() for i in range(0, 80, 8)]
        if l.startswith("GRID*"):
            z = float(lines[k + 1][8:24])
            grids[int(l[8:24])] = (float(l[40:56]), float(l[56:72]), z)
        elif f[0] == "CWELD":
            conns.append(("CWELD", int(f[5]), int(f[6])))
        elif f[0] == "RBE2":
            conns.append(("RBE2", int(f[2]), int(f[4])))
        elif f[0] == "CBAR":
            conns.append(("CBAR", int(f[3]), int(f[4])))
    return grids, conns


SHEETS = [("sheet_pan", 5.0), ("sheet_plate", 4.0), ("sheet_hat", 5.0)]


def quad_area(points, quads):
    p = points[quads]
    return float(0.5 * np.linalg.norm(np.cross(p[:, 2] - p[:, 0], p[:, 3] - p[:, 1]), axis=1).sum())


def check_sheets(c, weldmap, tmp):
    """Sheet solids meshed as their mid-surface (models/sheets.json, by OpenCASCADE): every
    node inside the solid at t/2 +- 5 % of t from its boundary (OCC distance), the area within
    3 % of the mid-surface's, quads only, every weld on a node, PSHELL T the thickness; the lap
    of two sheets: a connector per weld, its gap (t1 + t2) / 2."""
    facts = json.load(open(os.path.join(MODELS, "sheets.json")))
    for name, size in SHEETS:
        print(f"{name} (sheet solid, mid-surface, size {size:g}):")
        f = facts[name]
        t = f["thickness"]
        bdf, report = os.path.join(tmp, f"{name}.bdf"), os.path.join(tmp, f"{name}.json")
        welds_csv = os.path.join(MODELS, f"{name}_welds.csv")
        run = subprocess.run([weldmap, "mesh", os.path.join(MODELS, f"{name}.step"), "--welds", welds_csv,
                              "--size", str(size), "-o", bdf, "--report", report], capture_output=True, text=True)
        c.check("weldmap mesh", run.returncode == 0, run.stderr.strip())
        if run.returncode != 0:
            continue
        rep = json.load(open(report))
        m = meshio.read(bdf)
        quads = np.concatenate([cb.data for cb in m.cells if cb.type == "quad"])
        c.check("meshio bdf: quads only", quads_of(m) == rep["quads"] and tris_of(m) == 0,
                f"{quads_of(m)} quads, {tris_of(m)} triangles")
        # the skins by OpenCASCADE's measures alone: every face but the strips, those no wider
        # (twice the area over the perimeter) than 2.5 t
        solid = occ_shape(name)
        skins = cq.Compound.makeCompound([fc for fc in solid.Faces()
                                          if 2 * fc.Area() / sum(e.Length() for e in fc.Edges()) > 2.5 * t])
        pick = np.linspace(0, len(m.points) - 1, min(300, len(m.points))).astype(int)
        worst, outside = 0.0, 0
        for p in m.points[pick]:
            v = BRepBuilderAPI_MakeVertex(gp_Pnt(*map(float, p))).Vertex()
            d = BRepExtrema_DistShapeShape(v, skins.wrapped)
            worst = max(worst, abs(d.Value() - t / 2))
            outside += int(not solid.isInside(cq.Vector(*map(float, p)), 1e-6 * size))
        c.check("OCC: every node inside, at t/2 +- 5 % of t from the skins", worst <= 0.05 * t and outside == 0,
                f"worst {worst:.2e} off t/2 = {t / 2:g}, {outside} of {len(pick)} outside")
        area = quad_area(m.points, quads)
        c.check("area within 3 % of the mid-surface's (OCC)", abs(area / f["mid_area"] - 1) <= 0.03,
                f"{area:.1f} against {f['mid_area']:.1f}")
        n_welds = sum(1 for l in open(welds_csv) if l[:1].isalpha() and not l.startswith("id"))
        on = sum(len(fr["welds"]) for fr in rep["faces"])
        c.check("every weld on a node", on == n_welds, f"{on} of {n_welds}")
        shells = {float(l[24:32]) for l in open(bdf) if l.startswith("PSHELL ")}
        c.check("PSHELL T = the thickness", shells == {float(t)}, f"{shells}")
    # stacks of sheet solids: the lap (1.5 on 1.0, models/sheets.json), the placed plates
    # (1 mm each, one moved and turned; each sheet's thickness by OpenCASCADE: the distance
    # between its two largest faces) and three plates (1.0, 1.2, 0.8)
    plates = occ_shape("placed_plates").Solids()
    t_plates = [BRepExtrema_DistShapeShape(*[f.wrapped for f in sorted(s.Faces(), key=lambda f: -f.Area())[:2]]).Value()
                for s in plates]
    lap, stack = facts["sheet_lap"], facts["sheet_stack3"]
    for name, gaps_each, ts in [("sheet_lap", [lap["gap"]], lap["thickness"]),
                                ("placed_plates", [sum(t_plates) / 2], t_plates),
                                ("sheet_stack3", stack["gaps"], stack["thickness"])]:
        print(f"{name} (sheet solids, mid-surfaces joined by CWELDs):")
        bdf = os.path.join(tmp, f"{name}_mid.bdf")
        run = subprocess.run([weldmap, "mesh", os.path.join(MODELS, f"{name}.step"), "--welds",
                              os.path.join(MODELS, f"{name}_welds.csv"), "--size", "5", "-o", bdf],
                             capture_output=True, text=True)
        c.check("weldmap mesh", run.returncode == 0, run.stderr.strip())
        if run.returncode != 0:
            continue
        grids, conns = deck_connectors(bdf)
        n_welds = sum(1 for l in open(os.path.join(MODELS, f"{name}_welds.csv")) if l[:1].isalpha() and not l.startswith("id"))
        gaps = sorted(float(np.linalg.norm(np.subtract(grids[a], grids[b]))) for _, a, b in conns)
        want = sorted(gaps_each * n_welds)
        c.check("a CWELD per weld and sheet pair, gap (t1 + t2) / 2",
                len(gaps) == len(want) and all(abs(g - w) < 1e-6 for g, w in zip(gaps, want)),
                f"{len(conns)} connectors for {n_welds} welds, gaps {sorted({round(g, 6) for g in gaps})} against {gaps_each}")
        shells = sorted({float(l[24:32]) for l in open(bdf) if l.startswith("PSHELL ")})
        c.check("PSHELL T per part = its thickness", shells == sorted({round(t, 6) for t in ts}), f"{shells} against {ts}")


def nastran_read(python, bdf):
    """The deck as pyNastran reads it, cross-referenced (scripts/nastran_read.py): grids,
    shells with their nodal thickness, PSHELL thicknesses; None when it cannot."""
    run = subprocess.run([python, os.path.join(ROOT, "scripts", "nastran_read.py"), bdf], capture_output=True, text=True)
    if run.returncode != 0:
        print(run.stderr.strip()[-400:])
        return None
    return json.loads(run.stdout)


def check_tapered(c, weldmap, nastran_python, tmp):
    """A tapered sheet (models/sheet_wedge.step: its top rises from 1.0 to 1.5 over a flat
    bottom): every mid-surface node inside the solid, half way between the skins (OCC
    distances, within 5 % of the local thickness); the Nastran deck read by pyNastran
    (cross-referenced), each CQUAD4's T1..T4 within 2 % of the local thickness OCC measures at
    its grid (the skins' distances summed), and the Abaqus deck read by meshio with its
    *NODAL THICKNESS the same; the area within 3 % of the mid-surface's."""
    print("sheet_wedge (tapered sheet solid, nodal thickness):")
    f = json.load(open(os.path.join(MODELS, "sheets.json")))["sheet_wedge"]
    bdf, inp, vtu = (os.path.join(tmp, f"wedge.{e}") for e in ("bdf", "inp", "vtu"))
    run = subprocess.run([weldmap, "mesh", os.path.join(MODELS, "sheet_wedge.step"), "--welds",
                          os.path.join(MODELS, "sheet_wedge_welds.csv"), "--size", "5", "-o", bdf, "-o", inp,
                          "-o", vtu], capture_output=True, text=True)
    c.check("weldmap mesh, warning of the taper", run.returncode == 0 and "thickness varies" in run.stderr,
            run.stderr.strip()[-200:])
    if run.returncode != 0:
        return
    deck = nastran_read(nastran_python, bdf)
    c.check("pyNastran reads the bdf (cross-referenced)", deck is not None, nastran_python)
    if deck is None:
        return
    mi = meshio.read(inp)
    quads = np.concatenate([cb.data for cb in mi.cells if cb.type == "quad"])
    shells = [e for e in deck["shells"] if e["type"] == "CQUAD4"]
    c.check("the decks agree: CQUAD4s as the inp's S4R, GRIDs as its nodes",
            len(shells) == len(quads) > 0 and len(deck["grids"]) == len(mi.points),
            f"bdf {len(shells)} quads / {len(deck['grids'])} grids, inp {len(quads)} / {len(mi.points)}")
    solid = occ_shape("sheet_wedge")
    bottom, top = sorted(sorted(solid.Faces(), key=lambda fc: -fc.Area())[:2], key=lambda fc: fc.Center().z)
    local, off, outside = {}, 0.0, 0
    for gid, p in deck["grids"].items():
        v = BRepBuilderAPI_MakeVertex(gp_Pnt(*p)).Vertex()
        a = BRepExtrema_DistShapeShape(v, top.wrapped).Value()
        b = BRepExtrema_DistShapeShape(v, bottom.wrapped).Value()
        local[int(gid)] = a + b
        off = max(off, abs(a - b) / (a + b))
        outside += int(not solid.isInside(cq.Vector(*p), 1e-6 * 5))
    c.check("OCC: every node inside, half way between the skins (5 % of the local thickness)",
            off <= 0.05 and outside == 0, f"worst {off:.2e} of t, {outside} of {len(local)} outside")
    worst = max((abs(t - local[g]) / local[g] for e in shells if e["t"] for g, t in zip(e["nodes"], e["t"])),
                default=1.0)
    c.check("bdf T1..T4 (pyNastran) = OCC's local thickness (2 %)",
            all(e["t"] for e in shells) and worst <= 0.02, f"worst {worst:.2e}")
    nodal, on = {}, False
    for l in open(inp):
        if l.startswith("*"):
            on = l.upper().startswith("*NODAL THICKNESS")
        elif on:
            i, t = l.split(",")
            nodal[int(i)] = float(t)
    worst = max((abs(t - local[i]) / local[i] for i, t in nodal.items()), default=1.0)
    sections = [l for l in open(inp) if l.upper().startswith("*SHELL SECTION")]
    c.check("inp *NODAL THICKNESS = OCC's local thickness (2 %), the sections by node",
            len(nodal) == len(mi.points) and worst <= 0.02 and all("NODAL THICKNESS" in l for l in sections),
            f"{len(nodal)} nodes, worst {worst:.2e}, {len(sections)} sections")
    mv = meshio.read(vtu)
    tv = mv.point_data.get("thickness")
    c.check("meshio vtu: point data 'thickness' as the inp's",
            tv is not None and len(tv) == len(nodal) and max(abs(tv[i - 1] - t) for i, t in nodal.items()) < 1e-9,
            "missing" if tv is None else f"{len(tv)} values")
    c.check("PSHELL T = the mean thickness", all(abs(t - 1.25) < 1e-5 for t in deck["pshell"].values()),
            f"{deck['pshell']}")
    area = quad_area(mi.points, quads)
    c.check("area within 3 % of the mid-surface's (OCC)", abs(area / f["mid_area"] - 1) <= 0.03,
            f"{area:.1f} against {f['mid_area']:.1f}")
    lo, hi = min(local.values()), max(local.values())
    c.check("OCC: the local thickness spans the taper", abs(lo - 1.0) < 0.02 and abs(hi - 1.5) < 0.02,
            f"{lo:.4f} .. {hi:.4f}")


def inp_without_connectors(inp, out):
    """The Abaqus deck less its connector cards (meshio has no CONN3D2), and the connectors'
    node pairs parsed from them (CONN3D2 / B31 element lines, *MPC BEAM lines)."""
    keep, pairs, skip = [], [], None
    for l in open(inp).read().splitlines():
        if l.startswith("*"):
            up = l.upper().replace(" ", "")
            skip = None
            if "TYPE=CONN3D2" in up or ("TYPE=B31" in up):
                skip = "element"
            elif up.startswith("*MPC"):
                skip = "mpc"
            elif up.startswith("*CONNECTORSECTION") or up.startswith("*BEAMSECTION"):
                skip = "section"
            if skip:
                continue
        elif skip == "element":
            f = [x.strip() for x in l.split(",")]
            pairs.append((int(f[1]), int(f[2])))
            continue
        elif skip == "mpc":
            f = [x.strip() for x in l.split(",")]
            pairs.append((int(f[2]), int(f[1])))
            continue
        elif skip == "section":
            continue
        keep.append(l)
    with open(out, "w") as f:
        f.write("\n".join(keep) + "\n")
    return pairs


def check_assemblies(c, weldmap, tmp, gltf_files):
    """Sheets joined by connectors: one per weld and sheet pair; the decks read by meshio (the
    shells) and by this script (the connector cards); each connector's nodes on two different
    sheets at the weld's OpenCASCADE projection onto each (1e-6 x size)."""
    for files, welds_csv, connect, *extra in ASSEMBLIES:
        name = files[0].replace(".step", "")
        print(f"{name} (assembly, --connect {connect}):")
        out = {e: os.path.join(tmp, f"{name}_asm.{e}") for e in ["bdf", "inp", "vtu", "msh", "glb"]}
        report = os.path.join(tmp, f"{name}_asm.json")
        cmd = [weldmap, "mesh", *[os.path.join(MODELS, f) for f in files], "--welds",
               os.path.join(MODELS, welds_csv), "--size", "5", "--connect", connect, "--report", report, *extra]
        for e in out.values():
            cmd += ["-o", e]
        run = subprocess.run(cmd, capture_output=True, text=True)
        c.check("weldmap mesh (assembly)", run.returncode == 0, run.stderr.strip())
        if run.returncode != 0:
            continue
        rep = json.load(open(report))
        pairs = sum(len(w["joints"]) - 1 for w in rep["welds"])
        c.check("one connector per weld and sheet pair", rep["connectors"] == pairs and pairs > 0,
                f"{rep['connectors']} connectors, {pairs} pairs")
        grids, conns = deck_connectors(out["bdf"])
        m = meshio.read(out["bdf"])
        c.check("meshio bdf: shells as the report", quads_of(m) == rep["quads"] and len(m.points) == rep["nodes"],
                f"{quads_of(m)} quads / {len(m.points)} nodes")
        c.check("bdf: connector cards, GRIDs present", len(conns) == pairs
                and all(a in grids and b in grids for _, a, b in conns), f"{len(conns)} cards")
        stripped = os.path.join(tmp, f"{name}_asm_shells.inp")
        inp_pairs = inp_without_connectors(out["inp"], stripped)
        m = meshio.read(stripped)
        c.check("meshio inp (less connectors): shells as the report", quads_of(m) == rep["quads"],
                f"{quads_of(m)} quads")
        c.check("inp: connectors as the bdf's", sorted(inp_pairs) == sorted((a, b) for _, a, b in conns)
                or sorted(inp_pairs) == sorted((b, a) for _, a, b in conns), f"{len(inp_pairs)} in the inp")
        for e in ["vtu", "msh"]:
            m = meshio.read(out[e])
            lines = sum(len(cl.data) for cl in m.cells if cl.type == "line")
            c.check(f"meshio {e}: connector lines", lines == pairs, f"{lines} lines")
        shapes = [cq.importers.importStep(os.path.join(MODELS, f)) for f in files]
        sheets = [f for sh in shapes for f in sh.faces().vals()]
        size = 5.0
        welds = {r["id"]: (float(r["x"]), float(r["y"]), float(r["z"]))
                 for r in csv.DictReader(l for l in open(os.path.join(MODELS, welds_csv)) if not l.startswith("#"))}
        # each connector end: on a sheet, at the weld's projection onto that sheet
        by_node = {}
        for w in rep["welds"]:
            for j in w["joints"]:
                by_node[j["node"]] = w["id"]
        bad = 0
        for _, a, b in conns:
            # the faces each end lies on, at the weld's projection onto it (touching sheets:
            # both ends at one point, on both sheets' faces)
            ends = []
            for g in (a, b):
                p = gp_Pnt(*grids[g])
                wid = by_node.get(g)
                on = set()
                for k, f in enumerate(sheets):
                    d = BRepExtrema_DistShapeShape(BRepBuilderAPI_MakeVertex(p).Vertex(), f.wrapped)
                    if wid is None or d.Value() > 1e-6 * size:
                        continue
                    foot = GeomAPI_ProjectPointOnSurf(gp_Pnt(*welds[wid]), BRep_Tool.Surface_s(f.wrapped)).NearestPoint()
                    if foot.Distance(p) <= 1e-6 * size:
                        on.add(k)
                ends.append(on)
            if not any(i != j for i in ends[0] for j in ends[1]):
                bad += 1
        c.check("OCC: connector ends on two sheets at the weld's projections", bad == 0,
                f"{bad} of {len(conns)} off")
        keep = os.path.join(tmp, f"keep_{name}_asm.glb")
        os.replace(out["glb"], keep)
        gltf_files.append(keep)


def check_build123d(c, weldmap, tmp):
    """The build123d fixtures against build123d's own API: the mesh's area against the shape's,
    every node on the shape (its distance_to), every weld on a node."""
    import build123d as bd
    for name, size in [("bd_bracket", 4.0), ("bd_door", 8.0)]:
        print(f"{name} (build123d):")
        obj, vtu, rep = (os.path.join(tmp, f"{name}.{e}") for e in ["obj", "vtu", "json"])
        welds_csv = os.path.join(MODELS, f"{name}_welds.csv")
        run = subprocess.run([weldmap, "mesh", os.path.join(MODELS, f"{name}.step"), "--welds", welds_csv,
                              "--size", str(size), "-o", obj, "-o", vtu, "--report", rep], capture_output=True, text=True)
        c.check("weldmap mesh", run.returncode == 0, run.stderr.strip())
        if run.returncode != 0:
            continue
        shape = bd.import_step(os.path.join(MODELS, f"{name}.step"))
        area = shape.area
        tm = trimesh.load(obj, process=False)
        rel = abs(tm.area - area) / area
        c.check("build123d: mesh area within 1%", rel < 0.01, f"{tm.area:.1f} vs {area:.1f} ({100 * rel:.3f}%)")
        pts = meshio.read(vtu).points
        diag = shape.bounding_box().diagonal
        far = max(shape.distance_to(bd.Vector(*map(float, p))) for p in pts[:: max(1, len(pts) // 400)])
        c.check("build123d: nodes on the shape", far <= 1e-6 * diag, f"farthest {far:.2e}")
        off = 0
        rows = list(csv.DictReader(l for l in open(welds_csv) if not l.startswith("#")))
        for r in rows:
            w = np.array([float(r["x"]), float(r["y"]), float(r["z"])])
            if np.min(np.linalg.norm(pts - w, axis=1)) > 1e-6 * size:
                off += 1
        c.check("build123d: every weld on a node", off == 0, f"{off} of {len(rows)} off")


def hex_volume(p):
    """A hexahedron's volume from its faces' triangles about each face's centre."""
    total = 0.0
    for f in [[0, 3, 2, 1], [4, 5, 6, 7], [0, 1, 5, 4], [1, 2, 6, 5], [2, 3, 7, 6], [3, 0, 4, 7]]:
        cen = p[f].mean(axis=0)
        for k in range(4):
            total += np.dot(cen, np.cross(p[f[k]], p[f[(k + 1) % 4]])) / 6.0
    return total


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--weldmap", default=os.path.join(ROOT, "target", "release", "weldmap"))
    ap.add_argument("--size", default="2.5")
    ap.add_argument("--nastran-python", default=os.path.join(ROOT, ".venv-nastran", "bin", "python"),
                    help="a Python with pyNastran (scripts/requirements-nastran.txt)")
    args = ap.parse_args()
    c = Checks()
    gmsh.initialize()
    gmsh.option.setNumber("General.Verbosity", 1)
    gltf_files = []
    with tempfile.TemporaryDirectory() as tmp:
        for name in FIXTURES:
            print(f"{name}:")
            out = {e: os.path.join(tmp, f"{name}.{e}") for e in FORMATS}
            report = os.path.join(tmp, f"{name}.json")
            cmd = [args.weldmap, "mesh", os.path.join(MODELS, f"{name}.step"), "--size", args.size]
            welds_csv = os.path.join(MODELS, f"{name}_welds.csv")
            has_welds = os.path.exists(welds_csv)
            if has_welds:
                cmd += ["--welds", welds_csv]
            for e in FORMATS:
                cmd += ["-o", out[e]]
            cmd += ["--report", report] + EXTRA.get(name, [])
            run = subprocess.run(cmd, capture_output=True, text=True)
            c.check("weldmap mesh", run.returncode == 0, run.stderr.strip())
            if run.returncode != 0:
                continue
            rep = json.load(open(report))
            nodes, quads, tris = rep["nodes"], rep["quads"], rep.get("triangles", 0)

            for e in ["bdf", "inp", "vtu", "msh"]:
                m = meshio.read(out[e])
                c.check(f"meshio {e}", len(m.points) == nodes and quads_of(m) == quads and tris_of(m) == tris,
                        f"{len(m.points)} nodes / {quads_of(m)} quads / {tris_of(m)} triangles, "
                        f"report {nodes} / {quads} / {tris}")
            # the report's node ids are the decks' (1-based): gmsh's msh node tag N, meshio's
            # INP and BDF point N - 1 and the OBJ vertex N are one node, at the weld
            if has_welds:
                gmsh.clear()
                gmsh.open(out["msh"])
                decks = [meshio.read(out["inp"]).points, meshio.read(out["bdf"]).points,
                         trimesh.load(out["obj"], process=False).vertices]
                wpts = {r["id"]: np.array([float(r["x"]), float(r["y"]), float(r["z"])])
                        for r in csv.DictReader(l for l in open(welds_csv) if not l.startswith("#"))}
                bad = []
                for w in (w for f in rep["faces"] for w in f["welds"]):
                    at = np.array(gmsh.model.mesh.getNode(w["node"])[0])
                    spread = max(float(np.abs(d[w["node"] - 1] - at).max()) for d in decks)
                    far = np.linalg.norm(at - wpts[w["id"]]) - w["offset"] - w["node_distance"]
                    if spread > 1e-6 * max(1.0, float(np.abs(at).max())) or far > 1e-6 * float(args.size):
                        bad.append(f"{w['id']} node {w['node']}: decks {spread:.1e} apart, {far:.1e} off")
                c.check("report node ids = msh tags = INP/BDF/OBJ node numbers", not bad, "; ".join(bad[:3]))
            for e in ["glb", "obj"]:
                s = trimesh.load(out[e], process=False)
                meshes = s.geometry.values() if isinstance(s, trimesh.Scene) else [s]
                tris = sum(len(g.faces) for k, g in (s.geometry.items() if isinstance(s, trimesh.Scene) else [("", s)])
                           if isinstance(g, trimesh.Trimesh) and not k.startswith("welds"))
                c.check(f"trimesh {e}", tris == 2 * quads + rep.get("triangles", 0),
                        f"{tris} triangles for {quads} quads and {rep.get('triangles', 0)} triangles")

            # gmsh: minSIGE per quad against our scaled Jacobian (VTU cell data); per triangle,
            # our aspect ratio (longest edge x perimeter / (4 sqrt3 area)) against gmsh's
            # maxEdge / (2 sqrt3 innerRadius), the same quantity from gmsh's own measures
            gmsh.clear()
            gmsh.open(out["msh"])
            vtu = meshio.read(out["vtu"])
            corners = np.concatenate([np.full(len(cl.data), cl.data.shape[1]) for cl in vtu.cells])
            etypes, etags, _ = gmsh.model.mesh.getElements(2)
            by_type = {int(t): np.asarray(g) for t, g in zip(etypes, etags)}
            qtags = np.sort(by_type.get(3, np.array([], dtype=np.int64)))
            ttags = np.sort(by_type.get(2, np.array([], dtype=np.int64)))
            if len(qtags):
                sige = np.asarray(gmsh.model.mesh.getElementQualities(qtags, "minSIGE"))
                ours = np.concatenate([np.ravel(a) for a in vtu.cell_data["scaled_jacobian"]])[corners == 4]
                diff = float(np.abs(sige - ours).max()) if len(ours) == len(sige) else float("inf")
                c.check("gmsh minSIGE = scaled Jacobian", diff <= 1e-6,
                        f"max difference {diff:.2e} over {len(ours)} quads")
            if len(ttags):
                edge = np.asarray(gmsh.model.mesh.getElementQualities(ttags, "maxEdge"))
                rin = np.asarray(gmsh.model.mesh.getElementQualities(ttags, "innerRadius"))
                theirs = edge / (2 * np.sqrt(3) * rin)
                ours = np.concatenate([np.ravel(a) for a in vtu.cell_data["aspect_ratio"]])[corners == 3]
                diff = float(np.abs(theirs - ours).max()) if len(ours) == len(theirs) else float("inf")
                c.check("gmsh maxEdge/(2 sqrt3 innerRadius) = triangle aspect", diff <= 1e-6,
                        f"max difference {diff:.2e} over {len(ours)} triangles")

            # OpenCASCADE: nodes on and inside the faces, welds on nodes, area
            shape = occ_shape(name)
            faces = shape.Faces()
            size = shape.BoundingBox().DiagonalLength
            surfs = [BRep_Tool.Surface_s(f.wrapped) for f in faces]
            pts = meshio.read(out["vtu"]).points

            def surface_distances(gp):
                out = []
                for surf in surfs:
                    proj = GeomAPI_ProjectPointOnSurf(gp, surf)
                    out.append(proj.LowerDistance() if proj.NbPoints() > 0 else float("inf"))
                return out

            def nearest_face(gp):
                d = surface_distances(gp)
                k = int(np.argmin(d))
                return d[k], faces[k]

            worst, outside = 0.0, 0
            for p in pts:
                gp = gp_Pnt(*map(float, p))
                d = surface_distances(gp)
                worst = max(worst, min(d))
                # on a face: within tolerance of its surface and inside its boundary (two
                # coplanar faces share a plane, so every face near enough is asked)
                if not any(dk <= 1e-6 * size and BRepClass_FaceClassifier(f.wrapped, gp, 1e-6 * size).State()
                           in (TopAbs_IN, TopAbs_ON) for dk, f in zip(d, faces)):
                    outside += 1
            c.check("OCC: nodes on the surface", worst <= 1e-6 * size, f"worst {worst:.2e} (tol {1e-6 * size:.2e})")
            c.check("OCC: nodes inside the face", outside == 0, f"{outside} of {len(pts)} outside")
            if has_welds:
                rows = [r for r in csv.DictReader(l for l in open(welds_csv) if not l.startswith("#"))]
                far = 0
                for r in rows:
                    w = gp_Pnt(float(r["x"]), float(r["y"]), float(r["z"]))
                    _, f = nearest_face(w)
                    q = GeomAPI_ProjectPointOnSurf(w, BRep_Tool.Surface_s(f.wrapped)).NearestPoint()
                    on = np.array([q.X(), q.Y(), q.Z()])
                    if np.min(np.linalg.norm(pts - on, axis=1)) > 1e-6 * size:
                        far += 1
                c.check("OCC: every weld on a node", far == 0, f"{far} of {len(rows)} welds off their node")
            tm = trimesh.load(out["obj"], process=False)
            area = shape.Area()
            rel = abs(tm.area - area) / area
            c.check("OCC: mesh area within 1%", rel < 0.01, f"{tm.area:.3f} vs {area:.3f} ({100 * rel:.3f}%)")
            if len(faces) > 1 or tris:
                # conforming: no duplicate node, every edge in one or two quads, and the edges
                # in one quad only lie on the free boundary OpenCASCADE finds (no crack, no T)
                key = np.round(pts / (1e-7 * size)).astype(np.int64)
                dup = len(pts) - len(np.unique(key, axis=0))
                c.check("shell: no duplicate nodes", dup == 0, f"{dup} duplicates")
                e = np.concatenate([np.sort(np.stack([cl.data, np.roll(cl.data, -1, axis=1)], axis=2)
                                            .reshape(-1, 2), axis=1) for cl in vtu.cells])
                uniq, uses = np.unique(e, axis=0, return_counts=True)
                c.check("shell: every edge in 1 or 2 elements", uses.max() <= 2,
                        f"max {uses.max()} elements on an edge")
                once = np.unique(uniq[uses == 1].ravel())
                d = free_boundary_distance(shape, pts[once])
                bad = int((d > 1e-6 * size).sum())
                c.check("OCC: edges in one element lie on the free boundary", bad == 0,
                        f"{bad} of {len(once)} nodes off it (worst {d.max():.2e})")
            for e in ["glb", "gltf"]:
                keep = os.path.join(tmp, f"keep_{name}.{e}")
                os.replace(out[e], keep)
                gltf_files.append(keep)

        check_solids(c, args.weldmap, tmp, gltf_files)
        check_assemblies(c, args.weldmap, tmp, gltf_files)
        check_placements(c, args.weldmap)
        check_build123d(c, args.weldmap, tmp)
        check_sheets(c, args.weldmap, tmp)
        check_tapered(c, args.weldmap, args.nastran_python, tmp)
        print("glTF validator:")
        node = subprocess.run(["node", os.path.join(ROOT, "scripts", "validate_gltf.mjs"), *gltf_files],
                              capture_output=True, text=True, cwd=os.path.join(ROOT, "scripts"))
        for line in node.stdout.splitlines():
            r = json.loads(line)
            c.check(f"gltf-validator {os.path.basename(r['file'])}", r["errors"] == 0,
                    f"{r['errors']} errors, {r['warnings']} warnings {r['messages']}")
        if node.returncode not in (0, 1):
            c.check("gltf-validator ran", False, node.stderr.strip()[:500])
        check_tolerant_reading(c, args.weldmap, tmp)
        check_panels(c, args.weldmap, tmp)
    gmsh.finalize()
    print(f"{c.passed} passed, {len(c.failed)} failed")
    for f in c.failed:
        print("  " + f)
    return 1 if c.failed else 0


if __name__ == "__main__":
    sys.exit(main())
