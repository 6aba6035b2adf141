#!/usr/bin/env python3
"""Random stamped pans made by OpenCASCADE (cadquery), meshed by weldmap, measured here.

Each seed gives a pan nobody tuned the mesher to: a box 250-600 x 150-400 x 20-80, its walls
drafted 3-15 deg outwards, vertical fillets R8-40, bottom fillets R4-15 (OpenCASCADE adds the
corner blends); one in four has a rim flange 15-35 wide; two in three have 1-3 round holes
R5-15 in the bottom. Welds lie on the bottom (a grid, and two beside each hole), on the front and
right walls at mid-height and on the flange. The size is 5 or 8.

weldmap meshes each pan with its welds; the mesh is then measured by panels.py's code, not
weldmap's: elements failing the default corner limits, the smallest corner angle, duplicate
nodes, edges in three or more elements, cracks, and each weld's placement from the report. A
pan is good when it is quads only, fails <= 1 %, has no angle under 30 deg, conforms and every
weld is placed by the rule (on a node, or on the boundary node at its foot).

Run:  .venv/bin/python scripts/random_pans.py [--weldmap target/release/weldmap] [--count 24]
        [--first 0] [--keep DIR] [--json out.json]
      .venv/bin/python scripts/random_pans.py --fixture 18:random_pan_18   (a named regression)
"""
import argparse
import json
import math
import os
import random
import subprocess
import sys
import tempfile
import time

import cadquery as cq
import meshio
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from panels import conformity, measure  # noqa: E402


def drafted_box(lx, ly, depth, draft, rv, rb):
    """A box drafted about its bottom, with vertical and bottom fillets."""
    from OCP.BRepOffsetAPI import BRepOffsetAPI_DraftAngle
    from OCP.gp import gp_Dir, gp_Pln, gp_Pnt
    from OCP.TopoDS import TopoDS
    box = cq.Workplane("XY").box(lx, ly, depth, centered=(True, True, False)).val()
    d = BRepOffsetAPI_DraftAngle(box.wrapped)
    for f in box.Faces():
        if abs(f.normalAt().z) < 0.5:
            d.Add(TopoDS.Face_s(f.wrapped), gp_Dir(0, 0, 1), math.radians(-draft),
                  gp_Pln(gp_Pnt(0, 0, 0), gp_Dir(0, 0, 1)))
    d.Build()
    s = cq.Shape.cast(d.Shape())
    s = s.fillet(rv, [e for e in s.Edges() if abs(e.startPoint().z - e.endPoint().z) > 1])
    return s.fillet(rb, [e for e in s.Edges()
                         if abs(e.startPoint().z) < 1e-6 and abs(e.endPoint().z) < 1e-6])


