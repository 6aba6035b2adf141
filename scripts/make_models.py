#!/usr/bin/env python3
"""Write the STEP fixtures in models/ with cadquery (OpenCASCADE), plus their areas and welds.

Each fixture is one face exported as STEP (millimetres, as cadquery writes it).
`models/areas.json` holds the face area computed by OpenCASCADE, so the Rust tests can
compare mesh areas without Python.  Weld files are written as CSV, every weld projected onto
the face by OpenCASCADE so that it lies on the surface.

Run:  python scripts/make_models.py   (from the repository root)
"""
import csv
import json
import math
import os
import sys

import cadquery as cq
from OCP.BRep import BRep_Tool
from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeEdge, BRepBuilderAPI_MakeFace, BRepBuilderAPI_MakeWire
from OCP.BRepLib import BRepLib
from OCP.GCE2d import GCE2d_MakeSegment
from OCP.Geom2d import Geom2d_BSplineCurve
from OCP.GeomAPI import GeomAPI_PointsToBSplineSurface, GeomAPI_ProjectPointOnSurf
from OCP.gp import gp_Pnt, gp_Pnt2d
from OCP.TColgp import TColgp_Array1OfPnt2d, TColgp_Array2OfPnt
from OCP.TColStd import TColStd_Array1OfInteger, TColStd_Array1OfReal
from OCP.ShapeFix import ShapeFix_Face

HERE = os.path.dirname(os.path.abspath(__file__))
MODELS = os.path.join(os.path.dirname(HERE), "models")


def semi_annulus():
    """The paper's Fig. 5 face: flat half annulus, radii 11 and 31, y >= 0."""
    r1, r2 = 11.0, 31.0
    w = (
        cq.Workplane("XY")
        .moveTo(r1, 0)
        .lineTo(r2, 0)
        .threePointArc((0, r2), (-r2, 0))
        .lineTo(-r1, 0)
        .threePointArc((0, r1), (r1, 0))
        .close()
    )
    return cq.Face.makeFromWires(w.wires().val())


def bspline_surface(nu=7, nv=6, lx=200.0, ly=120.0, amp=12.0):
    pts = TColgp_Array2OfPnt(1, nu, 1, nv)
    for i in range(nu):
        for j in range(nv):
            x = lx * i / (nu - 1)
            y = ly * j / (nv - 1)
            z = amp * math.sin(math.pi * i / (nu - 1)) * math.sin(math.pi * j / (nv - 1)) + 0.03 * x
            pts.SetValue(i + 1, j + 1, gp_Pnt(x, y, z))
    return GeomAPI_PointsToBSplineSurface(pts, 3, 3).Surface()


def bspline_panel():
    """Doubly curved B-spline panel, 200 x 120 mm footprint, its natural 4-sided boundary."""
    surf = bspline_surface()
    u0, u1, v0, v1 = surf.Bounds()
    return cq.Face(BRepBuilderAPI_MakeFace(surf, u0, u1, v0, v1, 1e-7).Face())


def trimmed_bspline():
    """A B-spline surface trimmed to a curved 4-sided region whose sides are not (u,v) iso-lines."""
    surf = bspline_surface()
    u0, u1, v0, v1 = surf.Bounds()

    def uv(a, b):
        return gp_Pnt2d(u0 + a * (u1 - u0), v0 + b * (v1 - v0))

    corners = [uv(0.12, 0.18), uv(0.85, 0.08), uv(0.9, 0.86), uv(0.2, 0.78)]
    bulges = [(0.0, -0.06), (0.05, 0.0), (0.0, 0.05), (-0.07, 0.0)]
    wire = BRepBuilderAPI_MakeWire()
    for k in range(4):
        a, b = corners[k], corners[(k + 1) % 4]
        mid = gp_Pnt2d(
            0.5 * (a.X() + b.X()) + bulges[k][0] * (u1 - u0),
            0.5 * (a.Y() + b.Y()) + bulges[k][1] * (v1 - v0),
        )
        poles = TColgp_Array1OfPnt2d(1, 3)
        poles.SetValue(1, a)
        poles.SetValue(2, mid)
        poles.SetValue(3, b)
        knots = TColStd_Array1OfReal(1, 2)
        knots.SetValue(1, 0.0)
        knots.SetValue(2, 1.0)
        mults = TColStd_Array1OfInteger(1, 2)
        mults.SetValue(1, 3)
        mults.SetValue(2, 3)
        c2d = Geom2d_BSplineCurve(poles, knots, mults, 2)
        edge = BRepBuilderAPI_MakeEdge(c2d, surf).Edge()
        BRepLib.BuildCurves3d_s(edge, 1e-7)
        wire.Add(edge)
    face = BRepBuilderAPI_MakeFace(surf, wire.Wire(), True).Face()
    fix = ShapeFix_Face(face)
    fix.Perform()
    return cq.Face(fix.Face())


def six_edges():
    """Planar face with 6 edges: 4 clear corners and 2 nearly straight vertices (172 and 175 deg)."""
    pts = [(0, 0), (55, -3.5), (120, 0), (120, 70), (60, 72.6), (0, 70)]
    w = cq.Workplane("XY").polyline(pts).close()
    return cq.Face.makeFromWires(w.wires().val())


def three_sided():
    """Quarter disk of radius 50: three corners (two lines and an arc)."""
    r = 50.0
    w = (
        cq.Workplane("XY")
        .moveTo(0, 0)
        .lineTo(r, 0)
        .threePointArc((r * math.cos(math.pi / 4), r * math.sin(math.pi / 4)), (0, r))
        .close()
    )
    return cq.Face.makeFromWires(w.wires().val())


def cylinder_faces(radius, height, angle_deg):
    solid = cq.Solid.makeCylinder(radius, height, angleDegrees=angle_deg)
    return [f for f in solid.Faces() if f.geomType() == "CYLINDER"]


def quarter_cylinder():
    """The paper's Fig. 7 bearing wall: radius 40, 90 deg, height 60."""
    return cylinder_faces(40.0, 60.0, 90.0)[0]


def full_cylinder():
    """Lateral face of a full cylinder, radius 25, height 80: its loop is circle, seam, circle, seam."""
    return cylinder_faces(25.0, 80.0, 360.0)[0]


