#!/usr/bin/env python3
"""The Python package's overhead against the command line, side by side in one run.

Each round meshes the same face with its welds and writes the same GLB, once with
`weldmap mesh` (a process: read, mesh, write) and once in a fresh Python process with
`weldmap.mesh(...).write(...)` (timed from before the call to after the write, and as the
whole process with its imports). Rounds alternate the two; the medians and their ratio are
printed. The face is models/bspline_panel.step with counts for about a million nodes.

    cargo build --release && pip install ./python
    python scripts/bench_python.py --weldmap target/release/weldmap --rounds 5
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

PY = """
import json, sys, time
t0 = time.perf_counter()
import weldmap
t1 = time.perf_counter()
m = weldmap.mesh(sys.argv[1], sys.argv[2], counts=(int(sys.argv[4]), int(sys.argv[4])))
m.write(sys.argv[3])
t2 = time.perf_counter()
print(json.dumps({"import": t1 - t0, "mesh_write": t2 - t1, "nodes": len(m.points)}))
"""


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--weldmap", default=str(ROOT / "target" / "release" / "weldmap"))
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--counts", type=int, default=1000, help="elements along each pair of sides")
    a = ap.parse_args()
    step, welds = ROOT / "models" / "bspline_panel.step", ROOT / "models" / "bspline_panel_welds.csv"
    cli, py_call, py_total, nodes = [], [], [], None
    with tempfile.TemporaryDirectory() as tmp:
        out_cli, out_py = Path(tmp) / "cli.glb", Path(tmp) / "py.glb"
        for _ in range(a.rounds):
            t = time.perf_counter()
            r = subprocess.run(
                [a.weldmap, "mesh", step, "--welds", welds, "--counts", f"{a.counts},{a.counts}", "-o", out_cli],
                capture_output=True,
                text=True,
            )
            cli.append(time.perf_counter() - t)
            if r.returncode != 0:
                print(r.stderr, file=sys.stderr)
                return 1
            t = time.perf_counter()
            r = subprocess.run(
                [sys.executable, "-c", PY, step, welds, out_py, str(a.counts)], capture_output=True, text=True
            )
            py_total.append(time.perf_counter() - t)
            if r.returncode != 0:
                print(r.stderr, file=sys.stderr)
                return 1
            got = json.loads(r.stdout.strip().splitlines()[-1])
            py_call.append(got["mesh_write"])
            nodes = got["nodes"]
        same = out_cli.read_bytes() == out_py.read_bytes()
    med = statistics.median
    print(f"{nodes} nodes, {a.rounds} rounds, GLB files identical: {same}")
    print(f"weldmap mesh (process):           median {med(cli):.3f} s  (min {min(cli):.3f})")
    print(f"weldmap.mesh + write (in Python): median {med(py_call):.3f} s  (min {min(py_call):.3f})")
    print(f"python process with imports:      median {med(py_total):.3f} s  (min {min(py_total):.3f})")
    print(f"overhead of the call: {100 * (med(py_call) / med(cli) - 1):+.1f} % of the CLI's median")
    print(f"overhead of the process: {100 * (med(py_total) / med(cli) - 1):+.1f} %")
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
