#!/usr/bin/env python3
"""weldmap against OpenCASCADE over a directory of real STEP files (issue #30's corpus).

For every *.stp / *.step file in DIR (recursively):
  * OpenCASCADE (cadquery's OCP): does STEPControl_Reader read it, how many faces, how long;
  * weldmap inspect: does it read the file, how many faces it converts, how long;
  * weldmap mesh --fallback tri at the largest face's bounding-box diagonal / 30: how many
    faces are meshed (the report's "ok" faces), how long, and the exit status;
  * each meshed face's element count against 4 x (its bounding-box diagonal / size)^2 (issue
    #34: counts follow the size; the corpus has no welds, so nothing asks for more);
  * an assembly's parts: placed where OpenCASCADE places them when the box round each part's
    vertices equals one of OpenCASCADE's shells' within 1e-6 x the model size, or else every
    part's vertices lie that near the vertices of one of its shells, each shell taken once
    (its ShapeFix adds vertices on closed edges, weldmap a seam's on a band written without
    one: either test may fail alone where the placements agree; a misplaced part fails both).
Every weldmap run has a wall-time limit (--timeout, default 120 s): a run past it is a hang.

Run:  .venv/bin/python scripts/corpus.py DIR [--weldmap target/release/weldmap] [--json out.json]
The figures go into the issue's closing note; the files themselves are not committed.
"""
import argparse
import glob
import json
import os
import re
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from crosscheck import (boxes_of, compare_boxes, inspect_parts, match_parts,  # noqa: E402
                        occ_faces, occ_part_vertices)


def timed(cmd, timeout):
    t0 = time.perf_counter()
    try:
        run = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
        return run, time.perf_counter() - t0
    except subprocess.TimeoutExpired:
        return None, time.perf_counter() - t0


def reason(face):
    """Why a face of the report was not meshed, with its name and numbers taken out (so the
    same cause on two faces reads the same)."""
    text = (face.get("warnings") or [face.get("status", "?")])[0]
    text = re.sub(r"^face \d+ \(STEP #\d+\): ", "", text)
    text = re.sub(r"#\d+", "#N", text)
    return re.sub(r"\d+(\.\d+)?(e-?\d+)?", "N", text)[:140]


def corpus_size(inspect_stdout):
    """The element size a file is meshed at: its largest face's bounding-box diagonal / 30, from
    `weldmap inspect`'s listing (None when it lists no face)."""
    diag = [float(x) for x in re.findall(r"bounding-box diagonal ([0-9.eE+-]+)", inspect_stdout)]
    return max(diag) / 30.0 if diag else None


def face_diagonals(inspect_stdout):
    """Each face's bounding-box diagonal from `weldmap inspect`, by STEP id and by index."""
    out = {}
    for m in re.finditer(r"^face (\d+) \(STEP #(\d+)\):.*bounding-box diagonal ([0-9.eE+-]+)",
                         inspect_stdout, re.M):
        out.setdefault(("step", int(m.group(2))), float(m.group(3)))
        out[("face", int(m.group(1)))] = float(m.group(3))
    return out


COUNT_FACTOR = 4.0


def over_count(elements, diagonals, size):
    """Faces whose element count (quads and triangles, all its blocks) is over COUNT_FACTOR x
    (length / size)^2, the length its bounding-box diagonal and at least 2 sizes (a face gets
    at least one element a side): [(step id or face, elements, bound)]."""
    out = []
    for (_, step, face), n in elements.items():
        d = diagonals.get(("step", step)) if step is not None else diagonals.get(("face", face))
        if d is None:
            continue
        bound = COUNT_FACTOR * max(d / size, 2.0) ** 2
        if n > bound:
            out.append((step if step is not None else face, n, round(bound, 1)))
    return out


