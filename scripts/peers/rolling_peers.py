#!/usr/bin/env python3
"""Helpers of scripts/compare-rolling.sh (Python 3 standard library only).

  rolling_peers.py sets STUDY.toml            the study's fixed scene inputs as `--set` arguments
                                              of `uq sim` (its swept inputs are left out)
  rolling_peers.py scene SCENE.toml STUDY.toml OUT.toml   the scene with those inputs applied, for
                                              peers.py (a TOML of the fields peers.py reads)
  rolling_peers.py cell UQ DIR MU_R ETA_R P   uq's row of a study folder at pp.rolling_friction MU_R,
                                              pp.rolling_damping ETA_R and placement P (the P-th
                                              placement seed in run order), as JSON; "null" if the
                                              folder has no finished row there
  rolling_peers.py vars SCENE.toml DT MU_R ETA_R CODE T_LIFT [KEY=VALUE...]   the scene deck's
                                              -var arguments for CODE (lammps: rolling sds,
                                              liggghts: epsd), KEY=VALUE replacing any of them
  rolling_peers.py seed UQ DIR P              the P-th placement seed (in run order) of a study folder
  rolling_peers.py settle UQ DIR SEED         the settle time a study folder's rows record for a seed
  rolling_peers.py result DIR CODE MU_R ETA_R P SEED   the peer run in DIR as JSON: rest status,
                                              simulated times of the stages, angle, particles
                                              left, CPU s
  rolling_peers.py table UQ OUT EPSD_DIR SDS_DIR   OUT/runs.tsv: every finished peer run in
                                              OUT/runs beside uq's row of the same cell and law
                                              (and uq's run with the peers' single friction
                                              coefficient, OUT/runs/uq1mu-*, where there is one)

The rolling constants follow docs/rolling.md: k_r = 2.25 k_n (mu_r r_eff)^2, C_r = 2 eta_r
sqrt(I_r k_r); LAMMPS takes k_roll = k_r / r_eff^2, gamma_roll = C_r / r_eff^2, mu_roll = mu_r
(its rolling spring acts on the rolling displacement r_eff (w x n)); LIGGGHTS's epsd has uq's
definitions and takes mu_r and eta_r as they are. scripts/peers/rolling_contact.py checks both
on one contact.
"""

import glob
import json
import math
import os
import re
import subprocess
import sys
import tomllib

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import peers  # noqa: E402


def fixed_inputs(study):
    with open(study, "rb") as f:
        inputs = tomllib.load(f)["inputs"]
    out = []
    for section, fields in inputs.items():
        for name, value in fields.items():
            if not isinstance(value, dict):
                out.append((section, name, value))
    return out


def scene_with(scene_path, study):
    s = peers.load(scene_path)
    for section, name, value in fixed_inputs(study):
        s[section][name] = value
    return s


def write_toml(s, out):
    lines = []
    for section, fields in s.items():
        if not isinstance(fields, dict):
            continue
        lines.append(f"[{section}]")
        for k, v in fields.items():
            if isinstance(v, dict):
                continue
            lines.append(f"{k} = {json.dumps(v)}")
        lines.append("")
    open(out, "w").write("\n".join(lines))


def rows(uq, folder):
    out = subprocess.run([uq, "status", folder, "--rows"], capture_output=True, text=True, check=True).stdout
    return [json.loads(line) for line in out.splitlines() if line.strip()]


def cell(uq, folder, mu_r, eta_r, placement):
    if not os.path.isdir(folder):
        return None
    runs = sorted(rows(uq, folder), key=lambda r: r["run_id"])
    seeds = []
    for r in runs:
        if r["seed_placement"] not in seeds:
            seeds.append(r["seed_placement"])
    if placement > len(seeds):
        return None
    seed = seeds[placement - 1]
    for r in runs:
        if (r["seed_placement"] == seed and r.get("pp.rolling_friction") == mu_r and r.get("pp.rolling_damping") == eta_r
                and r.get("angle_deg") is not None):
            return r
    return None


