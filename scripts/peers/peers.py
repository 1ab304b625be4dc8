#!/usr/bin/env python3
"""Helpers of scripts/compare-peers.sh (Python 3 standard library only).

  peers.py vars SCENE.toml DT         the peers' -var arguments for a scene and uq's dt
  peers.py collision SCENE.toml DT    the same for the two-sphere collision decks (pp contact)
  peers.py placement PARTICLES.vtp OUT.data RHO TYPES [ZHI]  uq's initial placement (its t = 0 snapshot)
                                      as a LAMMPS/LIGGGHTS data file (atom_style sphere / granular);
                                      ZHI the domain's top (default 0.62 m: LIGGGHTS loses a mesh,
                                      the lifted gate, that leaves it)
  peers.py meshes SCENE.toml DIR      the walls as ASCII STL files for LIGGGHTS (floor, back,
                                      front, rear, gate: rectangles as uq's; lip: a closed box)
  peers.py loop LOG                   "particle_steps loop_seconds" from a LAMMPS-style log (thermo: step time atoms)

The contact constants are derived here a second time, independently of uq's code, from the
formulas of docs/physics.md: K_n = pi rbar^2 E / L, K_t = r_K K_n, the damping ratio from the
restitution by the Schwager & Poeschel relation (inverted by bisection), gamma_n = C_n / m* =
2 zeta w0, mu = tan(static friction angle). The collision check of compare-peers.sh shows that
the peers then reproduce uq's restitution.
"""

import math
import re
import sys
import tomllib


def restitution(z):
    if z < 1.0:
        s = math.sqrt(1.0 - z * z)
        return math.exp(-z / s * (math.pi - math.atan2(2.0 * z * s, 1.0 - 2.0 * z * z)))
    if z == 1.0:
        return math.exp(-2.0)
    w = math.sqrt(z * z - 1.0)
    return math.exp(-z / w * math.log((z + w) / (z - w)))


def damping_ratio(e):
    lo, hi = 0.0, 100.0  # e(zeta) falls monotonically
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if restitution(mid) > e else (lo, mid)
    return 0.5 * (lo + hi)


def contact(scene, kind):
    p, st = scene["particles"], scene["stiffness"]
    r = 0.5 * p["diameter"]
    m = p["density"] * 4.0 / 3.0 * math.pi * r ** 3
    given = st["kn_" + kind]
    if kind == "pp":
        kn, mstar = (given or math.pi * r * r * st["youngs_modulus"] / (2.0 * r)), 0.5 * m
    else:
        kn, mstar = (given or math.pi * r * r * st["youngs_modulus"] / r), m
    c = scene[kind]
    z = damping_ratio(c["restitution"])
    w0 = math.sqrt(kn / mstar)
    return {"KN": kn, "KT": st["tangential_ratio"] * kn, "GN": 2.0 * z * w0, "MU": math.tan(math.radians(c["static_friction_deg"]))}


def peer_vars(path, dt):
    s = load(path)
    v = {"DT": float(dt), "R": 0.5 * s["particles"]["diameter"], "RHO": s["particles"]["density"]}
    for kind in ("pp", "pw"):
        for k, x in contact(s, kind).items():
            v[f"{k}_{kind.upper()}"] = x
    b = s["box"]
    v.update(L=b["length"], W=b["width"], H=b["wall_height"], LIPH=b["lip_height"], LIPT=b["lip_thickness"], GATE_V=s["gate"]["speed"])
    return v


def load(path):
    with open(path, "rb") as f:
        return tomllib.load(f)


def placement(vtp, out, rho, types, zhi=0.62):
    text = open(vtp).read()

    def array(name):
        m = re.search(r'Name="%s"[^>]*>\s*(.*?)</DataArray>' % name, text, re.S)
        return [float(x) for x in m.group(1).split()]

    radius, pts = array("radius"), array("Points")
    n = len(radius)
    lines = ["uq initial placement", "", f"{n} atoms", f"{types} atom types", "",
             # Below z = -2 r a particle leaves the domain: the decks drop it (lost ignore).
             "-0.01 0.40 xlo xhi", "-0.005 0.03 ylo yhi", f"{-4 * radius[0]:.17g} {zhi!r} zlo zhi", "", "Atoms # sphere", ""]
    for i in range(n):
        x, y, z = pts[3 * i: 3 * i + 3]
        lines.append(f"{i + 1} 1 {2 * radius[i]:.17g} {rho:.17g} {x:.17g} {y:.17g} {z:.17g}")
    open(out, "w").write("\n".join(lines) + "\n")


