#!/usr/bin/env python3
"""One rolling contact with a known answer, in LAMMPS and LIGGGHTS against uq's rolling laws
(scripts/compare-rolling.sh; Python 3 standard library only).

  rolling_contact.py SCENE.toml DT OUTDIR [MU_R:ETA_R ...]

Sphere 1 of the scene's particles is pressed onto sphere 2 (held) with a fixed overlap S, no
gravity, no sliding friction, its centre held, and spun at W0 about a tangent axis: the only
torque on it is the rolling law's. Each peer's per-step history (omega_x, torque_x of sphere 1,
scripts/peers/rolling-contact-{lammps,liggghts}.in) is compared with uq's law two ways:

- closed form: the law's phases solved analytically (spring + dashpot as a damped linear
  oscillator until the limit binds; at the limit the torque is the constant mu_r R_eff F_n; under
  sds the spring leaves the limit again once k_r w < C_r M / I), giving the time of the first stop
  (w = 0), the rotation to it and the energy the contact dissipated by then;
- stepped: uq's law (crates/dem/src/rolling_resistance.rs, `evaluate`, for a fixed normal)
  integrated with the peers' own velocity-Verlet rotation (nve/sphere), step for step: the
  largest torque difference over the run, relative to the limit torque.

LAMMPS runs `rolling sds` against uq sds, LIGGGHTS `rolling_friction epsd` against uq epsd.
Writes OUTDIR/one-contact.tsv and prints the table.
"""

import math
import os
import re
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import peers  # noqa: E402

# Overlap and spin: the spring saturates about a hundred steps after the start (epsd), and under
# sds the dashpot alone (C_r W0 > mu_r R_eff F_n) binds from the first step, so every phase of
# each law is crossed.
S = 1.0e-6   # m
W0 = 20.0    # rad/s
T_RUN = 4.0e-3  # s: past the first stop of every case below


def constants(scene_path, dt, mu_r, eta_r):
    s = peers.load(scene_path)
    r = 0.5 * s["particles"]["diameter"]
    rho = s["particles"]["density"]
    kn = peers.contact(s, "pp")["KN"]
    m = rho * 4.0 / 3.0 * math.pi * r ** 3
    inertia = 0.4 * m * r * r
    reff = 0.5 * r
    # docs/rolling.md: k_r = 2.25 k_n (mu_r r_eff)^2, C_r = 2 eta_r sqrt(I_r k_r),
    # I_r = (1/(I_i + m_i r_i^2) + 1/(I_j + m_j r_j^2))^-1.
    kr = 2.25 * kn * (mu_r * reff) ** 2
    i_r = 1.0 / (2.0 / (inertia + m * r * r))
    cr = 2.0 * eta_r * math.sqrt(i_r * kr)
    limit = mu_r * reff * kn * S
    return dict(r=r, rho=rho, kn=kn, m=m, I=inertia, reff=reff, kr=kr, cr=cr, M=limit, dt=float(dt), mu_r=mu_r, eta_r=eta_r)


# ---- closed form ----

def linear_phase(c, s0, w0):
    """The spring-dashpot phase from spring torque s0 (resisting, >= 0) and spin w0: functions
    (spring torque, spin) of the time since its start. I w' = -(s + C w), s' = k w."""
    k, cr, inertia = c["kr"], c["cr"], c["I"]
    a = cr / (2.0 * inertia)
    wd = math.sqrt(k / inertia - a * a)  # underdamped for every eta_r <= 1 here (zeta = 1.32 eta_r)
    p0 = s0 / k
    b = (w0 + a * p0) / wd

    def phi(t):
        return math.exp(-a * t) * (p0 * math.cos(wd * t) + b * math.sin(wd * t))

    def w(t):
        e = math.exp(-a * t)
        return e * ((-a * p0 + b * wd) * math.cos(wd * t) + (-a * b - p0 * wd) * math.sin(wd * t))

    return (lambda t: k * phi(t)), w, (lambda t: phi(t) - p0), 2.0 * math.pi / wd


def first_root(f, horizon):
    """The first t in (0, horizon] with f(t) >= 0 (f(0) < 0), by scanning and bisection."""
    n = 4000
    lo = 0.0
    for i in range(1, n + 1):
        t = horizon * i / n
        if f(t) >= 0.0:
            hi = t
            for _ in range(200):
                mid = 0.5 * (lo + hi)
                lo, hi = (lo, mid) if f(mid) >= 0.0 else (mid, hi)
            return hi
        lo = t
    return None