def cone_sector():
    """A 120 deg sector of a conical frustum, radii 40 and 20, height 50."""
    solid = cq.Solid.makeCone(40.0, 20.0, 50.0, angleDegrees=120.0)
    return [f for f in solid.Faces() if f.geomType() == "CONE"][0]


def plate_with_hole():
    """100 x 80 plate with a hole of radius 10: a washer round it (docs/method.md, "Washers")."""
    return cq.Workplane("XY").rect(100, 80).extrude(1).faces("<Z").workplane().hole(20).faces("<Z").val()


def twin_holes():
    """100 x 80 plate with two holes of radius 10 only 4 apart: no room for a washer each, so
    no block layout (the fallbacks fill it)."""
    return (cq.Workplane("XY").rect(100, 80).extrude(1).faces("<Z").workplane()
            .pushPoints([(-12, 0), (12, 0)]).hole(20).faces("<Z").val())


def offset_panel():
    """A face on an OFFSET_SURFACE (of the B-spline panel, 2 mm): truck-stepio cannot convert it."""
    from OCP.Geom import Geom_OffsetSurface
    base = bspline_surface()
    off = Geom_OffsetSurface(base, 2.0)
    u0, u1, v0, v1 = base.Bounds()
    return cq.Face(BRepBuilderAPI_MakeFace(off, u0, u1, v0, v1, 1e-7).Face())


def mixed_shell():
    """Two faces in one shell: the semi-annulus (converts) and the offset panel (does not)."""
    return cq.Compound.makeCompound([semi_annulus(), offset_panel().translate((0, 0, 50))])


def two_arcs():
    """A disc of radius 20 bounded by two half circles: 2 vertices, no corners."""
    w = cq.Workplane("XY").moveTo(20, 0).threePointArc((0, 20), (-20, 0)).threePointArc((0, -20), (20, 0)).close()
    return cq.Face.makeFromWires(w.wires().val())


def bent_flange():
    """Two planar faces sharing an edge: a 100 x 60 floor and a 40 x 60 wall at 90 deg."""
    from OCP.BRepPrimAPI import BRepPrimAPI_MakePrism
    from OCP.gp import gp_Vec
    wire = cq.Wire.makePolygon([cq.Vector(0, 0, 40), cq.Vector(0, 0, 0), cq.Vector(100, 0, 0)])
    return cq.Shape.cast(BRepPrimAPI_MakePrism(wire.wrapped, gp_Vec(0, 60, 0)).Shape())


def hat_channel():
    """A hat-section channel 300 long: two flanges, two inclined walls, two fillets and the
    floor (the hat's top), 7 faces in a strip sharing their long edges."""
    from OCP.BRepPrimAPI import BRepPrimAPI_MakePrism
    from OCP.gp import gp_Vec
    pts = [(-70, 0), (-40, 0), (-28, 45), (28, 45), (40, 0), (70, 0)]
    wire = cq.Wire.makePolygon([cq.Vector(0, y, z) for y, z in pts])
    corners = [v for v in wire.Vertices() if abs(v.Z - 45) < 1e-9]
    wire = wire.fillet2D(8.0, corners)
    return cq.Shape.cast(BRepPrimAPI_MakePrism(wire.wrapped, gp_Vec(300, 0, 0)).Shape())


def patch_panel():
    """The B-spline panel's surface cut into 2 x 2 patches meeting at an interior vertex off
    the middle, sewn into one shell so the patches share their edges."""
    from OCP.BRepBuilderAPI import BRepBuilderAPI_Sewing
    surf = bspline_surface()
    u0, u1, v0, v1 = surf.Bounds()
    us = [u0, u0 + 0.45 * (u1 - u0), u1]
    vs = [v0, v0 + 0.6 * (v1 - v0), v1]
    sew = BRepBuilderAPI_Sewing(1e-6)
    for i in range(2):
        for j in range(2):
            sew.Add(BRepBuilderAPI_MakeFace(surf, us[i], us[i + 1], vs[j], vs[j + 1], 1e-7).Face())
    sew.Perform()
    return cq.Shape.cast(sew.SewedShape())


def holed_flange():
    """A channel of three planar faces: a 100 x 60 floor with a hole of radius 10 and a 40 mm
    wall on each long side, the left one with a hole of radius 6. The two holed faces cannot be
    mapped (--fallback tri fills them); the right wall can, and they share edges."""
    from OCP.BRepBuilderAPI import BRepBuilderAPI_Sewing
    V = cq.Vector
    circle = lambda c, n, r: cq.Wire.makeCircle(r, V(*c), V(*n))
    floor = cq.Face.makeFromWires(
        cq.Wire.makePolygon([V(0, 0, 0), V(100, 0, 0), V(100, 60, 0), V(0, 60, 0)], close=True),
        [circle((50, 30, 0), (0, 0, 1), 10.0)])
    left = cq.Face.makeFromWires(
        cq.Wire.makePolygon([V(0, 0, 0), V(0, 60, 0), V(0, 60, 40), V(0, 0, 40)], close=True),
        [circle((0, 30, 20), (1, 0, 0), 6.0)])
    right = cq.Face.makeFromWires(
        cq.Wire.makePolygon([V(100, 0, 0), V(100, 0, 40), V(100, 60, 40), V(100, 60, 0)], close=True))
    sew = BRepBuilderAPI_Sewing(1e-6)
    for f in (floor, left, right):
        sew.Add(f.wrapped)
    sew.Perform()
    return cq.Shape.cast(sew.SewedShape())


def twin_hole_flange():
    """The holed flange's channel with two holes 4 apart in the floor (radius 10) and in the
    left wall (radius 6): those two faces have no block layout (--fallback tri fills them);
    the right wall is mapped, and they share edges."""
    from OCP.BRepBuilderAPI import BRepBuilderAPI_Sewing
    V = cq.Vector
    circle = lambda c, n, r: cq.Wire.makeCircle(r, V(*c), V(*n))
    floor = cq.Face.makeFromWires(
        cq.Wire.makePolygon([V(0, 0, 0), V(100, 0, 0), V(100, 60, 0), V(0, 60, 0)], close=True),
        [circle((38, 30, 0), (0, 0, 1), 10.0), circle((62, 30, 0), (0, 0, 1), 10.0)])
    left = cq.Face.makeFromWires(
        cq.Wire.makePolygon([V(0, 0, 0), V(0, 60, 0), V(0, 60, 40), V(0, 0, 40)], close=True),
        [circle((0, 22, 20), (1, 0, 0), 6.0), circle((0, 38, 20), (1, 0, 0), 6.0)])
    right = cq.Face.makeFromWires(
        cq.Wire.makePolygon([V(100, 0, 0), V(100, 0, 40), V(100, 60, 40), V(100, 60, 0)], close=True))
    sew = BRepBuilderAPI_Sewing(1e-6)
    for f in (floor, left, right):
        sew.Add(f.wrapped)
    sew.Perform()
    return cq.Shape.cast(sew.SewedShape())