def rect(c, a, b):
    """Two triangles of the rectangle corner c, edges a and b."""
    p = [c, [c[k] + a[k] for k in range(3)], [c[k] + a[k] + b[k] for k in range(3)], [c[k] + b[k] for k in range(3)]]
    return [(p[0], p[1], p[2]), (p[0], p[2], p[3])]


def write_stl(path, tris):
    out = ["solid wall"]
    for t in tris:
        out += ["facet normal 0 0 0", "outer loop"] + ["vertex %.17g %.17g %.17g" % tuple(v) for v in t] + ["endloop", "endfacet"]
    open(path, "w").write("\n".join(out + ["endsolid wall"]) + "\n")


def meshes(path, folder):
    b = load(path)["box"]
    L, W, H, lh, lt = b["length"], b["width"], b["wall_height"], b["lip_height"], b["lip_thickness"]
    walls = {
        "floor": rect([0, 0, 0], [L + lt, 0, 0], [0, W, 0]),
        "back": rect([0, 0, 0], [0, W, 0], [0, 0, H]),
        "front": rect([0, 0, 0], [L, 0, 0], [0, 0, H]),
        "rear": rect([0, W, 0], [L, 0, 0], [0, 0, H]),
        "gate": rect([L, 0, 0], [0, W, 0], [0, 0, H]),
    }
    # The lip: the cuboid x in [L, L + lt], z in [0, lh] (its six faces).
    x, y, z = [lt, 0, 0], [0, W, 0], [0, 0, lh]
    o, ox, oy, oz = [L, 0, 0], [L + lt, 0, 0], [L, W, 0], [L, 0, lh]
    walls["lip"] = rect(o, y, z) + rect(ox, y, z) + rect(o, x, z) + rect(oy, x, z) + rect(o, x, y) + rect(oz, x, y)
    for name, tris in walls.items():
        write_stl(f"{folder}/{name}.stl", tris)


def loop(log):
    """Particle-steps from the thermo lines (`step time atoms`, every 10 000 steps: the atom count
    falls as particles leave), by the trapezoid rule; seconds from the `Loop time` lines."""
    text = open(log).read()
    secs = sum(float(m.group(1)) for m in re.finditer(r"Loop time of ([0-9.eE+-]+) on", text))
    # within a line only ([ \t], not \s): a pattern free to cross newlines swallows a whole
    # thermo block as the further columns of its first line
    line = r"(?m)^[ \t]*(\d+)[ \t]+[0-9.eE+-]+[ \t]+(\d+)(?:[ \t]+[0-9.eE+-]+)*[ \t]*$"
    points = sorted({int(m.group(1)): int(m.group(2)) for m in re.finditer(line, text)}.items())
    steps = sum((s1 - s0) * 0.5 * (a0 + a1) for (s0, a0), (s1, a1) in zip(points, points[1:]))
    print(f"{steps:.0f} {secs:.6g}")


if __name__ == "__main__":
    cmd = sys.argv[1]
    if cmd == "vars":
        print(" ".join(f"-var {k} {v!r}" for k, v in peer_vars(sys.argv[2], sys.argv[3]).items()))
    elif cmd == "collision":
        v = peer_vars(sys.argv[2], sys.argv[3])
        c = {k: v[k + "_PP"] for k in ("KN", "KT", "GN", "MU")} | {k: v[k] for k in ("DT", "R", "RHO")}
        print(" ".join(f"-var {k} {x!r}" for k, x in c.items()))
    elif cmd == "placement":
        placement(sys.argv[2], sys.argv[3], float(sys.argv[4]), int(sys.argv[5]), *map(float, sys.argv[6:7]))
    elif cmd == "meshes":
        meshes(sys.argv[2], sys.argv[3])
    elif cmd == "loop":
        loop(sys.argv[2])
    else:
        sys.exit(f"unknown command {cmd}")