def closed_form(c, law):
    """(t_stop, rotation to the stop, energy dissipated by then) of uq's law."""
    k, cr, inertia, lim = c["kr"], c["cr"], c["I"], c["M"]
    spring, w, rot, period = linear_phase(c, 0.0, W0)
    t = theta = 0.0
    if law == "epsd":
        t_a = first_root(lambda x: spring(x) - lim if w(x) > 0 else -1.0, period / 2)
    else:
        t_a = 0.0 if cr * W0 >= lim else first_root(lambda x: spring(x) + cr * w(x) - lim if w(x) > 0 else -1.0, period / 2)
    if t_a is None:  # never binds: a damped oscillation to its first stop
        t_s = first_root(lambda x: -w(x), period)
        return t_s, rot(t_s), 0.5 * inertia * W0 ** 2 - spring(t_s) ** 2 / (2 * k)
    w_a, theta = w(t_a), rot(t_a)
    t = t_a
    # At the limit the torque is lim (epsd: the spring alone; sds: spring plus dashpot).
    # sds leaves the limit once k w < C M / I (the capped spring would unload): w_c.
    w_c = cr * lim / (k * inertia) if law == "sds" else 0.0
    if w_a > w_c:
        dt_b = (w_a - w_c) * inertia / lim
        theta += (w_a * w_a - w_c * w_c) * inertia / (2.0 * lim)
        t += dt_b
    else:
        w_c = w_a
    if w_c <= 0.0:
        return t, theta, 0.5 * inertia * W0 ** 2 - lim ** 2 / (2 * k)
    s_c = lim - cr * w_c
    spring, w, rot, period = linear_phase(c, s_c, w_c)
    t_s = first_root(lambda x: -w(x), period)
    return t + t_s, theta + rot(t_s), 0.5 * inertia * W0 ** 2 - spring(t_s) ** 2 / (2 * k)


# ---- uq's law, stepped ----

def law_step(c, law, spring, w, dt):
    """uq's `evaluate` for a fixed normal and a spin about a tangent axis (scalars: the torque on
    sphere 1 along the spin axis; w_rel = w). Returns (torque, new spring)."""
    kr, cr, lim = c["kr"], c["cr"], c["M"]
    m = spring - w * dt * kr
    if dt > 0 and law == "sds" and cr > 0:
        damping = -cr * w
        total = m + damping
        if abs(total) > lim:
            capped = total * (lim / abs(total))
            return capped, capped - damping
        return total, m
    if dt > 0 and abs(m) > lim:
        m *= lim / abs(m)
        return m, m
    if dt > 0:
        return m - cr * w, m
    return m, m


def stepped(c, law, nsteps, setup_step):
    """The per-step (omega, torque) of uq's law under nve/sphere. Step 0's torque is the run's
    setup evaluation: uq's pure evaluation (spring alone, here 0) as LAMMPS does, or, if
    `setup_step` (LIGGGHTS), the law with a whole step's increment whose spring is then
    discarded (LIGGGHTS evaluates its contact models in the setup but keeps no history from it)."""
    dt, inertia = c["dt"], c["I"]
    w = W0
    tq, _ = law_step(c, law, 0.0, w, dt if setup_step else 0.0)
    spring = 0.0
    out = [(w, tq)]
    for _ in range(nsteps):
        w += 0.5 * dt * tq / inertia
        tq, spring = law_step(c, law, spring, w, dt)
        w += 0.5 * dt * tq / inertia
        out.append((w, tq))
    return out


# ---- the peers ----

def contact_data(path, c):
    d = 2.0 * c["r"]
    with open(path, "w") as f:
        f.write(f"uq one rolling contact\n\n2 atoms\n1 atom types\n\n-0.05 0.05 xlo xhi\n-0.05 0.05 ylo yhi\n-0.05 0.05 zlo zhi\n\n"
                f"Atoms\n\n1 1 {d!r} {c['rho']!r} 0.0 0.0 {d - S!r}\n2 1 {d!r} {c['rho']!r} 0.0 0.0 0.0\n\n"
                f"Velocities\n\n1 0.0 0.0 0.0 {W0!r} 0.0 0.0\n2 0.0 0.0 0.0 0.0 0.0 0.0\n")