def t_flange():
    """A 100 x 60 floor with walls 40 high: along x = 0 two side by side (25 and 35 wide),
    along x = 100 one over y = 10..45 only. Sewing splits the floor's edges at the walls'
    vertices, so a floor side is several CAD edges where each wall's is one: sides shared in
    part, which the plan meets by giving the floor's side the walls' nodes end to end."""
    from OCP.BRepBuilderAPI import BRepBuilderAPI_Sewing
    V = cq.Vector
    poly = lambda pts: cq.Face.makeFromWires(cq.Wire.makePolygon([V(*p) for p in pts], close=True))
    sew = BRepBuilderAPI_Sewing(1e-6)
    for f in (poly([(0, 0, 0), (100, 0, 0), (100, 60, 0), (0, 60, 0)]),
              poly([(0, 0, 0), (0, 25, 0), (0, 25, 40), (0, 0, 40)]),
              poly([(0, 25, 0), (0, 60, 0), (0, 60, 40), (0, 25, 40)]),
              poly([(100, 10, 0), (100, 10, 40), (100, 45, 40), (100, 45, 0)])):
        sew.Add(f.wrapped)
    sew.Perform()
    return cq.Shape.cast(sew.SewedShape())


def drafted_pan():
    """The stamped pan as a solid: a 400 x 300 x 60 box, its four walls drafted 5 deg outwards
    about the bottom, R15 vertical and R10 bottom fillets (OpenCASCADE adds the corner blends)."""
    from OCP.BRepOffsetAPI import BRepOffsetAPI_DraftAngle
    from OCP.gp import gp_Dir, gp_Pln, gp_Pnt
    from OCP.TopoDS import TopoDS
    box = cq.Workplane("XY").box(400, 300, 60, centered=(True, True, False)).val()
    draft = BRepOffsetAPI_DraftAngle(box.wrapped)
    for f in box.Faces():
        if abs(f.normalAt().z) < 0.5:
            draft.Add(TopoDS.Face_s(f.wrapped), gp_Dir(0, 0, 1), math.radians(-5),
                      gp_Pln(gp_Pnt(0, 0, 0), gp_Dir(0, 0, 1)))
    draft.Build()
    s = cq.Shape.cast(draft.Shape())
    s = s.fillet(15, [e for e in s.Edges() if abs(e.startPoint().z - e.endPoint().z) > 1])
    return s.fillet(10, [e for e in s.Edges()
                         if abs(e.startPoint().z) < 1e-6 and abs(e.endPoint().z) < 1e-6])


def open_top(solid):
    """The solid's faces but its top (the plane at z = 60), and the top's outer wire."""
    top = [f for f in solid.Faces() if f.geomType() == "PLANE" and abs(f.Center().z - 60) < 1e-6]
    return [f for f in solid.Faces() if f not in top], top[0].outerWire()


def sewn(faces):
    from OCP.BRepBuilderAPI import BRepBuilderAPI_Sewing
    sew = BRepBuilderAPI_Sewing(1e-6)
    for f in faces:
        sew.Add(f.wrapped)
    sew.Perform()
    return cq.Shape.cast(sew.SewedShape())


def stamped_pan():
    """A stamped pan, open at the top: bottom, 4 drafted walls, 4 vertical and 4 bottom
    fillets, 4 corner blends (17 faces). The bottom's loop is 4 lines and 4 arcs, all tangent."""
    faces, _ = open_top(drafted_pan())
    return sewn(faces)


def pan_flange():
    """The stamped pan with a 25 mm planar flange round its rim: the flange is a ring face
    (its hole is the rim, a rounded rectangle), 18 faces."""
    faces, rim = open_top(drafted_pan())
    flange = cq.Face.makeFromWires(flange_outline(rim, 25.0), [rim])
    return sewn(faces + [flange])


def flange_outline(rim, width):
    """A rounded rectangle `width` outside the rim (lines and circles: an offset curve of the
    rim's ellipses would not be written to STEP)."""
    bb = rim.BoundingBox()
    w = cq.Workplane("XY", origin=(0, 0, bb.zmax)).rect(bb.xlen + 2 * width, bb.ylen + 2 * width).val()
    return w.fillet2D(15.0 + width, w.Vertices())


def rounded_plate():
    """A 300 x 200 plate with R30 corners: one planar face whose loop has no corner at all."""
    w = cq.Workplane("XY").rect(300, 200).val()
    return cq.Face.makeFromWires(w.fillet2D(30.0, w.Vertices()))


def hat_end_flanges():
    """A hat section 240 long (flanges, inclined walls with R8 bends, top) with a 20 mm
    flange turned up at each end, in the end plane: a planar strip round the hat's outline
    (above the top and walls, beyond the flanges' ends), 11 + 2 faces."""
    from OCP.BRepPrimAPI import BRepPrimAPI_MakePrism
    from OCP.gp import gp_Vec
    V = cq.Vector
    pts = [(-70, 0), (-40, 0), (-28, 45), (28, 45), (40, 0), (70, 0)]
    wire = cq.Wire.makePolygon([V(0, y, z) for y, z in pts])
    wire = wire.fillet2D(8.0, [v for v in wire.Vertices() if abs(abs(v.Y) - 70) > 1e-9])
    body = cq.Shape.cast(BRepPrimAPI_MakePrism(wire.wrapped, gp_Vec(240, 0, 0)).Shape())
    # the hat's outline closed along z = 0, offset by 20, less the hat and anything below z = 0
    closed = cq.Wire.assembleEdges(wire.Edges() + [cq.Edge.makeLine(V(0, 70, 0), V(0, -70, 0))])
    ring = cq.Face.makeFromWires(closed.offset2D(20.0, "arc")[0]).cut(cq.Face.makeFromWires(closed))
    below = cq.Solid.makeBox(10, 400, 100, pnt=V(-5, -200, -100))
    strip = ring.cut(below).Faces()[0]
    ends = [strip, strip.translate(V(240, 0, 0))]
    return sewn(body.Faces() + ends)