def one(path, weldmap, timeout, tmp):
    row = {"file": os.path.basename(path), "mb": os.path.getsize(path) / 1e6}
    t0 = time.perf_counter()
    row["occ_faces"] = occ_faces(path)
    row["occ_s"] = time.perf_counter() - t0
    run, dt = timed([weldmap, "inspect", path], timeout)
    row["inspect_s"] = dt
    if run is None:
        row["read"] = "hang"
        return row
    if run.returncode != 0:
        row["read"] = "refused"
        row["error"] = (run.stderr.strip().splitlines() or [""])[-1][:200]
        row["internal"] = "internal error" in run.stderr
        return row
    head = re.search(r": (\d+) face\(s\)", run.stdout)
    total = int(head.group(1)) if head else 0
    lost = re.findall(r"NOT CONVERTED: (.*)", run.stdout)
    dropped = len(lost)
    row["not_read"] = {}
    for why in lost:
        why = re.sub(r"\d+(\.\d+)?", "N", why)[:140]
        row["not_read"][why] = row["not_read"].get(why, 0) + 1
    row["read"] = "ok"
    row["faces_read"] = total - dropped
    row["sheets"] = run.stdout.count("sheet solid, thickness")
    size = corpus_size(run.stdout)
    diagonals = face_diagonals(run.stdout)
    if "placed shell(s)" in run.stdout:
        occ_vertices = occ_part_vertices(path)
        theirs = boxes_of(occ_vertices)
        ours = inspect_parts(run.stdout)
        if theirs:
            lo = min(min(b[:3]) for b in theirs)
            hi = max(max(b[3:]) for b in theirs)
            tol = 1e-6 * max(hi - lo, 1.0)
            row["placement_diff"] = compare_boxes([b for _, b, _ in ours], theirs)
            # placed: the boxes round each part's vertices equal, or else every part's
            # vertices on the vertices of one of OpenCASCADE's shells (its ShapeFix adds
            # vertices on closed edges, and weldmap a seam's on a band written without one, so
            # either may hold alone where the placements agree; a misplaced part fails both)
            unmatched = []
            if row["placement_diff"] > tol:
                unmatched = match_parts([(n, p) for n, _, p in ours], occ_vertices, tol)
            row["placement_unmatched"] = unmatched[:5]
            row["placement_ok"] = not unmatched
    if size is None or row["faces_read"] == 0:
        row["faces_meshed"] = 0
        return row
    report = os.path.join(tmp, "report.json")
    if os.path.exists(report):
        os.remove(report)
    # --skin all: every face as OpenCASCADE has it (a sheet solid's mid-surface would mesh
    # one skin of it); inspect has said which parts are sheets
    run, dt = timed([weldmap, "mesh", path, "--size", f"{size:.6g}", "--fallback", "tri", "--skin", "all",
                     "--report", report, "-o", os.path.join(tmp, "out.vtu")], timeout)
    row["mesh_s"] = dt
    if run is None:
        row["mesh"] = "hang"
        row["faces_meshed"] = 0
        return row
    row["mesh_exit"] = run.returncode
    row["internal"] = "internal error" in run.stderr
    try:
        rep = json.load(open(report))
        # a face split into blocks has an entry per block: it is meshed when all of them are
        groups = [rep.get("faces", [])]
        if rep.get("parts"):
            groups = [p.get("faces", []) for p in rep["parts"]]
        ok = {}
        reasons = {}
        elements = {}
        for k, faces in enumerate(groups):
            for f in faces:
                key = (k, f.get("step_id"), f.get("face") if f.get("step_id") is None else None)
                ok[key] = ok.get(key, True) and f.get("status") == "ok"
                elements[key] = elements.get(key, 0) + f.get("quads", 0) + f.get("triangles", 0)
                if f.get("status") != "ok":
                    why = reason(f)
                    reasons[why] = reasons.get(why, 0) + 1
        row["faces_meshed"] = sum(ok.values())
        row["reasons"] = reasons
        row["over_count"] = over_count(elements, diagonals, size)
    except (OSError, ValueError):
        row["faces_meshed"] = 0
    return row


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("dir")
    ap.add_argument("--weldmap", default=os.path.join(os.path.dirname(HERE), "target", "release", "weldmap"))
    ap.add_argument("--timeout", type=float, default=120.0)
    ap.add_argument("--json")
    args = ap.parse_args()
    files = sorted(f for e in ("stp", "step", "STP", "STEP")
                   for f in glob.glob(os.path.join(args.dir, "**", f"*.{e}"), recursive=True))
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for f in files:
            r = one(f, args.weldmap, args.timeout, tmp)
            rows.append(r)
            print(f"{r['file']:40s} {r['mb']:6.2f} MB  OCC {r['occ_faces']:5d} faces  "
                  f"weldmap {r.get('read', '?'):7s} {r.get('faces_read', 0):5d} read "
                  f"{r.get('faces_meshed', 0):5d} meshed  inspect {r['inspect_s']:6.2f} s "
                  f"mesh {r.get('mesh_s', 0):6.2f} s"
                  + (f"  placed {'ok' if r['placement_ok'] else 'OFF'}" if "placement_ok" in r else "")
                  + (f"  ({r['error']})" if "error" in r else ""), flush=True)
    occ_files = [r for r in rows if r["occ_faces"] > 0]
    occ_total = sum(r["occ_faces"] for r in occ_files)
    read_files = [r for r in occ_files if r.get("read") == "ok" and r.get("faces_read", 0) > 0]
    faces_read = sum(r.get("faces_read", 0) for r in occ_files)
    faces_meshed = sum(r.get("faces_meshed", 0) for r in occ_files)
    # a file where weldmap reads more faces than OpenCASCADE does not make up for another
    capped = sum(min(r.get("faces_read", 0), r["occ_faces"]) for r in occ_files)
    hangs = sum(1 for r in rows if r.get("read") == "hang" or r.get("mesh") == "hang")
    internal = sum(1 for r in rows if r.get("internal"))
    slow = [r["file"] for r in rows if r["inspect_s"] / max(r["mb"], 0.5) > 2.0]
    placed = [r for r in rows if "placement_ok" in r]
    print(f"\nfiles: {len(rows)}; OpenCASCADE reads faces from {len(occ_files)} ({occ_total} faces)")
    print(f"weldmap reads faces from {len(read_files)} of them ({100 * len(read_files) / max(len(occ_files), 1):.1f} %), "
          f"{faces_read} faces ({100 * faces_read / max(occ_total, 1):.1f} % of OpenCASCADE's); "
          f"counted file by file up to OpenCASCADE's count {capped} ({100 * capped / max(occ_total, 1):.1f} %)")
    print(f"faces meshed with --fallback tri: {faces_meshed} ({100 * faces_meshed / max(faces_read, 1):.1f} % of those read)")
    print(f"hangs (over {args.timeout:.0f} s): {hangs}; internal errors: {internal}; "
          f"inspect over 2 s per MB: {len(slow)} {slow[:8]}")
    print(f"assemblies placed as OpenCASCADE places them: {sum(r['placement_ok'] for r in placed)} of {len(placed)}"
          + (f"; off: {[r['file'] for r in placed if not r['placement_ok']][:8]}" if placed else ""))
    sheets = [r for r in rows if r.get("sheets")]
    print(f"sheet solids recognised: {sum(r['sheets'] for r in sheets)} in {len(sheets)} files {[r['file'] for r in sheets][:8]}")
    over = [(r["file"], *o) for r in rows for o in r.get("over_count", [])]
    print(f"faces over {COUNT_FACTOR:g} x (diagonal / size)^2 elements: {len(over)}"
          + (f"; worst {max(over, key=lambda o: o[2] / o[3])}" if over else ""))
    refused = [r for r in occ_files if r.get("read") != "ok" or r.get("faces_read", 0) == 0]
    for r in refused:
        print(f"  not read: {r['file']} ({r.get('error', 'no face converted')})")
    why = {}
    for r in rows:
        for k, n in r.get("reasons", {}).items():
            why[k] = why.get(k, 0) + n
    lost = {}
    for r in rows:
        for k, n in r.get("not_read", {}).items():
            lost[k] = lost.get(k, 0) + n
    print("faces not read, by reason:")
    for k, n in sorted(lost.items(), key=lambda kv: -kv[1])[:10]:
        print(f"  {n:5d}  {k}")
    print("faces not meshed, by reason:")
    for k, n in sorted(why.items(), key=lambda kv: -kv[1])[:15]:
        print(f"  {n:5d}  {k}")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(rows, f, indent=1)


if __name__ == "__main__":
    main()
