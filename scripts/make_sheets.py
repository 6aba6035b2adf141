#!/usr/bin/env python3
"""Write the sheet-solid fixtures in models/ with cadquery (OpenCASCADE), their welds, and
what OpenCASCADE measures of them in models/sheets.json.

- sheet_pan: a 200 x 150 x 40 pan (R20 vertical, R8 bottom fillets) as a 1.0 mm sheet,
  cadquery's shell(-1.0) with the top open: 35 faces, two skins and a rim strip.
- sheet_plate: a 120 x 80 plate 2.0 thick with a hole of radius 8.
- sheet_hat: a hat section 200 long, 1.0 thick, its centre line filleted R5 (bends R4.5
  inside and R5.5 outside), round edges at the flanges' ends.
- sheet_lap: two plates stacked in a lap, 1.5 and 1.0 thick and touching over 30 mm, as two
  solids of one file; its welds are on the interface.
- sheet_stack3: three plates stacked and touching (1.0, 1.2, 0.8 thick), as three solids;
  its welds go through all three.
- sheet_wedge: a tapered sheet: a 120 x 60 plate on a flat bottom whose top rises from 1.0
  at x = 0 to 1.5 at x = 120 (the decks take its thickness node by node).
- stepped_plate: no sheet: a 100 x 60 plate on a flat bottom whose top steps from 1.0 to
  1.5 at x = 50 (its two top faces are two mid-surface pieces a step apart).

For each, sheets.json holds the thickness, each skin's area and the mid-surface's area (the
same solid made at half the thickness: its inner skin is this one's mid-surface), all by
OpenCASCADE.

Run:  .venv/bin/python scripts/make_sheets.py   (from the repository root)
"""
import csv
import json
import math
import os

import cadquery as cq
from OCP.BRepExtrema import BRepExtrema_DistShapeShape

HERE = os.path.dirname(os.path.abspath(__file__))
MODELS = os.path.join(os.path.dirname(HERE), "models")


def pan_base():
    return (cq.Workplane("XY").box(200, 150, 40, centered=(True, True, False))
            .edges("|Z").fillet(20).edges("<Z").fillet(8))


def pan(t):
    return pan_base().faces(">Z").shell(-t).val()


def plate(t):
    return (cq.Workplane("XY").box(120, 80, t, centered=(True, True, False))
            .faces(">Z").workplane().center(25, 0).hole(16).val())


def hat_centre():
    pts = [(-70, 0, 0), (-30, 0, 0), (-20, 0, 30), (20, 0, 30), (30, 0, 0), (70, 0, 0)]
    return cq.Wire.makePolygon([cq.Vector(*p) for p in pts]).fillet(5.0)


def hat(t):
    section = cq.Face.makeFromWires(hat_centre().offset2D(t / 2, "arc")[0])
    return cq.Solid.extrudeLinear(section, cq.Vector(0, 200, 0))


def lap():
    a = cq.Workplane("XY").box(150, 60, 1.5, centered=False).val()
    b = cq.Workplane("XY").box(150, 60, 1.0, centered=False).translate((0, 30, 1.5)).val()
    return cq.Compound.makeCompound([a, b]), (a, b)


def stack3():
    """Three plates 120 x 50 stacked and touching, 1.0, 1.2 and 0.8 thick, each shifted 20
    along x from the one below."""
    a = cq.Workplane("XY").box(120, 50, 1.0, centered=False).val()
    b = cq.Workplane("XY").box(120, 50, 1.2, centered=False).translate((20, 0, 1.0)).val()
    c = cq.Workplane("XY").box(120, 50, 0.8, centered=False).translate((40, 0, 2.2)).val()
    return cq.Compound.makeCompound([a, b, c])


def distance(shape, p):
    d = BRepExtrema_DistShapeShape(cq.Vertex.makeVertex(*p).wrapped, shape.wrapped)
    d.Perform()
    return d.Value()


def on_boundary(face, solid):
    """Does a point inside the face lie on the boundary of `solid`?"""
    u0, u1, v0, v1 = face._uvBounds()
    p = face.positionAt(0.5 * (u0 + u1), 0.5 * (v0 + v1))
    return distance(solid.Shells()[0], p.toTuple()) < 1e-6


def skins(solid, base, strip):
    """Areas of the faces on `base`'s boundary (the outer skin), of the strips (`strip(face)`)
    and of the rest (the inner skin)."""
    outer = inner = strips = 0.0
    for f in solid.Faces():
        if strip(f):
            strips += f.Area()
        elif on_boundary(f, base):
            outer += f.Area()
        else:
            inner += f.Area()
    return outer, inner, strips


def write_welds(name, rows):
    with open(os.path.join(MODELS, name), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["id", "x", "y", "z"])
        for k, p in enumerate(rows):
            w.writerow([f"S{k + 1}"] + [f"{c:.6f}" for c in p])


def wedge():
    """A 120 x 60 plate on z = 0 whose top rises from z = 1.0 at x = 0 to 1.5 at x = 120."""
    profile = cq.Workplane("XZ").polyline([(0, 0), (120, 0), (120, 1.5), (0, 1.0)]).close()
    return profile.extrude(-60).val()