def hyperbola_face():
    """A cone (R40 at the base, 80 high) cut by the plane x = 10, parallel to its axis: the cut
    face is bounded by a HYPERBOLA and a line, as OpenCASCADE writes such a section."""
    cone = cq.Solid.makeCone(40, 0, 80, pnt=cq.Vector(0, 0, 0), dir=cq.Vector(0, 0, 1))
    cut = cone.cut(cq.Solid.makeBox(100, 100, 100, pnt=cq.Vector(10, -50, -10)))
    return next(f for f in cut.Faces() if f.geomType() == "PLANE" and abs(f.normalAt().x) > 0.99)


def bearing_sector():
    """The paper's Fig. 7-8 solid: a 120 deg sector of a bearing ring, radii 30 and 50, height
    25 (six faces: two cylinders, two annular sectors, two end planes)."""
    section = cq.Workplane("XZ").moveTo(30, 0).lineTo(50, 0).lineTo(50, 25).lineTo(30, 25).close()
    return section.revolve(120, (0, 0, 0), (0, 1, 0)).val()


def lofted_block():
    """A block lofted (ruled) from a 60 x 40 rectangle at z = 0 to a 40 x 30 one turned 15 deg
    at z = 35: its four sides are twisted ruled surfaces."""
    bottom = cq.Wire.makePolygon([cq.Vector(x, y, 0) for x, y in
                                  [(-30, -20), (30, -20), (30, 20), (-30, 20)]], close=True)
    c, s_ = math.cos(math.radians(15)), math.sin(math.radians(15))
    top = cq.Wire.makePolygon([cq.Vector(c * x - s_ * y, s_ * x + c * y, 35) for x, y in
                               [(-20, -15), (20, -15), (20, 15), (-20, 15)]], close=True)
    return cq.Solid.makeLoft([bottom, top], True)


def holed_block():
    """A 100 x 80 x 40 block with a 30 mm bore through it along z (7 faces: a sweep from
    the top to the bottom, the bore a linking face)."""
    return cq.Workplane("XY").box(100, 80, 40).faces(">Z").workplane().hole(30).val()


def l_ring():
    """A bearing ring of L section (bore R40, hub to R55 and 40 high, flange out to R75 and
    12 thick) revolved through 90 deg about z (8 faces: two L caps, six revolved walls)."""
    section = (cq.Workplane("XZ").polyline([(40, 0), (75, 0), (75, 12), (55, 12), (55, 40), (40, 40)])
               .close())
    return section.revolve(90, (0, 0, 0), (0, 1, 0)).val()


def holed_bracket():
    """A lug: a plate 85 x 50 with a round end (R25) and two holes (R10 at the end's centre,
    R5 near the other end), extruded 12 along z (a sweep whose source has two holes)."""
    prof = (cq.Workplane("XY").moveTo(0, -25).lineTo(60, -25).threePointArc((85, 0), (60, 25))
            .lineTo(0, 25).close().extrude(12))
    return prof.faces(">Z").workplane().pushPoints([(60, 0)]).hole(20).faces(">Z").workplane() \
        .pushPoints([(15, 0)]).hole(10).val()


def t_arc():
    """A T section (flange 40 x 8, web 8 x 24) swept along a 90 deg arc of radius 120 in
    the xy plane."""
    path = cq.Wire.assembleEdges([cq.Edge.makeCircle(120, cq.Vector(120, 0, 0), cq.Vector(0, 0, 1), 90, 180)])
    start = path.startPoint()
    tangent = path.tangentAt(0)
    plane = cq.Plane(origin=start, xDir=cq.Vector(0, 0, 1).cross(tangent).normalized(), normal=tangent)
    section = (cq.Workplane(plane).polyline([(-20, 0), (20, 0), (20, 8), (4, 8), (4, 32), (-4, 32),
                                             (-4, 8), (-20, 8)]).close())
    return section.sweep(cq.Workplane(obj=path)).val()


def bspline_top_block():
    """An 80 x 60 block whose top is a B-spline surface (a bump and a slope, 30-46 mm high):
    a box split by the surface, its lower part."""
    from OCP.BRepAlgoAPI import BRepAlgoAPI_Splitter
    from OCP.TopTools import TopTools_ListOfShape
    surf = bspline_surface(nu=6, nv=5, lx=120.0, ly=100.0, amp=8.0)
    sheet = cq.Face(BRepBuilderAPI_MakeFace(surf, 1e-6).Face()).translate(cq.Vector(-20, -20, 32))
    box = cq.Solid.makeBox(80, 60, 60)
    sp = BRepAlgoAPI_Splitter()
    args, tools = TopTools_ListOfShape(), TopTools_ListOfShape()
    args.Append(box.wrapped)
    tools.Append(sheet.wrapped)
    sp.SetArguments(args)
    sp.SetTools(tools)
    sp.Build()
    solids = cq.Shape.cast(sp.Shape()).Solids()
    return min(solids, key=lambda x: x.Center().z)


def project(face, pts):
    """Project points onto the face's surface with OpenCASCADE."""
    surf = BRep_Tool.Surface_s(face.wrapped)
    out = []
    for p in pts:
        proj = GeomAPI_ProjectPointOnSurf(gp_Pnt(*p), surf)
        q = proj.NearestPoint()
        out.append((q.X(), q.Y(), q.Z()))
    return out


def onto_shell(shape, pts):
    """The nearest point of the shape's faces to each point (OpenCASCADE's distance)."""
    from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeVertex
    from OCP.BRepExtrema import BRepExtrema_DistShapeShape
    out = []
    for p in pts:
        v = BRepBuilderAPI_MakeVertex(gp_Pnt(*p)).Vertex()
        d = BRepExtrema_DistShapeShape(v, shape.wrapped)
        q = d.PointOnShape2(1)
        out.append((q.X(), q.Y(), q.Z()))
    return out


