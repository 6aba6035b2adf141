#!/usr/bin/env python3
"""weldmap against gmsh, side by side in one run: the same STEP face, the same node counts.

gmsh 4.15 (the pip wheel, through its Python API in a child process) meshes the face as a
transfinite, recombined surface and writes .msh, ASCII and binary (Mesh.Binary = 1); weldmap
meshes it with --counts and writes .msh (ASCII) and, separately, .glb. Each configuration runs
--reps times, alternating tools; the script prints medians of wall time and peak memory (max
RSS of the child, by GNU time) and their ratios, weldmap's cost per node (time and memory) and
its distance from the floor: the surface evaluation of every node with its normal on all
cores (examples/eval_floor.rs) plus writing the GLB's bytes (a plain write of that many bytes
to the same directory). gmsh's own import / mesh / write times are printed too (they exclude
Python's start-up).

With --many N it also writes a STEP of N copies of the B-spline panel (cadquery) and times
gmsh's import of it against weldmap meshing all of it (size 20) to GLB, `weldmap batch` on it
with --jobs 1 and 2 (faces per second), and, when the example is built
(cargo build --release --example step_convert), STEP conversion by truck-stepio's
to_compressed_shell against weldmap's reader.

Usage: cargo build --release --examples
       python scripts/bench_vs_gmsh.py [--weldmap target/release/weldmap]
                                       [--step models/bspline_panel.step] [--n 100,316,1000,2000]
                                       [--reps 3] [--many 1000] [--dir /dev/shm]
(--n 4000 meshes 16M nodes: about 4 GB for gmsh; weldmap's GLB of one face about 0.1 GB, its msh 1.8.)
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

GMSH_CHILD = r"""
import sys, time, json
t0 = time.perf_counter()
import gmsh
step, n, out, binary = sys.argv[1], int(sys.argv[2]), sys.argv[3], int(sys.argv[4])
gmsh.initialize()
gmsh.option.setNumber("General.Terminal", 0)
t1 = time.perf_counter()
gmsh.model.occ.importShapes(step)
gmsh.model.occ.synchronize()
t2 = time.perf_counter()
for _, c in gmsh.model.getEntities(1):
    gmsh.model.mesh.setTransfiniteCurve(c, n + 1)
for _, s in gmsh.model.getEntities(2):
    gmsh.model.mesh.setTransfiniteSurface(s)
    gmsh.model.mesh.setRecombine(2, s)