def pan(seed):
    """The pan of a seed: its shell, weld points, size, what it is made of and its holes
    (x, y, r)."""
    rng = random.Random(seed)
    while True:
        # OpenCASCADE cannot fillet every draw: draw again from the same stream
        lx, ly, depth = rng.uniform(250, 600), rng.uniform(150, 400), rng.uniform(20, 80)
        draft, rv, rb = rng.uniform(3, 15), rng.uniform(8, 40), rng.uniform(4, 15)
        flange = rng.uniform(15, 35) if rng.random() < 0.25 else 0.0
        size = rng.choice([5.0, 8.0])
        try:
            s = drafted_box(lx, ly, depth, draft, rv, rb)
            break
        except Exception:  # noqa: BLE001 (OCP raises its own StdFail types)
            continue
    faces = [f for f in s.Faces()
             if not (f.geomType() == "PLANE" and abs(f.Center().z - depth) < 1e-6)]
    rim = [f for f in s.Faces() if f.geomType() == "PLANE" and abs(f.Center().z - depth) < 1e-6][0].outerWire()
    # holes in the flat bottom, clear of its fillets and of each other
    holes = []
    flat_x, flat_y = lx / 2 - rb - 2 * size, ly / 2 - rb - 2 * size
    want = rng.choice([0, 1, 2, 3]) if rng.random() < 2 / 3 else 0
    for _ in range(200):
        if len(holes) == want:
            break
        r = rng.uniform(5, 15)
        x = rng.uniform(-flat_x + r, flat_x - r)
        y = rng.uniform(-flat_y + r, flat_y - r)
        if all(math.hypot(x - hx, y - hy) > r + hr + 4 * size for hx, hy, hr in holes):
            holes.append((x, y, r))
    if holes:
        bottom = [f for f in faces if f.geomType() == "PLANE" and abs(f.Center().z) < 1e-6][0]
        cut = bottom
        for x, y, r in holes:
            cut = cut.cut(cq.Solid.makeCylinder(r, 10, cq.Vector(x, y, -5)))
        faces = [f for f in faces if f is not bottom] + cut.Faces()
    if flange:
        bb = rim.BoundingBox()
        w = cq.Workplane("XY", origin=(0, 0, bb.zmax)).rect(bb.xlen + 2 * flange, bb.ylen + 2 * flange).val()
        faces.append(cq.Face.makeFromWires(w.fillet2D(rv + flange, w.Vertices()), [rim]))
    from make_models import onto_shell, sewn
    shell = sewn(faces)
    # welds: a grid on the bottom, two beside each hole, lines on two walls and on the flange
    pts = []
    for i in range(rng.randint(2, 4)):
        for j in range(rng.randint(1, 3)):
            p = (rng.uniform(-flat_x, flat_x), rng.uniform(-flat_y, flat_y))
            if all(math.hypot(p[0] - hx, p[1] - hy) > hr + size for hx, hy, hr in holes):
                pts.append((p[0], p[1], 0.0))
    for x, y, r in holes:
        a = rng.uniform(0, 2 * math.pi)
        g = r + rng.uniform(1.0, 3.0) * size
        pts += [(x + g * math.cos(a), y + g * math.sin(a), 0.0), (x - g * math.cos(a), y - g * math.sin(a), 0.0)]
    pitch = rng.uniform(30, 60)
    z = depth / 2
    pts += [(-lx / 2 + rv + k * pitch, -ly / 2 - 1, z) for k in range(int((lx - 2 * rv) // pitch))]
    pts += [(lx / 2 + 1, -ly / 2 + rv + k * pitch, z) for k in range(int((ly - 2 * rv) // pitch))]
    if flange:
        e = math.tan(math.radians(draft)) * depth + flange / 2
        pts += [(-lx / 2 + rv + k * pitch, ly / 2 + e, depth) for k in range(int((lx - 2 * rv) // pitch))]
    welds = onto_shell(shell, pts)
    what = (f"{lx:.0f}x{ly:.0f}x{depth:.0f} draft {draft:.1f} Rv {rv:.1f} Rb {rb:.1f}"
            f"{f' flange {flange:.0f}' if flange else ''} holes {len(holes)} size {size:g}")
    return shell, welds, size, what, holes


def run(weldmap, seed, tmp):
    shell, welds, size, what, holes = pan(seed)
    step = os.path.join(tmp, f"pan{seed}.step")
    csv = os.path.join(tmp, f"pan{seed}_welds.csv")
    cq.exporters.export(shell, step)
    with open(csv, "w") as f:
        f.write("id,x,y,z\n")
        for i, (x, y, z) in enumerate(welds):
            f.write(f"W{i + 1},{x:.9f},{y:.9f},{z:.9f}\n")
    out, rep = os.path.join(tmp, f"pan{seed}.msh"), os.path.join(tmp, f"pan{seed}.json")
    cmd = [weldmap, "mesh", step, "--welds", csv, "--size", f"{size:g}", "-o", out, "--report", rep]
    t0 = time.perf_counter()
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    secs = time.perf_counter() - t0
    row = {"seed": seed, "what": what, "seconds": round(secs, 3), "exit": p.returncode}
    if p.returncode not in (0, 4):
        row["error"] = p.stderr.strip().splitlines()[-1] if p.stderr.strip() else "no output"
        row["good"] = False
        return row
    m = meshio.read(out)
    report = json.load(open(rep))
    row.update(measure(m.points, m.cells, shell, sample=4000))
    row.update(conformity(m.points, m.cells, shell, size))
    placed = [w.get("placement") for f in report.get("faces", []) for w in f.get("welds", [])]
    # holes of radius >= size / 2, and washers of two rings or more round them
    row["holes"] = sum(1 for *_, r in holes if r >= 0.5 * size)
    row["washers"] = sum(1 for f in report.get("faces", []) for w in (f.get("washers") or [])
                         if w.get("rings", 0) >= 2)
    row["welds"] = len(welds)
    row["welds_off_rule"] = sum(1 for w in placed if w not in ("on-node", "on-boundary", "merged"))
    row["welds_unplaced"] = len(welds) - len(placed)
    why = []
    if row["triangles"]:
        why.append(f"{row['triangles']} triangles")
    if row["failing_share"] > 0.01:
        why.append(f"{100 * row['failing_share']:.1f} % failing")
    if row["min_angle"] < 30:
        why.append(f"min angle {row['min_angle']:.1f}")
    if row["duplicate_nodes"] or row["over_shared_edges"] or row["crack_edges"]:
        why.append(f"dup {row['duplicate_nodes']} over {row['over_shared_edges']} cracks {row['crack_edges']}")
    if row["welds_off_rule"] or row["welds_unplaced"]:
        why.append(f"welds off {row['welds_off_rule']} unplaced {row['welds_unplaced']}")
    row["why"] = why
    row["good"] = not why
    return row


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--weldmap", default=os.path.join(os.path.dirname(HERE), "target", "release", "weldmap"))
    ap.add_argument("--count", type=int, default=24)
    ap.add_argument("--first", type=int, default=0)
    ap.add_argument("--keep", help="keep the STEP, weld and mesh files here")
    ap.add_argument("--json")
    ap.add_argument("--fixture", action="append", default=[], metavar="SEED:NAME",
                    help="write the pan of SEED to models/NAME.step and NAME_welds.csv (a named "
                         "regression) instead of meshing")
    a = ap.parse_args()
    if a.fixture:
        models = os.path.join(os.path.dirname(HERE), "models")
        for spec in a.fixture:
            seed, name = spec.split(":")
            shell, welds, size, what, _ = pan(int(seed))
            cq.exporters.export(shell, os.path.join(models, f"{name}.step"))
            with open(os.path.join(models, f"{name}_welds.csv"), "w") as f:
                f.write(f"# welds of random pan {seed} ({what}), written by scripts/random_pans.py\n")
                f.write("id,x,y,z\n")
                for i, (x, y, z) in enumerate(welds):
                    f.write(f"W{i + 1},{x:.9f},{y:.9f},{z:.9f}\n")
            print(f"models/{name}.step: {what}")
        return
    tmp = a.keep or tempfile.mkdtemp(prefix="weldmap_pans_")
    os.makedirs(tmp, exist_ok=True)
    rows = []
    for seed in range(a.first, a.first + a.count):
        row = run(a.weldmap, seed, tmp)
        rows.append(row)
        verdict = "good" if row["good"] else "; ".join(row.get("why") or [row.get("error", "")])
        print(f"pan {seed:3d} {row['what']:<70} {row.get('quads', 0):6d} quads "
              f"{100 * row.get('failing_share', 0):5.2f} % {row.get('min_angle', 0):5.1f} deg "
              f"{row['seconds']:6.2f} s  {verdict}", flush=True)
    good = sum(r["good"] for r in rows)
    holes = sum(r.get("holes", 0) for r in rows)
    washers = sum(min(r.get("washers", 0), r.get("holes", 0)) for r in rows)
    print(f"{good} of {len(rows)} good; {washers} of {holes} holes of radius >= size / 2 "
          f"with a washer of two rings or more")
    if a.json:
        json.dump(rows, open(a.json, "w"), indent=1)


if __name__ == "__main__":
    main()
