#!/usr/bin/env python3
"""Read a Nastran deck with pyNastran (cross-referenced: every element's grids and property,
every property's material must exist) and print what the cross-checks compare, as JSON:
the grids, each CQUAD4 / CTRIA3 with its grids, property and nodal thickness T1..Tn (None
where the PSHELL's holds), and each PSHELL's thickness.

Run with the pyNastran venv:  .venv-nastran/bin/python scripts/nastran_read.py DECK.bdf
"""
import json
import sys

from pyNastran.bdf.bdf import read_bdf


def main():
    model = read_bdf(sys.argv[1], xref=True, debug=None)
    shells = []
    for eid, e in sorted(model.elements.items()):
        if e.type not in ("CQUAD4", "CTRIA3"):
            continue
        ts = [e.T1, e.T2, e.T3] + ([e.T4] if e.type == "CQUAD4" else [])
        shells.append({"id": eid, "type": e.type, "pid": e.Pid(), "nodes": e.node_ids,
                       "t": None if any(t is None or t < 0 for t in ts) else ts})
    out = {
        "grids": {gid: list(map(float, g.get_position())) for gid, g in model.nodes.items()},
        "shells": shells,
        "pshell": {pid: p.t for pid, p in model.properties.items() if p.type == "PSHELL"},
    }
    json.dump(out, sys.stdout)


if __name__ == "__main__":
    main()