gmsh.model.mesh.generate(2)
t3 = time.perf_counter()
gmsh.option.setNumber("Mesh.MshFileVersion", 4.1)
gmsh.option.setNumber("Mesh.Binary", binary)
gmsh.write(out)
t4 = time.perf_counter()
nodes = len(gmsh.model.mesh.getNodes()[0])
gmsh.finalize()
print(json.dumps({"import": t2 - t1, "mesh": t3 - t2, "write": t4 - t3, "nodes": nodes}))
"""


GMSH_IMPORT = r"""
import sys, time, json
import gmsh
gmsh.initialize()
gmsh.option.setNumber("General.Terminal", 0)
t = time.perf_counter()
gmsh.model.occ.importShapes(sys.argv[1])
gmsh.model.occ.synchronize()
print(json.dumps({"import": time.perf_counter() - t, "faces": len(gmsh.model.getEntities(2))}))
"""


def many_panels(n, path):
    """A STEP file of n copies of the fixture panel on a grid (cadquery / OpenCASCADE)."""
    sys.path.insert(0, os.path.join(ROOT, "scripts"))
    import cadquery as cq
    from make_models import bspline_panel

    base = bspline_panel()
    faces = [base.translate((210.0 * (k % 40), 130.0 * (k // 40), 0.0)) for k in range(n)]
    cq.exporters.export(cq.Compound.makeCompound(faces), path)


GNU_TIME = "/usr/bin/time"


def run(cmd):
    """Wall seconds, peak RSS in MB and stdout of a child process.

    Peak RSS comes from GNU time when present: a child forked from this (large) Python process
    would otherwise count the parent's pages in its ru_maxrss until it execs."""
    use_time = os.path.exists(GNU_TIME)
    full = [GNU_TIME, "-f", "WELDMAP_MAXRSS_KB=%M", *cmd] if use_time else cmd
    t = time.perf_counter()
    p = subprocess.Popen(full, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    # read both pipes to the end before reaping: a child with much to say would fill a pipe
    # and wait on it for ever
    out, err = p.communicate()
    wall = time.perf_counter() - t
    if p.returncode != 0:
        sys.exit(f"failed: {' '.join(cmd)}\n{err}")
    rss = float("nan")
    for line in err.splitlines():
        if line.startswith("WELDMAP_MAXRSS_KB="):
            rss = int(line.split("=", 1)[1]) / 1024.0
    return wall, rss, out


def disk_floor(path, nbytes, reps):
    """Median seconds to write `nbytes` to `path` in 1 MiB blocks (the page cache, as weldmap
    writes: no fsync)."""
    block = b"\0" * (1 << 20)
    times = []
    for _ in range(reps):
        t = time.perf_counter()
        with open(path, "wb") as f:
            left = nbytes
            while left > 0:
                f.write(block[: min(left, len(block))])
                left -= len(block)
        times.append(time.perf_counter() - t)
        os.remove(path)
    return statistics.median(times)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--weldmap", default=os.path.join(ROOT, "target", "release", "weldmap"))
    ap.add_argument("--step", default=os.path.join(ROOT, "models", "bspline_panel.step"))
    ap.add_argument("--n", default="100,316,1000,2000", help="elements per side, comma separated")
    ap.add_argument("--reps", type=int, default=3)
    ap.add_argument("--many", type=int, default=0, help="also time an N-face file (gmsh import vs weldmap mesh)")
    ap.add_argument("--dir", default=None,
                    help="where both tools write (default: the system's temporary directory); "
                         "/dev/shm takes the disk's own noise out of both")
    args = ap.parse_args()
    print(f"machine: {os.cpu_count()} cores; gmsh via {sys.executable}; weldmap {args.weldmap}; "
          f"outputs in {args.dir or tempfile.gettempdir()}")
    floor_bin = os.path.join(os.path.dirname(args.weldmap), "examples", "eval_floor")
    rows = []
    with tempfile.TemporaryDirectory(dir=args.dir) as tmp:
        for n in [int(x) for x in args.n.split(",")]:
            res = {"gmsh_msh": [], "gmsh_bin": [], "weldmap_msh": [], "weldmap_glb": []}
            inner = {"gmsh_msh": [], "gmsh_bin": []}
            big = ["--max-nodes", str(2 * (n + 1) ** 2)]
            for _ in range(args.reps):
                for key, binary in (("gmsh_msh", 0), ("gmsh_bin", 1)):
                    w, m, out = run([sys.executable, "-c", GMSH_CHILD, args.step, str(n),
                                     os.path.join(tmp, "g.msh"), str(binary)])
                    res[key].append((w, m))
                    inner[key].append(json.loads(out.strip().splitlines()[-1]))
                w, m, _ = run([args.weldmap, "mesh", args.step, "--counts", f"{n},{n}", *big,
                               "-o", os.path.join(tmp, "w.msh")])
                res["weldmap_msh"].append((w, m))
                w, m, _ = run([args.weldmap, "mesh", args.step, "--counts", f"{n},{n}", *big,
                               "-o", os.path.join(tmp, "w.glb")])
                res["weldmap_glb"].append((w, m))
            glb_bytes = os.path.getsize(os.path.join(tmp, "w.glb"))
            med = {k: (statistics.median(x[0] for x in v), statistics.median(x[1] for x in v)) for k, v in res.items()}
            gi = {key: {k: statistics.median(x[k] for x in v) for k in ("import", "mesh", "write")}
                  for key, v in inner.items()}
            nodes = inner["gmsh_msh"][0]["nodes"]
            floor = None
            if os.path.exists(floor_bin):
                ev = json.loads(subprocess.run([floor_bin, args.step, str(n), str(args.reps)],
                                               capture_output=True, text=True, check=True).stdout)
                floor = (ev["seconds"], disk_floor(os.path.join(tmp, "floor.bin"), glb_bytes, args.reps))
            rows.append((n, nodes, med, gi, glb_bytes, floor))
    print()
    print(f"{'nodes':>9} {'gmsh ->msh ASCII':>17} {'gmsh ->msh binary':>18} {'weldmap ->msh':>15} {'weldmap ->glb':>15}"
          f" {'glb vs gmsh bin':>16} {'msh vs gmsh ASCII':>18} {'memory glb/gmsh bin':>20}")
    for n, nodes, med, gi, glb_bytes, floor in rows:
        ga, gb, wm, wg = med["gmsh_msh"], med["gmsh_bin"], med["weldmap_msh"], med["weldmap_glb"]
        print(f"{nodes:>9} {ga[0]:>8.3f}s {ga[1]:>5.0f}MB {gb[0]:>9.3f}s {gb[1]:>5.0f}MB {wm[0]:>7.3f}s {wm[1]:>5.0f}MB "
              f"{wg[0]:>7.3f}s {wg[1]:>5.0f}MB {gb[0] / wg[0]:>15.1f}x {ga[0] / wm[0]:>17.1f}x {wg[1] / gb[1]:>19.2f}")
    print()
    print(f"{'nodes':>9} {'glb µs/node':>12} {'glb bytes RSS/node':>19} {'eval floor':>11} {'disk floor':>11} {'glb / floor':>12}"
          f"   gmsh inside (import / mesh / write, ASCII | binary)")
    for n, nodes, med, gi, glb_bytes, floor in rows:
        wg = med["weldmap_glb"]
        a, b = gi["gmsh_msh"], gi["gmsh_bin"]
        fl = (f"{floor[0]:>10.3f}s {floor[1]:>10.3f}s {wg[0] / (floor[0] + floor[1]):>11.1f}x" if floor
              else f"{'(build':>11} {'examples)':>11} {'':>12}")
        print(f"{nodes:>9} {1e6 * wg[0] / nodes:>12.3f} {wg[1] * 1e6 / nodes:>19.0f} {fl}   "
              f"{a['import']:.3f} / {a['mesh']:.3f} / {a['write']:.3f} | {b['import']:.3f} / {b['mesh']:.3f} / {b['write']:.3f}")
    if args.many:
        with tempfile.TemporaryDirectory(dir=args.dir) as tmp:
            step = os.path.join(tmp, f"panels_{args.many}.step")
            many_panels(args.many, step)
            mb = os.path.getsize(step) / 1e6
            gw, gm, out = run([sys.executable, "-c", GMSH_IMPORT, step])
            gi = json.loads(out.strip().splitlines()[-1])
            ww, wm, _ = run([args.weldmap, "mesh", step, "--size", "20", "-o", os.path.join(tmp, "m.glb")])
            print()
            print(f"{args.many} faces ({mb:.1f} MB STEP): gmsh import alone {gi['import']:.2f}s ({gw:.2f}s wall, {gm:.0f} MB); "
                  f"weldmap STEP -> GLB of every face {ww:.2f}s ({wm:.0f} MB): {gi['import'] / ww:.1f}x")
            # the batch command on the same file, 1 and 2 jobs: faces per second (medians)
            for jobs in (1, 2):
                walls = []
                for _ in range(args.reps):
                    out_dir = os.path.join(tmp, f"batch_{jobs}")
                    w, _, _ = run([args.weldmap, "batch", step, "-o", out_dir, "--size", "20",
                                   "--format", "glb", "--jobs", str(jobs)])
                    walls.append(w)
                med = sorted(walls)[len(walls) // 2]
                print(f"weldmap batch --jobs {jobs}: {med:.2f}s median of {len(walls)}, "
                      f"{args.many / med:.0f} faces/s")
            # STEP conversion: truck-stepio's to_compressed_shell against weldmap's reader
            example = os.path.join(ROOT, "target", "release", "examples", "step_convert")
            if os.path.exists(example):
                conv = subprocess.run([example, step, str(args.reps)], capture_output=True, text=True)
                print(conv.stdout.strip() or conv.stderr.strip())
            else:
                print("(cargo build --release --example step_convert to time STEP conversion too)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