def deck_vars(scene_path, dt, mu_r, eta_r, code, t_lift, overrides=()):
    s = peers.load(scene_path)
    v = peers.peer_vars(scene_path, dt)
    r = 0.5 * s["particles"]["diameter"]
    m = s["particles"]["density"] * 4.0 / 3.0 * math.pi * r ** 3
    reff = 0.5 * r
    kn = v["KN_PP"]
    kr = 2.25 * kn * (mu_r * reff) ** 2
    i_r = 1.0 / (2.0 / (0.4 * m * r * r + m * r * r))
    cr = 2.0 * eta_r * math.sqrt(i_r * kr)
    b, rest = s["box"], s["rest"]
    v.update(XEND=b["length"] + (b["lip_thickness"] if b["lip_height"] > 0 else 0.0), KE_REST=rest["ke_per_particle"],
             HOLD=rest["hold"], CHK=0.01, T_FILL_MAX=s["fill"]["time_limit"], T_LIFT=t_lift,
             T_OPEN_MAX=s["discharge"]["time_limit"] - t_lift)
    for o in overrides:
        k, x = o.split("=")
        v[k] = float(x)
    if code == "lammps":
        v.update(KROLL=kr / reff ** 2, GROLL=cr / reff ** 2, MUROLL=mu_r)
    else:
        v.update(MUR=mu_r, ETAR=eta_r)
    return " ".join(f"-var {k} {x!r}" for k, x in v.items())


def seed(uq, folder, placement):
    runs = sorted(rows(uq, folder), key=lambda r: r["run_id"])
    seeds = []
    for r in runs:
        if r["seed_placement"] not in seeds:
            seeds.append(r["seed_placement"])
    return seeds[placement - 1]


def result(folder, code, mu_r, eta_r, placement, seed_):
    log = open(os.path.join(folder, "log")).read()
    settle = re.search(r"(?m)^REST settle ok (\S+)", log)
    rest = re.search(r"(?m)^REST discharge ok (\S+)", log)
    end = re.search(r"(?m)^END (\S+)", log)
    angle = json.load(open(os.path.join(folder, "angle.json")))
    u, s_, e = map(float, open(os.path.join(folder, "time")).read().split()[-3:])
    steps = subprocess.run([sys.executable, os.path.join(HERE, "peers.py"), "loop", os.path.join(folder, "log")],
                           capture_output=True, text=True, check=True).stdout.split()[0]
    t_settle = float(settle.group(1)) if settle else None
    t_end = float(end.group(1)) if end else None
    out = {
        "code": code,
        "law": "sds" if code == "lammps" else "epsd",
        "mu_r": mu_r,
        "eta_r": eta_r,
        "placement": placement,
        "seed_placement": seed_,
        "status": "ok" if (settle and rest) else "not_settled",
        "sim_settle_s": t_settle,
        "sim_discharge_s": (t_end - t_settle) if (t_end is not None and t_settle is not None) else None,
        "angle_deg": angle.get("angle_deg"),
        "angle_fit_deg": angle.get("angle_fit_deg"),
        "n_in_box": angle.get("n_in_box"),
        "particle_steps": float(steps),
        "cpu_s": u + s_,
        "wall_s": e,
    }
    print(json.dumps(out))