def run_peer(code, c, folder, nsteps):
    os.makedirs(folder, exist_ok=True)
    contact_data(os.path.join(folder, "contact.data"), c)
    if code == "lammps":
        # LAMMPS's rolling spring and dashpot act on the rolling displacement R_eff (w x n):
        # k_roll = k_r / R_eff^2, gamma_roll = C_r / R_eff^2, mu_roll = mu_r.
        v = dict(KN=c["kn"], DT=c["dt"], KROLL=c["kr"] / c["reff"] ** 2, GROLL=c["cr"] / c["reff"] ** 2, MUROLL=c["mu_r"], NSTEPS=nsteps)
        cmd = ["lmp"]
    else:
        v = dict(KN=c["kn"], DT=c["dt"], MUR=c["mu_r"], ETAR=c["eta_r"], NSTEPS=nsteps)
        cmd = ["liggghts"]
    args = cmd + ["-in", os.path.join(HERE, f"rolling-contact-{code}.in"), "-log", "log"]
    for k, x in v.items():
        args += ["-var", k, repr(x)]
    with open(os.path.join(folder, "out.txt"), "w") as out:
        subprocess.run(args, cwd=folder, stdout=out, stderr=subprocess.STDOUT, check=True)
    rows = {}
    for m in re.finditer(r"(?m)^\s*(\d+)\s+(\S+)\s+(\S+)\s+(\S+)\s*$", open(os.path.join(folder, "log")).read()):
        try:
            rows[int(m.group(1))] = (float(m.group(3)), float(m.group(4)))
        except ValueError:
            pass
    return [rows[i] for i in range(nsteps + 1)]


def first_stop(hist, dt):
    """Time of the first step with w <= 0 (linearly interpolated) and the rotation to it (trapezoid)."""
    theta = 0.0
    for i in range(1, len(hist)):
        w0, w1 = hist[i - 1][0], hist[i][0]
        if w1 <= 0.0:
            f = w0 / (w0 - w1)
            return (i - 1 + f) * dt, theta + 0.5 * w0 * f * dt
        theta += 0.5 * (w0 + w1) * dt
    return None, theta


def main():
    scene, dt, outdir = sys.argv[1], sys.argv[2], sys.argv[3]
    cases = [tuple(map(float, a.split(":"))) for a in sys.argv[4:]] or [(0.025, 0.3), (0.05, 0.3), (0.05, 0.0)]
    os.makedirs(outdir, exist_ok=True)
    header = ["peer", "law", "mu_r", "eta_r", "limit_Nm", "t_stop_closed_s", "t_stop_peer_s", "t_stop_rel",
              "rot_closed_rad", "rot_peer_rad", "rot_rel", "diss_closed_J", "diss_peer_J", "diss_rel",
              "t_stop_uq_stepped_s", "max_dtorque_over_limit", "torque_over_limit_max"]
    rows = []
    for mu_r, eta_r in cases:
        c = constants(scene, dt, mu_r, eta_r)
        nsteps = round(T_RUN / c["dt"])
        for code, law in (("lammps", "sds"), ("liggghts", "epsd")):
            hist = run_peer(code, c, os.path.join(outdir, f"{code}-mu{mu_r}-eta{eta_r}"), nsteps)
            ref = stepped(c, law, nsteps, setup_step=(code == "liggghts"))
            t_c, rot_c, diss_c = closed_form(c, law)
            t_p, rot_p = first_stop(hist, c["dt"])
            t_u, _ = first_stop(ref, c["dt"])
            i_stop = int(t_p / c["dt"]) + 1
            # Dissipated by the stop: the kinetic energy lost minus what the spring then stores.
            spring_p = abs(hist[i_stop][1])
            diss_p = 0.5 * c["I"] * (W0 ** 2 - hist[i_stop][0] ** 2) - spring_p ** 2 / (2 * c["kr"])
            dtq = max(abs(a[1] - b[1]) for a, b in zip(hist, ref)) / c["M"]
            over = max(abs(a[1]) for a in hist) / c["M"]
            rel = lambda a, b: abs(a - b) / abs(b)
            rows.append([code, law, mu_r, eta_r, f"{c['M']:.6e}", f"{t_c:.7e}", f"{t_p:.7e}", f"{rel(t_p, t_c):.2e}",
                         f"{rot_c:.7e}", f"{rot_p:.7e}", f"{rel(rot_p, rot_c):.2e}", f"{diss_c:.7e}", f"{diss_p:.7e}",
                         f"{rel(diss_p, diss_c):.2e}", f"{t_u:.7e}", f"{dtq:.2e}", f"{over:.3f}"])
    with open(os.path.join(outdir, "one-contact.tsv"), "w") as f:
        f.write("\t".join(header) + "\n")
        for r in rows:
            f.write("\t".join(map(str, r)) + "\n")
    width = [max(len(str(x)) for x in col) for col in zip(header, *rows)]
    for r in [header] + rows:
        print("  ".join(str(x).rjust(w) for x, w in zip(r, width)))


if __name__ == "__main__":
    main()
