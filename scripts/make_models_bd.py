#!/usr/bin/env python3
"""Write the build123d fixtures in models/ (committed, so `cargo test` needs no Python): a bent
sheet-metal bracket (two flanges and an R5 bend, 3 faces) and a door-like skin (a cylinder
patch of radius 1812.5 trimmed by a four-sided outline, its top slanted, with R30 corners: one face, no real
corner), with their weld files. scripts/crosscheck.py checks weldmap's meshes of them with
build123d's own API (areas, distances to the faces); models/bd_areas.json keeps build123d's
areas for the Rust tests.

Run:  python scripts/make_models_bd.py   (from the repository root)
"""
import math
import os

from build123d import (BuildLine, BuildSketch, Edge, Face, Plane, Polyline, Shell, Wire, export_step,
                       extrude, fillet, make_face)

HERE = os.path.dirname(os.path.abspath(__file__))
MODELS = os.path.join(os.path.dirname(HERE), "models")

# the door skin's arc: through (0, 0), (300, 25), (600, 0) in x-y, swept along z
DOOR_CY, DOOR_R = -1787.5, 1812.5


def bracket():
    """An L bracket 80 long: a 40 high flange at y = 0, an R5 bend, a 50 deep flange at z = 0."""
    with BuildLine() as line:
        Polyline((0, 0, 40), (0, 0, 0), (0, 50, 0))
        fillet(line.vertices(), radius=5)
    return Shell.extrude(Wire(line.line.edges()), (80, 0, 0))


def door():
    """The skin trimmed by the outline (seen along y), its corners rounded R30."""
    arc = Edge.make_three_point_arc((0, 0, 0), (300, 25, 0), (600, 0, 0))
    skin = Face.extrude(arc, (0, 0, 400))
    with BuildSketch(Plane.XZ) as sk:
        with BuildLine():
            Polyline((40, 20), (560, 20), (560, 300), (40, 380), close=True)
        make_face()
        fillet(sk.vertices(), radius=30)
    return skin & extrude(sk.sketch, amount=200, both=True)


def write_welds(name, rows):
    with open(os.path.join(MODELS, name), "w") as f:
        f.write("# welds: id, x, y, z in mm (written by scripts/make_models_bd.py)\n")
        f.write("id,x,y,z\n")
        for wid, (x, y, z) in rows:
            f.write(f"{wid},{x:.9f},{y:.9f},{z:.9f}\n")


def main():
    import json
    areas = {"bd_bracket": bracket().area, "bd_door": door().area}
    with open(os.path.join(MODELS, "bd_areas.json"), "w") as f:
        json.dump({k: {"area": v} for k, v in areas.items()}, f, indent=2, sort_keys=True)
        f.write("\n")
    export_step(bracket(), os.path.join(MODELS, "bd_bracket.step"))
    write_welds("bd_bracket_welds.csv", [(f"A{k + 1}", (20.0 * (k + 1), 0.0, 25.0)) for k in range(3)]
                + [(f"B{k + 1}", (20.0 * (k + 1), 30.0, 0.0)) for k in range(3)])
    export_step(door(), os.path.join(MODELS, "bd_door.step"))
    on = lambda x, z: (x, DOOR_CY + math.sqrt(DOOR_R ** 2 - (x - 300) ** 2), z)
    write_welds("bd_door_welds.csv", [(f"D{k + 1}", on(x, z)) for k, (x, z) in
                                      enumerate([(100, 100), (300, 60), (500, 100), (150, 300), (300, 250), (480, 280)])])
    print("bd_bracket, bd_door")


if __name__ == "__main__":
    main()
