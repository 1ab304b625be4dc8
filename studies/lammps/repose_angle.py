#!/usr/bin/env python3
"""The angle of repose of a LAMMPS dump, measured exactly as uq measures it (src/scene/angle.rs).

Usage: repose_angle.py DUMP STATUS_FILE OUT.json

Reads a LAMMPS custom dump with columns `id x y z radius` (the last snapshot) and the deck's
STATUS_FILE (`key = value` lines: `status`, `floor_end`), keeps the particles whose centre is over
the floor or the lip (x < floor_end, uq's `in_box`), and writes {"angle_deg", "angle_fit_deg",
"n_in_box", "status"} to OUT.json (atomically: a temporary name, then a rename). An angle that
does not exist is null; an empty box has status "no_heap"; a deck status other than ok
(not_settled) is passed on. Python 3 standard library only.
"""

import json
import math
import os
import sys

# uq's FIT_BAND: the toe and the crest are left out of the surface fit.
FIT_BAND = (0.15, 0.85)


def read_dump(path):
    """(x, z, r) of every atom in the last snapshot of a LAMMPS custom dump."""
    with open(path) as f:
        lines = f.read().splitlines()
    start = max(i for i, l in enumerate(lines) if l.startswith("ITEM: ATOMS"))
    cols = lines[start].split()[2:]
    ix, iz, ir = cols.index("x"), cols.index("z"), cols.index("radius")
    discs = []
    for line in lines[start + 1:]:
        if line.startswith("ITEM:"):
            break
        v = line.split()
        if v:
            discs.append((float(v[ix]), float(v[iz]), float(v[ir])))
    return discs


def study_angle(heap):
    """The study's angle: centre of the highest particle to the front-most point on the floor.
    Ties for the highest particle go to the one nearest the back (smallest x)."""
    if not heap:
        return None
    top = heap[0]
    for d in heap[1:]:
        if d[1] > top[1] or (d[1] == top[1] and d[0] < top[0]):
            top = d
    x_toe = max(x + r for x, _, r in heap)
    return math.degrees(math.atan2(top[1], x_toe - top[0]))


def fit_angle(heap):
    """A least-squares line through the free surface, uq's `fit_angle`: columns one mean diameter
    wide, each column's top (x, z + r), the points downstream of the highest column within
    FIT_BAND of its height. None when fewer than three points qualify."""
    if not heap:
        return None
    width = 2.0 * sum(r for _, _, r in heap) / len(heap)
    x0 = min(x for x, _, _ in heap)
    columns = []
    for x, z, r in heap:
        k = int((x - x0) / width)
        if len(columns) <= k:
            columns.extend([None] * (k + 1 - len(columns)))
        top = (x, z + r)
        if columns[k] is None or top[1] > columns[k][1]:
            columns[k] = top
    surface = [c for c in columns if c is not None]
    crest, height = 0, -math.inf
    for i, p in enumerate(surface):
        if p[1] > height:
            crest, height = i, p[1]
    lo, hi = FIT_BAND[0] * height, FIT_BAND[1] * height
    points = [p for p in surface[crest:] if lo <= p[1] <= hi]
    if len(points) < 3:
        return None
    n = len(points)
    mx = sum(p[0] for p in points) / n
    mz = sum(p[1] for p in points) / n
    sxx = sum((p[0] - mx) ** 2 for p in points)
    sxz = sum((p[0] - mx) * (p[1] - mz) for p in points)
    return math.degrees(math.atan(-(sxz / sxx)))


def read_key_values(path):
    out = {}
    with open(path) as f:
        for line in f:
            key, sep, value = line.partition("=")
            if sep:
                out[key.strip()] = value.strip()
    return out


def main(argv):
    if len(argv) != 4:
        sys.stderr.write(__doc__)
        return 2
    dump, status_file, out = argv[1], argv[2], argv[3]
    deck = read_key_values(status_file)
    floor_end = float(deck["floor_end"])
    # The dump's order is LAMMPS's; uq's angle does not depend on order, nor does this one.
    heap = [d for d in read_dump(dump) if d[0] < floor_end]
    status = deck.get("status", "ok")
    result = {
        "angle_deg": study_angle(heap),
        "angle_fit_deg": fit_angle(heap),
        "n_in_box": len(heap),
        "status": status if status != "ok" else ("ok" if heap else "no_heap"),
    }
    tmp = out + ".tmp"
    with open(tmp, "w") as f:
        json.dump(result, f)
    os.replace(tmp, out)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
