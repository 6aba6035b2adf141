#!/usr/bin/env python3
"""The stamped-panel fixtures meshed by weldmap and by gmsh side by side, measured the same way.

For each panel (models/stamped_pan, pan_flange, rounded_plate, hat_end_flanges) at element
sizes 5 and 8, weldmap meshes it with its welds and gmsh 4.15 makes its unstructured
quad-dominant mesh of the same STEP file (Frontal-Delaunay, recombined, the same size; gmsh
honours no weld). Both meshes are then measured here, by code that is not weldmap's:

  * elements failing the default limits on the metrics defined simply on the corners (scaled
    Jacobian >= 0.5, edge ratio <= 5, min angle >= 45 deg, max angle <= 135 deg for quads;
    scaled Jacobian >= 0.4, min angle >= 20 deg, max angle <= 130 deg for triangles);
  * the smallest corner angle;
  * the largest distance from an element's centre to the CAD surface (OpenCASCADE);
  * weldmap only: duplicate nodes, edges used by more than two elements and boundary edges
    off the model's free boundary (cracks), and each weld's distance to its node.

Run:  .venv/bin/python scripts/panels.py [--weldmap target/release/weldmap] [--json out.json]
        [--peers gmsh-frontal,gmsh-blossom,gmsh-qs11] [--panels stamped_pan,...] [--sizes 8,5]
(gmsh's Blossom path subdivides every element into quads; Algorithm 11 is its quasi-structured
quad mesher. Times are wall seconds of the meshing alone, one run each.)
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

import cadquery as cq
import gmsh
import meshio
import numpy as np
from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeVertex
from OCP.BRepExtrema import BRepExtrema_DistShapeShape
from OCP.ShapeAnalysis import ShapeAnalysis_FreeBounds
from OCP.gp import gp_Pnt

HERE = os.path.dirname(os.path.abspath(__file__))
MODELS = os.path.join(os.path.dirname(HERE), "models")
PANELS = ["stamped_pan", "pan_flange", "rounded_plate", "hat_end_flanges"]
SIZES = [8.0, 5.0]
QUAD_LIMITS = {"sj": 0.5, "aspect": 5.0, "min_angle": 45.0, "max_angle": 135.0}
TRI_LIMITS = {"sj": 0.4, "min_angle": 20.0, "max_angle": 130.0}


def corner_metrics(pts):
    """Per element (k corners, k = 3 or 4): scaled Jacobian (min over corners of the normalised
    cross product along the element's mean normal), edge ratio, min and max corner angle."""
    k = pts.shape[1]
    nxt = np.roll(pts, -1, axis=1) - pts
    prv = np.roll(pts, 1, axis=1) - pts
    if k == 4:
        n = np.cross(pts[:, 2] - pts[:, 0], pts[:, 3] - pts[:, 1])
    else:
        n = np.cross(pts[:, 1] - pts[:, 0], pts[:, 2] - pts[:, 0])
    n /= np.linalg.norm(n, axis=1, keepdims=True) + 1e-300
    ln, lp = np.linalg.norm(nxt, axis=2), np.linalg.norm(prv, axis=2)
    cross = np.einsum("ekj,ej->ek", np.cross(nxt, prv), n) / (ln * lp + 1e-300)
    if k == 3:
        cross = cross * 2 / np.sqrt(3)  # 1 for the equilateral triangle
    cosang = np.einsum("ekj,ekj->ek", nxt, prv) / (ln * lp + 1e-300)
    ang = np.degrees(np.arccos(np.clip(cosang, -1, 1)))
    ang = np.where(cross < 0, 360 - ang, ang)
    return {
        "sj": cross.min(axis=1),
        "aspect": ln.max(axis=1) / (ln.min(axis=1) + 1e-300),
        "min_angle": ang.min(axis=1),
        "max_angle": ang.max(axis=1),
    }


def failing(m, limits):
    bad = np.zeros(len(m["sj"]), dtype=bool)
    bad |= m["sj"] < limits["sj"]
    if "aspect" in limits:
        bad |= m["aspect"] > limits["aspect"]
    bad |= m["min_angle"] < limits["min_angle"]
    bad |= m["max_angle"] > limits["max_angle"]
    return int(bad.sum())


def distances(shape, pts):
    """Distance from each point to the shape (OpenCASCADE)."""
    out = np.empty(len(pts))
    for i, p in enumerate(pts):
        v = BRepBuilderAPI_MakeVertex(gp_Pnt(*map(float, p))).Vertex()
        d = BRepExtrema_DistShapeShape(v, shape.wrapped)
        out[i] = d.Value() if d.IsDone() else np.inf
    return out


def measure(points, cells, shape, sample=20000):
    """Failing elements, min angle and centre deviation of a mesh of quads and triangles."""
    quads = np.concatenate([c.data for c in cells if c.type == "quad"] or [np.zeros((0, 4), int)])
    tris = np.concatenate([c.data for c in cells if c.type == "triangle"] or [np.zeros((0, 3), int)])
    res = {"quads": len(quads), "triangles": len(tris), "failing": 0, "min_angle": 180.0}
    centres = []
    for conn, limits in ((quads, QUAD_LIMITS), (tris, TRI_LIMITS)):
        if len(conn) == 0:
            continue
        pts = points[conn]
        m = corner_metrics(pts)
        res["failing"] += failing(m, limits)
        res["min_angle"] = min(res["min_angle"], float(m["min_angle"].min()))
        centres.append(pts.mean(axis=1))
    centres = np.concatenate(centres)
    # every centre when few, else an even sample (the worst are near fillets everywhere)
    if len(centres) > sample:
        centres = centres[np.linspace(0, len(centres) - 1, sample).astype(int)]
    res["centre_deviation"] = float(distances(shape, centres).max())
    res["elements"] = res["quads"] + res["triangles"]
    res["failing_share"] = res["failing"] / max(res["elements"], 1)
    return res


def conformity(points, cells, shape, size):
    """Duplicate nodes, over-shared edges and boundary edges inside the model (cracks)."""
    quads = np.concatenate([c.data for c in cells if c.type == "quad"])
    key = np.round(points / (1e-6 * size)).astype(np.int64)
    dup = len(key) - len(np.unique(key, axis=0))
    edges = {}
    for q in quads:
        for a, b in zip(q, np.roll(q, -1)):
            e = (min(a, b), max(a, b))
            edges[e] = edges.get(e, 0) + 1
    over = sum(1 for c in edges.values() if c > 2)
    # an edge of one element is on the model's free boundary when both its nodes are (its
    # middle may be a chord's sagitta away); a crack has a node inside the model
    border = [e for e, c in edges.items() if c == 1]
    ends = sorted({n for e in border for n in e})
    free = ShapeAnalysis_FreeBounds(shape.wrapped, 1e-6)
    bounds = cq.Compound.makeCompound([cq.Shape.cast(free.GetClosedWires()), cq.Shape.cast(free.GetOpenWires())])
    off = dict(zip(ends, distances(bounds, points[ends]))) if ends else {}
    cracks = sum(1 for a, b in border if max(off[a], off[b]) > 1e-3 * size)
    return {"duplicate_nodes": dup, "over_shared_edges": over, "crack_edges": cracks}


def run_weldmap(weldmap, name, size, tmp):
    out = os.path.join(tmp, f"{name}_{size:g}.msh")
    rep = os.path.join(tmp, f"{name}_{size:g}.json")
    cmd = [weldmap, "mesh", os.path.join(MODELS, f"{name}.step"), "--welds",
           os.path.join(MODELS, f"{name}_welds.csv"), "--size", f"{size:g}", "-o", out, "--report", rep]
    t0 = time.perf_counter()
    p = subprocess.run(cmd, capture_output=True, text=True)
    secs = time.perf_counter() - t0
    if p.returncode not in (0, 4):
        sys.exit(f"{' '.join(cmd)} failed ({p.returncode}): {p.stderr.strip()}")
    return meshio.read(out), json.load(open(rep)), secs


# gmsh's ways to a quad mesh of a CAD shell: Frontal-Delaunay triangles recombined by Blossom
# (quad-dominant), the same with every element then subdivided into quads (all quads), and the
# quasi-structured quad mesher (Mesh.Algorithm 11), gmsh's best quads and its slowest
PEERS = {
    "gmsh-frontal": {"Mesh.Algorithm": 6, "Mesh.RecombineAll": 1},
    "gmsh-blossom": {"Mesh.Algorithm": 6, "Mesh.RecombineAll": 1, "Mesh.SubdivisionAlgorithm": 1},
    "gmsh-qs11": {"Mesh.Algorithm": 11, "Mesh.RecombineAll": 1},
}


def run_gmsh(name, size, tmp, peer="gmsh-frontal"):
    gmsh.clear()
    gmsh.option.setNumber("Mesh.RecombinationAlgorithm", 1)
    gmsh.option.setNumber("Mesh.SubdivisionAlgorithm", 0)
    gmsh.model.occ.importShapes(os.path.join(MODELS, f"{name}.step"))
    gmsh.model.occ.synchronize()
    # Blossom's subdivision halves every edge: ask for twice the size so the quads are `size`
    k = 2.0 if PEERS[peer].get("Mesh.SubdivisionAlgorithm") == 1 else 1.0
    gmsh.option.setNumber("Mesh.MeshSizeMin", k * size)
    gmsh.option.setNumber("Mesh.MeshSizeMax", k * size)
    for key, value in PEERS[peer].items():
        gmsh.option.setNumber(key, value)
    t0 = time.perf_counter()
    gmsh.model.mesh.generate(2)
    secs = time.perf_counter() - t0
    out = os.path.join(tmp, f"{name}_{size:g}_{peer}.msh")
    gmsh.write(out)
    return meshio.read(out), secs


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--weldmap", default=os.path.join(os.path.dirname(HERE), "target", "release", "weldmap"))
    ap.add_argument("--json")
    ap.add_argument("--peers", default="gmsh-frontal",
                    help=f"comma-separated, of {', '.join(PEERS)} (gmsh-qs11 takes minutes a panel)")
    ap.add_argument("--panels", default=",".join(PANELS))
    ap.add_argument("--sizes", default=",".join(f"{x:g}" for x in SIZES))
    args = ap.parse_args()
    peers = [p for p in args.peers.split(",") if p]
    for p in peers:
        if p not in PEERS:
            sys.exit(f"unknown peer {p}: one of {', '.join(PEERS)}")
    gmsh.initialize()
    gmsh.option.setNumber("General.Verbosity", 1)
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for name in args.panels.split(","):
            shape = cq.importers.importStep(os.path.join(MODELS, f"{name}.step")).val()
            for size in (float(x) for x in args.sizes.split(",")):
                mesh, report, secs = run_weldmap(args.weldmap, name, size, tmp)
                ours = measure(mesh.points, mesh.cells, shape)
                ours.update(conformity(mesh.points, mesh.cells, shape, size))
                welds = [w for f in report["faces"] for w in f["welds"]]
                ours["welds"] = len(welds)
                ours["weld_off_node"] = max((w["node_distance"] for w in welds), default=0.0)
                ours["reported_failing"] = report["quality"]["failing_any"]
                ours["seconds"] = secs
                row = {"panel": name, "size": size, "weldmap": ours}
                for peer in peers:
                    gm, gsecs = run_gmsh(name, size, tmp, peer)
                    row[peer] = measure(gm.points, gm.cells, shape)
                    row[peer]["seconds"] = gsecs
                rows.append(row)
                print(f"{name} size {size:g}")
                for who in ["weldmap"] + peers:
                    r = row[who]
                    extra = ""
                    if who == "weldmap":
                        extra = (f", welds {r['welds']} (farthest {r['weld_off_node']:.1e} from its node)"
                                 f", duplicate nodes {r['duplicate_nodes']}, cracks {r['crack_edges']}"
                                 f", over-shared edges {r['over_shared_edges']}")
                    print(f"  {who:12s} {r['quads']} quads + {r['triangles']} triangles, failing "
                          f"{r['failing']} ({100 * r['failing_share']:.2f} %), min angle {r['min_angle']:.1f} deg, "
                          f"centre deviation {r['centre_deviation']:.3f} ({r['centre_deviation'] / size:.3f} x size), "
                          f"{r['seconds']:.2f} s{extra}", flush=True)
    gmsh.finalize()
    if args.json:
        with open(args.json, "w") as f:
            json.dump(rows, f, indent=2)


if __name__ == "__main__":
    main()
