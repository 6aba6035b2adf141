#!/usr/bin/env python3
"""weldmap against gmsh on real CAD files, side by side in one run.

For each STEP file of a directory (the CAx-IF and regression files of OpenCASCADE's history,
see the README's "Tests and checks"), at the size scripts/corpus.py uses (the largest face's
bounding-box diagonal / 30):
- weldmap: `weldmap mesh FILE --size S --fallback tri -o out.obj`, the process's wall time;
- gmsh 4.15 (pip wheel, a child process): OCC import, then a quad-dominant surface mesh at
  the same size (Mesh.Algorithm 8, RecombineAll), timed from before the import to after the
  mesh (no file written; Python's start-up excluded).
The two alternate file by file. Printed: both totals and their ratio over the files both
meshed, the files where weldmap is slower than gmsh, the slowest of each, and faces per second
(OpenCASCADE's face count over each tool's time). A run past --timeout counts as that time.

    cargo build --release
    python scripts/bench_corpus_gmsh.py /tmp/corpus --weldmap target/release/weldmap --json out.json
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "scripts"))
from corpus import corpus_size, timed  # noqa: E402

GMSH_CHILD = r"""
import json, sys, time
import gmsh
path, size = sys.argv[1], float(sys.argv[2])
gmsh.initialize()
gmsh.option.setNumber("General.Terminal", 0)
t0 = time.perf_counter()
gmsh.model.occ.importShapes(path)
gmsh.model.occ.synchronize()
t1 = time.perf_counter()
gmsh.option.setNumber("Mesh.MeshSizeMin", size)
gmsh.option.setNumber("Mesh.MeshSizeMax", size)
gmsh.option.setNumber("Mesh.Algorithm", 8)
gmsh.option.setNumber("Mesh.RecombineAll", 1)
faces = len(gmsh.model.getEntities(2))
gmsh.model.mesh.generate(2)
t2 = time.perf_counter()
print(json.dumps({"import": t1 - t0, "mesh": t2 - t1, "faces": faces}))
gmsh.finalize()
"""


def size_of(weldmap: str, path: Path, timeout: float):
    """corpus.py's size for a file (None when weldmap reads no face of it)."""
    run, _ = timed([weldmap, "inspect", str(path)], timeout)
    return corpus_size(run.stdout) if run is not None else None


def run_weldmap(weldmap: str, path: Path, size: float, out: Path, timeout: float):
    cmd = [weldmap, "mesh", str(path), "--size", f"{size:.6g}", "--fallback", "tri", "-o", str(out)]
    run, dt = timed(cmd, timeout)
    return dt, run is not None and run.returncode in (0, 3)


def run_gmsh(path: Path, size: float, timeout: float):
    run, dt = timed([sys.executable, "-c", GMSH_CHILD, str(path), f"{size:.6g}"], timeout)
    if run is None or run.returncode != 0 or not run.stdout.strip():
        return dt, False, None
    got = json.loads(run.stdout.strip().splitlines()[-1])
    return got["import"] + got["mesh"], True, got["faces"]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("dir")
    ap.add_argument("--weldmap", default=str(ROOT / "target" / "release" / "weldmap"))
    ap.add_argument("--timeout", type=float, default=60.0)
    ap.add_argument("--json")
    a = ap.parse_args()
    files = sorted(p for p in Path(a.dir).iterdir() if p.suffix.lower() in (".stp", ".step"))
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "out.obj"
        for path in files:
            size = size_of(a.weldmap, path, a.timeout)
            if size is None:
                continue
            w_s, w_ok = run_weldmap(a.weldmap, path, size, out, a.timeout)
            g_s, g_ok, faces = run_gmsh(path, size, a.timeout)
            rows.append({"file": path.name, "size": size, "weldmap_s": w_s, "weldmap_ok": w_ok,
                         "gmsh_s": g_s, "gmsh_ok": g_ok, "faces": faces})
            print(f"{path.name:<45} size {size:<10.4g} weldmap {w_s:7.2f} s{'' if w_ok else ' (failed)':9}"
                  f" gmsh {g_s:7.2f} s{'' if g_ok else ' (failed)'}", flush=True)
    both = [r for r in rows if r["weldmap_ok"] and r["gmsh_ok"]]
    w = sum(r["weldmap_s"] for r in both)
    g = sum(r["gmsh_s"] for r in both)
    faces = sum(r["faces"] or 0 for r in both)
    slower = [r["file"] for r in both if r["weldmap_s"] > r["gmsh_s"]]
    print(f"\n{len(rows)} files weldmap reads; both meshed {len(both)}")
    print(f"weldmap total {w:.1f} s, gmsh total {g:.1f} s (import + mesh): ratio {w / g:.3f}" if g else "no file")
    print(f"faces per second: weldmap {faces / w:.0f}, gmsh {faces / g:.0f}" if w and g else "")
    print(f"weldmap slower than gmsh on {len(slower)} file(s): {slower[:10]}")
    for tool in ("weldmap", "gmsh"):
        worst = max(both, key=lambda r: r[f"{tool}_s"], default=None)
        if worst:
            print(f"slowest for {tool}: {worst['file']} {worst[f'{tool}_s']:.2f} s")
    print(f"weldmap failed on {sum(1 for r in rows if not r['weldmap_ok'])}, gmsh on {sum(1 for r in rows if not r['gmsh_ok'])}")
    if a.json:
        Path(a.json).write_text(json.dumps(rows, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