def wedge_facts(s):
    """The wedge's thickness range and its mid-surface's area, by OpenCASCADE: the bottom
    and the top are the two largest faces; the mid-surface is the plane half way between."""
    bottom, top = sorted(sorted(s.Faces(), key=lambda f: -f.Area())[:2], key=lambda f: f.Center().z)
    corners = [cq.Vector(0, 0, 0.5), cq.Vector(120, 0, 0.75), cq.Vector(120, 60, 0.75), cq.Vector(0, 60, 0.5)]
    mid = cq.Face.makeFromWires(cq.Wire.makePolygon(corners, close=True))
    return {"thickness": [1.0, 1.5], "faces": len(s.Faces()), "volume": s.Volume(),
            "outer_area": top.Area(), "inner_area": bottom.Area(), "mid_area": mid.Area()}


def stepped():
    """A 100 x 60 plate, 1.0 thick for x < 50 and 1.5 beyond, on a flat bottom at z = 0."""
    thin = cq.Workplane("XY").box(50, 60, 1.0, centered=(False, False, False))
    thick = cq.Workplane("XY").box(50, 60, 1.5, centered=(False, False, False)).translate((50, 0, 0))
    return thin.union(thick).clean().val()


def main():
    facts = {}
    # the pan: outer skin is the filleted box's, the rim strip the plane at the top
    base = pan_base().val()
    rim = lambda f: f.geomType() == "PLANE" and abs(f.Center().z - 40) < 1e-6
    s = pan(1.0)
    outer, inner, strips = skins(s, base, rim)
    mid = skins(pan(0.5), base, rim)[1]
    facts["sheet_pan"] = {"thickness": 1.0, "outer_area": outer, "inner_area": inner,
                          "mid_area": mid, "faces": len(s.Faces()), "volume": s.Volume()}
    cq.exporters.export(s, os.path.join(MODELS, "sheet_pan.step"))
    write_welds("sheet_pan_welds.csv", [(-50, -30, 0), (40, 20, 0), (0, 0, 1), (60, -40, 1),
                                        (-60, 40, 0.5), (0, -75, 20), (50, -75, 25), (-40, 74, 15),
                                        (99, 10, 30), (-99.5, -20, 12)])
    # the plate: skins are the top and bottom
    s = plate(2.0)
    flat = [f for f in s.Faces() if f.geomType() == "PLANE" and abs(abs(f.normalAt().z) - 1) < 1e-9]
    facts["sheet_plate"] = {"thickness": 2.0, "outer_area": flat[0].Area(), "inner_area": flat[1].Area(),
                            "mid_area": flat[0].Area(), "faces": len(s.Faces()), "volume": s.Volume()}
    cq.exporters.export(s, os.path.join(MODELS, "sheet_plate.step"))
    write_welds("sheet_plate_welds.csv", [(-40, -25, 2), (-40, 25, 2), (0, 0, 2), (45, 20, 0),
                                          (45, -25, 1), (25, 14, 2)])
    # the hat: its mid-surface is the centre line swept
    s = hat(1.0)
    ends = lambda f: f.geomType() == "PLANE" and abs(abs(f.normalAt().y) - 1) < 1e-9
    caps = lambda f: ends(f) or (f.geomType() == "CYLINDER" and f.Area() < 400)
    wide = [f for f in s.Faces() if not caps(f)]
    facts["sheet_hat"] = {"thickness": 1.0, "skins_area": sum(f.Area() for f in wide),
                          "mid_area": hat_centre().Length() * 200.0, "faces": len(s.Faces()),
                          "volume": s.Volume()}
    cq.exporters.export(s, os.path.join(MODELS, "sheet_hat.step"))
    write_welds("sheet_hat_welds.csv", [(-50, 20, 0), (-50, 100, 0.5), (50, 60, -0.5), (0, 40, 30.5),
                                        (0, 150, 29.5), (-25, 80, 15)])
    # the lap: two solids, welds on the interface z = 1.5
    both, (a, b) = lap()
    facts["sheet_lap"] = {"thickness": [1.5, 1.0], "mid_area": [150 * 60.0, 150 * 60.0],
                          "faces": len(both.Faces()), "gap": 1.25}
    cq.exporters.export(both, os.path.join(MODELS, "sheet_lap.step"))
    write_welds("sheet_lap_welds.csv", [(x, 45, 1.5) for x in (15, 45, 75, 105, 135)])
    # the three-sheet stack: welds through all three where they overlap (x 40..120)
    s = stack3()
    facts["sheet_stack3"] = {"thickness": [1.0, 1.2, 0.8], "gaps": [1.1, 1.0], "faces": len(s.Faces())}
    cq.exporters.export(s, os.path.join(MODELS, "sheet_stack3.step"))
    write_welds("sheet_stack3_welds.csv", [(x, 25, 2.2) for x in (55, 80, 105)])
    s = wedge()
    facts["sheet_wedge"] = wedge_facts(s)
    cq.exporters.export(s, os.path.join(MODELS, "sheet_wedge.step"))
    write_welds("sheet_wedge_welds.csv", [(30, 30, 0), (90, 30, 1.375), (60, 15, 0.6)])
    stepped().exportStep(os.path.join(MODELS, "stepped_plate.step"))
    for name, f in facts.items():
        print(name, {k: (round(v, 4) if isinstance(v, float) else v) for k, v in f.items()})
    with open(os.path.join(MODELS, "sheets.json"), "w") as f:
        json.dump(facts, f, indent=2, sort_keys=True)
        f.write("\n")


if __name__ == "__main__":
    main()