def table(uq, out, epsd_dir, sds_dir):
    """runs.tsv: each finished peer run beside uq's row of its cell, and the printed table."""
    cache = {}

    def uq_cell(folder, mu_r, eta_r, p):
        key = (folder, mu_r, eta_r, p)
        if key not in cache:
            cache[key] = cell(uq, folder, mu_r, eta_r, p)
        return cache[key]

    runs = []
    for d in sorted(glob.glob(os.path.join(out, "runs", "*", "result.json"))):
        if os.path.basename(os.path.dirname(d)).startswith("uq1mu-"):
            continue
        runs.append(json.load(open(d)))
    runs.sort(key=lambda r: (r["placement"], r["mu_r"], r["eta_r"], r["code"]))
    cols = ["code", "law", "mu_r", "eta_r", "placement", "status", "angle_deg", "uq_angle_deg", "diff_deg",
            "uq_row", "uq_status", "angle_fit_deg", "uq_angle_fit_deg", "n_in_box", "uq_n_in_box",
            "sim_settle_s", "uq_sim_settle_s", "sim_discharge_s", "uq_sim_discharge_s", "cpu_s", "uq_cpu_s",
            "particle_steps", "uq_epsd_angle_deg", "uq1mu_angle_deg", "uq1mu_status", "uq1mu_cpu_s", "seed_placement"]
    lines = []
    for r in runs:
        # uq's row of the same law: epsd from the epsd sweep; sds from the sds sweep, except at
        # eta_r = 0 where the two laws are one (the epsd sweep's row is the sds law's).
        if r["law"] == "epsd" or r["eta_r"] == 0.0:
            folder = epsd_dir
        else:
            folder = sds_dir
        u = uq_cell(folder, r["mu_r"], r["eta_r"], r["placement"])
        e = uq_cell(epsd_dir, r["mu_r"], r["eta_r"], r["placement"])
        g = lambda row, k: (row or {}).get(k)
        diff = r["angle_deg"] - u["angle_deg"] if (u and r["angle_deg"] is not None) else None
        row = dict(r, uq_angle_deg=g(u, "angle_deg"), diff_deg=diff,
                   uq_row=(f"{os.path.basename(os.path.normpath(folder))} run {u['run_id']}" if u else "-"),
                   uq_status=g(u, "status"), uq_angle_fit_deg=g(u, "angle_fit_deg"), uq_n_in_box=g(u, "n_in_box"),
                   uq_sim_settle_s=g(u, "sim_settle_s"), uq_sim_discharge_s=g(u, "sim_discharge_s"), uq_cpu_s=g(u, "cpu_s"),
                   uq_epsd_angle_deg=g(e, "angle_deg"))
        # uq with the peers' single friction coefficient, the same law and cell (--uq-peer-friction).
        # named as the shell names the folder, from the levels as given ("0", not "0.0")
        one = os.path.join(out, "runs", f"uq1mu-{r['law']}-mu{r['mu_r']:g}-eta{r['eta_r']:g}-p{r['placement']}")
        if os.path.isfile(os.path.join(one, "result.json")):
            o = json.load(open(os.path.join(one, "result.json")))
            cpu = sum(map(float, open(os.path.join(one, "time")).read().split()[-3:-1]))
            row.update(uq1mu_angle_deg=o.get("angle_deg"), uq1mu_status=o.get("status"), uq1mu_cpu_s=cpu)
        lines.append(row)

    def fmt(x):
        if x is None:
            return "-"
        if isinstance(x, float) and x.is_integer() and abs(x) >= 10:
            return str(int(x))
        if isinstance(x, float):
            return f"{x:.4g}" if abs(x) >= 1e4 else f"{x:.2f}" if abs(x) >= 1 or x == 0 else f"{x:.3f}"
        return str(x)

    with open(os.path.join(out, "runs.tsv"), "w") as f:
        f.write("\t".join(cols) + "\n")
        for row in lines:
            f.write("\t".join("-" if row.get(c) is None else str(row.get(c)) for c in cols) + "\n")
    show = ["code", "law", "mu_r", "eta_r", "placement", "status", "angle_deg", "uq_angle_deg", "diff_deg", "uq_row",
            "n_in_box", "uq_n_in_box", "sim_discharge_s", "uq_sim_discharge_s", "cpu_s", "uq_cpu_s", "uq_epsd_angle_deg",
            "uq1mu_angle_deg"]
    table_rows = [[str(row[c]) if c in ("mu_r", "eta_r") else fmt(row.get(c)) for c in show] for row in lines]
    width = [max(len(x) for x in col) for col in zip(show, *table_rows)] if table_rows else [len(c) for c in show]
    for t in [show] + table_rows:
        print("  ".join(x.rjust(w) for x, w in zip(t, width)))
    if not lines:
        print("(no finished peer run yet)")


if __name__ == "__main__":
    cmd = sys.argv[1] if len(sys.argv) > 1 else ""
    if cmd == "sets":
        print(" ".join(f"--set {sec}.{name}={val}" for sec, name, val in fixed_inputs(sys.argv[2])))
    elif cmd == "scene":
        write_toml(scene_with(sys.argv[2], sys.argv[3]), sys.argv[4])
    elif cmd == "cell":
        print(json.dumps(cell(sys.argv[2], sys.argv[3], float(sys.argv[4]), float(sys.argv[5]), int(sys.argv[6]))))
    elif cmd == "vars":
        print(deck_vars(sys.argv[2], sys.argv[3], float(sys.argv[4]), float(sys.argv[5]), sys.argv[6], float(sys.argv[7]), sys.argv[8:]))
    elif cmd == "settle":
        print(repr(next(r["sim_settle_s"] for r in rows(sys.argv[2], sys.argv[3]) if r["seed_placement"] == sys.argv[4])))
    elif cmd == "seed":
        print(seed(sys.argv[2], sys.argv[3], int(sys.argv[4])))
    elif cmd == "result":
        result(sys.argv[2], sys.argv[3], float(sys.argv[4]), float(sys.argv[5]), int(sys.argv[6]), sys.argv[7])
    elif cmd == "table":
        table(sys.argv[2], sys.argv[3], sys.argv[4], sys.argv[5])
    else:
        sys.exit(__doc__)