def along(wire, pitch, start=0.0):
    """Points at `pitch` along a closed wire, by arc length."""
    n = int(wire.Length() // pitch)
    return [tuple(wire.positionAt((start + k * pitch) / wire.Length(), "length")) for k in range(n)]


def pan_welds(shape):
    """Welds on the pan's bottom (a 3 x 2 pattern and two near a rounded corner) and a line on
    the front and right walls at mid-height, 40 mm pitch."""
    pts = [(x, y, 0.0) for x in (-120, 0, 120) for y in (-70, 70)] + [(-170, -120, 0), (165, 115, 0)]
    pts += [(-140 + 40 * k, -160, 30) for k in range(8)] + [(210, -100 + 40 * k, 30) for k in range(6)]
    pts = onto_shell(shape, pts)
    return [(f"P{i + 1}", p) for i, p in enumerate(pts)]


def write_welds(name, rows):
    path = os.path.join(MODELS, name)
    with open(path, "w", newline="") as f:
        f.write("# welds: id, x, y, z in mm (written by scripts/make_models.py)\n")
        w = csv.writer(f)
        w.writerow(["id", "x", "y", "z"])
        for wid, (x, y, z) in rows:
            w.writerow([wid, f"{x:.9f}", f"{y:.9f}", f"{z:.9f}"])


def plate(x0, x1, y0, y1, z):
    return cq.Face.makeFromWires(cq.Wire.makePolygon(
        [cq.Vector(x, y, z) for x, y in [(x0, y0), (x1, y0), (x1, y1), (x0, y1)]], close=True))


def assemblies():
    """Sheets joined by spot welds (each STEP shell a part), with their weld files: a lap joint
    (two 200 x 100 plates 1.5 mm apart overlapping in a 30 mm strip, one file), a hat channel
    on a floor panel 1.2 mm below its flanges (two files), and a stack of three 100 x 60
    sheets 1.2 mm apart (one file). Welds at mid-gap, so each is within 0.75 of its sheets."""
    lap = cq.Compound.makeCompound([plate(0, 200, 0, 100, 0.0), plate(170, 370, 0, 100, 1.5)])
    cq.exporters.export(lap, os.path.join(MODELS, "lap_joint.step"))
    write_welds("lap_joint_welds.csv", [(f"S{k + 1}", (185.0, 20.0 + 20 * k, 0.75)) for k in range(4)])
    cq.exporters.export(hat_channel(), os.path.join(MODELS, "hat_floor_hat.step"))
    cq.exporters.export(plate(-10, 310, -90, 90, -1.2), os.path.join(MODELS, "hat_floor_floor.step"))
    left = [(f"L{k + 1}", (20 + 40 * k, -55.0, -0.6)) for k in range(7)]
    right = [(f"R{k + 1}", (40 + 40 * k, 55.0, -0.6)) for k in range(7)]
    write_welds("hat_floor_welds.csv", left + right)
    stack = cq.Compound.makeCompound([plate(0, 100, 0, 60, 1.2 * k) for k in range(3)])
    cq.exporters.export(stack, os.path.join(MODELS, "stack3.step"))
    write_welds("stack3_welds.csv", [(f"T{k + 1}", (20.0 + 30 * k, 30.0, 1.2)) for k in range(3)])
    placed_assemblies()
    seamless_band()
    print("assemblies: lap_joint, hat_floor_hat + hat_floor_floor, stack3, placed_plates, nested_assembly")


# the seamless band: radius and height of its cylinder
BAND = {"r": 30.0, "h": 40.0}


def seamless_band():
    """A band of a cylinder (R30, 40 high) as some exporters write it: two full circles as two
    loops and no seam edge. OpenCASCADE's own modelling always adds the seam, so the face is
    built from the surface and the two wires (no pcurves: OpenCASCADE calls it invalid until
    ShapeFix adds them, and reads the STEP file back with them). Two welds on the wall."""
    from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeEdge, BRepBuilderAPI_MakeFace, BRepBuilderAPI_MakeWire
    from OCP.Geom import Geom_CylindricalSurface
    from OCP.gp import gp_Ax2, gp_Ax3, gp_Circ, gp_Dir, gp_Pnt
    r, h = BAND["r"], BAND["h"]
    surf = Geom_CylindricalSurface(gp_Ax3(gp_Pnt(0, 0, 0), gp_Dir(0, 0, 1)), r)

    def circle(z, reverse):
        e = BRepBuilderAPI_MakeEdge(gp_Circ(gp_Ax2(gp_Pnt(0, 0, z), gp_Dir(0, 0, 1)), r)).Edge()
        if reverse:
            e.Reverse()
        return BRepBuilderAPI_MakeWire(e).Wire()

    mf = BRepBuilderAPI_MakeFace(surf, circle(0.0, False), True)
    mf.Add(circle(h, True))
    cq.exporters.export(cq.Face(mf.Face()), os.path.join(MODELS, "seamless_band.step"))
    write_welds("seamless_band_welds.csv", [("B1", (r * math.cos(1.0), r * math.sin(1.0), 12.0)),
                                            ("B2", (r * math.cos(3.5), r * math.sin(3.5), 27.0))])


# the second plate of placed_plates: its size in its own frame and where the assembly puts it
PLACED_B = {"size": (150.0, 60.0, 1.0), "at": (200.0, 10.0, 1.0), "turn_deg": 30.0}


def placed_assemblies():
    """STEP assemblies as cadquery writes them (products placed by NEXT_ASSEMBLY_USAGE_OCCURRENCE
    and ITEM_DEFINED_TRANSFORMATION, the shapes in their own frames):

      * placed_plates: a 300 x 100 x 1 plate, and a 150 x 60 x 1 plate moved to (200, 10, 1) and
        turned 30 degrees about z so that it laps the first; three welds where they touch (z = 1).
      * nested_assembly: a floor and a sub-assembly of two instances of one bracket (an L of
        sheet), the sub-assembly placed twice, the second turned: four brackets of one product.
    """
    lx, ly, t = PLACED_B["size"]
    a = cq.Workplane("XY").box(300, 100, 1, centered=False)
    b = cq.Workplane("XY").box(lx, ly, t, centered=False)
    turn = PLACED_B["turn_deg"]
    assy = cq.Assembly(name="placed_plates")
    assy.add(a, name="plate_a")
    assy.add(b, name="plate_b", loc=cq.Location(cq.Vector(*PLACED_B["at"]), cq.Vector(0, 0, 1), turn))
    assy.export(os.path.join(MODELS, "placed_plates.step"))
    c, s_ = math.cos(math.radians(turn)), math.sin(math.radians(turn))
    x0, y0, z0 = PLACED_B["at"]
    local = [(30.0, 30.0), (60.0, 30.0), (90.0, 30.0)]
    write_welds("placed_plates_welds.csv",
                [(f"P{k + 1}", (x0 + c * x - s_ * y, y0 + s_ * x + c * y, z0)) for k, (x, y) in enumerate(local)])
    bracket = (cq.Workplane("XZ").polyline([(0, 0), (40, 0), (40, 1.5), (1.5, 1.5), (1.5, 30), (0, 30)])
               .close().extrude(-25))
    pair = cq.Assembly(name="bracket_pair")
    pair.add(bracket, name="bracket")
    pair.add(bracket, name="bracket_2", loc=cq.Location(cq.Vector(0, 60, 0)))
    floor = cq.Workplane("XY").box(200, 120, 1.2, centered=False).translate((0, 0, -1.2))
    top = cq.Assembly(name="nested_assembly")
    top.add(floor, name="floor")
    top.add(pair, name="left", loc=cq.Location(cq.Vector(20, 10, 0)))
    top.add(pair, name="right", loc=cq.Location(cq.Vector(180, 110, 0), cq.Vector(0, 0, 1), 180))
    top.export(os.path.join(MODELS, "nested_assembly.step"))


def loads_for(name, solid):
    """Points on a solid's walls: the bearing's three radial loads on its outer wall; welds on
    the lofted block's front side; points on the B-spline top."""
    if name == "bearing_sector":
        pts = [(50 * math.cos(math.radians(a)), 50 * math.sin(math.radians(a)), z)
               for a, z in [(27, 7.0), (61, 15.5), (97, 10.5)]]
    elif name == "lofted_block":
        pts = [(-12, -19, 9), (4, -18, 17), (14, -17, 26)]
    elif name == "holed_block":
        # three loads on the bore at different depths and angles
        pts = [(15 * math.cos(math.radians(a)), 15 * math.sin(math.radians(a)), z)
               for a, z in [(20, -11.0), (140, 3.5), (250, 12.0)]]
    elif name == "l_ring":
        # three radial loads on the bore
        pts = [(40 * math.cos(math.radians(a)), 40 * math.sin(math.radians(a)), z)
               for a, z in [(17, 9.0), (46, 23.5), (71, 31.0)]]
    elif name == "holed_bracket":
        # on the bottom, on the big hole's wall and on a flat side
        pts = [(33, -12, -1), (60 + 10 * math.cos(1.0), 10 * math.sin(1.0), 5.0), (30, 26, 7.5)]
    elif name == "t_arc":
        # on the web's sides and on the flange's underside, along the arc
        pts = [(120 - r * math.cos(math.radians(a)), r * math.sin(math.radians(a)), z)
               for r, a, z in [(124, 23, 20), (116, 51, 14), (110, 74, 0)]]
    else:
        pts = [(23, 17, 40), (47, 33, 40), (61, 44, 40)]
    pts = onto_shell(solid, pts)
    return [(f"L{i + 1}", p) for i, p in enumerate(pts)]


def welds_for(name, face):
    if name == "hyperbola_face":
        return [("C1", (10.0, 0.0, 30.0)), ("C2", (10.0, 8.0, 12.0))]
    if name == "semi_annulus":
        polar = [(13.5, 20), (17, 50), (21, 80), (21.4, 110), (25, 140), (28.5, 165)]
        pts = [(r * math.cos(math.radians(a)), r * math.sin(math.radians(a)), 0.0) for r, a in polar]
        return [(f"W{i + 1}", p) for i, p in enumerate(pts)]
    if name == "bspline_panel":
        # a weld line along a flange-like strip at 40 mm pitch, plus two isolated welds
        pts = [(20 + 40 * k, 18.0, 0.0) for k in range(5)] + [(70, 80, 0), (150, 95, 0)]
        pts = [(x, y, 20.0) for x, y, _ in pts]
        return [(f"S{i + 1}", p) for i, p in enumerate(project(face, pts))]
    if name == "trimmed_bspline":
        pts = [(60, 40, 20), (100, 60, 20), (140, 75, 20), (80, 80, 20)]
        return [(f"T{i + 1}", p) for i, p in enumerate(project(face, pts))]
    if name == "six_edges":
        return [(f"H{i + 1}", (15 + 30 * k, 10.0, 0.0)) for i, k in enumerate(range(4))] + [("H5", (60, 45, 0))]
    if name == "quarter_cylinder":
        # the paper's Fig. 7: three radial load points on the wall
        pts = []
        for a, z in [(20, 15), (45, 30), (70, 42)]:
            pts.append((40 * math.cos(math.radians(a)), 40 * math.sin(math.radians(a)), z))
        return [(f"L{i + 1}", p) for i, p in enumerate(pts)]
    if name == "full_cylinder":
        pts = [(25 * math.cos(math.radians(a)), 25 * math.sin(math.radians(a)), z) for a, z in [(30, 20), (150, 40), (260, 60)]]
        return [(f"C{i + 1}", p) for i, p in enumerate(pts)]
    if name == "bent_flange":
        # welds on both faces: a line along the floor and two on the wall
        return [("F1", (30, 20, 0)), ("F2", (60, 20, 0)), ("F3", (90, 40, 0)), ("V1", (0, 30, 20)), ("V2", (0, 15, 30))]
    if name == "hat_channel":
        # a weld line along each flange's middle at 40 mm pitch, the two lines staggered by 20
        left = [(f"L{k + 1}", (20 + 40 * k, -55.0, 0.0)) for k in range(7)]
        right = [(f"R{k + 1}", (40 + 40 * k, 55.0, 0.0)) for k in range(7)]
        return left + right
    if name == "patch_panel":
        # two welds in each patch, projected onto the surface
        pts = [(30, 25), (60, 55), (130, 30), (170, 60), (40, 95), (75, 110), (120, 85), (180, 100)]
        return [(f"P{i + 1}", p) for i, p in enumerate(project(face.Faces()[0], [(x, y, 20.0) for x, y in pts]))]
    if name == "holed_flange":
        # two on the holed floor, one on the holed wall, two on the plain wall
        return [("H1", (20, 15, 0)), ("H2", (80, 45, 0)), ("H3", (0, 12, 30)), ("H4", (100, 20, 10)), ("H5", (100, 40, 30))]
    if name == "twin_hole_flange":
        # two on the floor (one between the holes), one on the holed wall, two on the plain wall
        return [("H1", (20, 15, 0)), ("H2", (50, 50, 0)), ("H3", (0, 12, 30)), ("H4", (100, 20, 10)), ("H5", (100, 40, 30))]
    if name == "t_flange":
        # a line along the floor near the split edge, one on each wall
        return [("T1", (12, 10, 0)), ("T2", (12, 30, 0)), ("T3", (12, 50, 0)), ("T4", (70, 40, 0)),
                ("T5", (0, 12, 20)), ("T6", (0, 40, 25)), ("T7", (100, 30, 15))]
    if name == "stamped_pan":
        return pan_welds(face)
    if name == "pan_flange":
        # the pan's welds, and a line round the flange at 40 mm pitch, 10 mm from its free edge
        _, rim = open_top(drafted_pan())
        line = flange_outline(rim, 15.0)
        flange = [(f"F{i + 1}", p) for i, p in enumerate(onto_shell(face, along(line, 40.0)))]
        return pan_welds(face) + flange
    if name == "rounded_plate":
        # lines 10 mm inside both long edges at 40 mm pitch, a 3 x 2 pattern, one in a corner
        pts = [(-120 + 40 * k, y, 0.0) for k in range(7) for y in (-90, 90)]
        pts += [(x, y, 0.0) for x in (-80, 0, 80) for y in (-35, 35)] + [(130, 80, 0.0)]
        return [(f"R{i + 1}", p) for i, p in enumerate(pts)]
    if name == "hat_end_flanges":
        # a line along each flange at 40 mm pitch, the top's middle, and four on each end flange
        pts = [(20 + 40 * k, y, 0.0) for k in range(6) for y in (-55, 55)]
        pts += [(40 + 40 * k, 0.0, 45.0) for k in range(5)]
        for x in (0.0, 240.0):
            pts += [(x, -60, 10), (x, -35, 50), (x, 35, 50), (x, 60, 10)]
        pts = onto_shell(face, pts)
        return [(f"E{i + 1}", p) for i, p in enumerate(pts)]
    if name in ("domed_can", "dome_quarter"):
        # on the dome at 45 degrees and at the pole itself, and (the whole can) on the wall; the
        # quarter's 3-sided dome is outside the shell plan and does not conform with its wall
        # (a known limit, docs/method.md, "Poles"): its tests mesh the dome alone
        c = 25 * math.cos(math.pi / 4)
        pts = [(c * math.cos(0.7), c * math.sin(0.7), 40 + c), (0.0, 0.0, 65.0)]
        if name == "domed_can":
            pts = [(25 * math.cos(a), 25 * math.sin(a), 20.0) for a in (0.3, 1.2)] + pts
        return [(f"D{i + 1}", p) for i, p in enumerate(onto_shell(face, pts))]
    if name == "cone_sector":
        pts = []
        for a, z in [(20, 10), (60, 25), (100, 40)]:
            r = 40 - 20 * z / 50
            pts.append((r * math.cos(math.radians(a)), r * math.sin(math.radians(a)), z))
        return [(f"K{i + 1}", p) for i, p in enumerate(pts)]
    return []


def revolved_profile(points_arc, angle=360.0):
    """A shell revolved about the z axis from a profile in the xz plane: a line up the
    cylinder wall, then a quarter arc over to the axis (a dome)."""
    from OCP.BRepPrimAPI import BRepPrimAPI_MakeRevol
    from OCP.gp import gp_Ax1, gp_Dir
    (r, h) = points_arc
    wall = cq.Edge.makeLine(cq.Vector(r, 0, 0), cq.Vector(r, 0, h))
    arc = cq.Edge.makeThreePointArc(cq.Vector(r, 0, h),
                                     cq.Vector(r * math.cos(math.pi / 4), 0, h + r * math.sin(math.pi / 4)),
                                     cq.Vector(0, 0, h + r))
    wire = cq.Wire.assembleEdges([wall, arc])
    axis = gp_Ax1(gp_Pnt(0, 0, 0), gp_Dir(0, 0, 1))
    return cq.Shape.cast(BRepPrimAPI_MakeRevol(wire.wrapped, axis, math.radians(angle)).Shape())


def domed_can():
    """A can of radius 25, wall 40 high, closed by a hemisphere: the sphere face is a cap round
    its pole (docs/method.md, "Poles"); OpenCASCADE writes it with a seam to the pole."""
    return revolved_profile((25.0, 40.0))


def dome_quarter():
    """A quarter of the domed can (revolved through 90 degrees): the sphere face's boundary runs
    through the pole, down one meridian and up the other."""
    return revolved_profile((25.0, 40.0), 90.0)


def washer_seat():
    """A flat ring, radii 8 and 20: one circle in each loop, one vertex each (a bolt's seat)."""
    outer = cq.Wire.makeCircle(20.0, cq.Vector(0, 0, 0), cq.Vector(0, 0, 1))
    inner = cq.Wire.makeCircle(8.0, cq.Vector(0, 0, 0), cq.Vector(0, 0, 1))
    return cq.Face.makeFromWires(outer, [inner])


def drop_seams(path):
    """Write the sphere faces of a STEP file as CATIA and NX do: the cap's loop is its circle
    alone, the seam OpenCASCADE runs to the pole and back left out (the loop then winds round
    the sphere's parameters instead of closing)."""
    import re
    text = open(path).read()
    ents = dict(re.findall(r"#(\d+)\s*=\s*(.*?);\s*\n", text, re.S))
    for fid, body in ents.items():
        m = re.match(r"ADVANCED_FACE\('[^']*',\(([^)]*)\),#(\d+)", body)
        if not m or not ents[m.group(2)].startswith("SPHERICAL_SURFACE"):
            continue
        for bound in re.findall(r"#(\d+)", m.group(1)):
            loop = re.search(r"#(\d+)", ents[bound].split(",", 1)[1]).group(1)
            oriented = re.findall(r"#(\d+)", ents[loop].split(",", 1)[1])
            edge = {o: re.findall(r"#(\d+)", ents[o])[-1] for o in oriented}
            keep = [o for o in oriented if list(edge.values()).count(edge[o]) == 1]
            old = ents[loop]
            new = old.split(",", 1)[0] + ",(" + ",".join("#" + o for o in keep) + "))"
            text = re.sub(r"#" + loop + r"\s*=\s*" + re.escape(old) + ";", "#" + loop + "=" + new + ";", text)
    open(path, "w").write(text)


FIXTURES = {
    "hyperbola_face": hyperbola_face,
    "semi_annulus": semi_annulus,
    "bspline_panel": bspline_panel,
    "trimmed_bspline": trimmed_bspline,
    "six_edges": six_edges,
    "three_sided": three_sided,
    "quarter_cylinder": quarter_cylinder,
    "full_cylinder": full_cylinder,
    "cone_sector": cone_sector,
    "plate_with_hole": plate_with_hole,
    "twin_holes": twin_holes,
    "offset_panel": offset_panel,
    "mixed_shell": mixed_shell,
    "two_arcs": two_arcs,
    "bent_flange": bent_flange,
    "hat_channel": hat_channel,
    "patch_panel": patch_panel,
    "holed_flange": holed_flange,
    "twin_hole_flange": twin_hole_flange,
    "t_flange": t_flange,
    "stamped_pan": stamped_pan,
    "pan_flange": pan_flange,
    "rounded_plate": rounded_plate,
    "hat_end_flanges": hat_end_flanges,
    "bearing_sector": bearing_sector,
    "lofted_block": lofted_block,
    "holed_block": holed_block,
    "l_ring": l_ring,
    "holed_bracket": holed_bracket,
    "t_arc": t_arc,
    "bspline_top_block": bspline_top_block,
    "domed_can": domed_can,
    "dome_quarter": dome_quarter,
    "washer_seat": washer_seat,
}

# solids (hex blocks): their volumes in areas.json, their points in NAME_loads.csv
SOLIDS = ("bearing_sector", "lofted_block", "bspline_top_block", "holed_block", "l_ring", "holed_bracket", "t_arc")

# fixtures of several faces (written as shells; their areas record the face count)
SHELLS = ("mixed_shell", "bent_flange", "hat_channel", "patch_panel", "holed_flange", "twin_hole_flange", "t_flange",
          "stamped_pan", "pan_flange", "hat_end_flanges", "domed_can", "dome_quarter")


def degenerate(models):
    """A rectangle whose two top vertices are moved onto the bottom edge: zero area.

    OpenCASCADE will not build such a face, so the STEP text of a valid rectangle is edited:
    truck-stepio builds line edges from their vertex points."""
    face = cq.Face.makeFromWires(cq.Workplane("XY").rect(100, 50, centered=False).wires().val())
    path = os.path.join(models, "degenerate.step")
    cq.exporters.export(face, path)
    text = open(path).read()
    text = text.replace("(100.,50.,0.)", "(100.,0.,0.)").replace("(0.,50.,0.)", "(0.,0.,0.)")
    open(path, "w").write(text)


def main():
    """Write every fixture, or those named on the command line (the others' entries in
    areas.json are kept)."""
    os.makedirs(MODELS, exist_ok=True)
    only = sys.argv[1:]
    areas = {}
    if only:
        with open(os.path.join(MODELS, "areas.json")) as f:
            areas = json.load(f)
    for name, make in FIXTURES.items():
        if only and name not in only:
            continue
        face = make()
        if name in SOLIDS:
            if not face.isValid():
                sys.exit(f"{name}: OpenCASCADE says the solid is not valid")
            cq.exporters.export(face, os.path.join(MODELS, f"{name}.step"))
            write_welds(f"{name}_loads.csv", loads_for(name, face))
            bb = face.BoundingBox()
            areas[name] = {"volume": face.Volume(), "area": face.Area(), "diagonal": bb.DiagonalLength,
                           "faces": len(face.Faces())}
            print(f"{name}: volume {face.Volume():.6f}, {len(face.Faces())} faces")
            continue
        if name in SHELLS:
            if name != "mixed_shell":
                welds = welds_for(name, face)
                write_welds(f"{name}_welds.csv", welds)
            cq.exporters.export(face, os.path.join(MODELS, f"{name}.step"))
            if name != "mixed_shell":
                bb = face.BoundingBox()
                areas[name] = {"area": face.Area(), "diagonal": bb.DiagonalLength,
                               "edges": len(face.Edges()), "faces": len(face.Faces())}
            if name == "domed_can":
                # the same can as other exporters write its cap: the circle alone
                import shutil
                shutil.copy(os.path.join(MODELS, f"{name}.step"), os.path.join(MODELS, "domed_can_no_seam.step"))
                drop_seams(os.path.join(MODELS, "domed_can_no_seam.step"))
                write_welds("domed_can_no_seam_welds.csv", welds)
                areas["domed_can_no_seam"] = areas[name]
            print(f"{name}: {len(face.Faces())} faces")
            continue
        if not face.isValid():
            sys.exit(f"{name}: OpenCASCADE says the face is not valid")
        cq.exporters.export(face, os.path.join(MODELS, f"{name}.step"))
        bb = face.BoundingBox()
        areas[name] = {"area": face.Area(), "diagonal": bb.DiagonalLength, "edges": len(face.Edges())}
        welds = welds_for(name, face)
        if welds:
            write_welds(f"{name}_welds.csv", welds)
        print(f"{name}: area {face.Area():.6f}, {len(face.Edges())} edges, {len(welds)} welds")
    if not only or "assemblies" in only:
        assemblies()
    if not only:
        degenerate(MODELS)
    with open(os.path.join(MODELS, "areas.json"), "w") as f:
        json.dump(areas, f, indent=2, sort_keys=True)
        f.write("\n")


if __name__ == "__main__":
    main()
