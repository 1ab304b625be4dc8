#!/usr/bin/env python3
"""The figures of one scripts/compare-peers.sh invocation as JSON, round by round and over the
rounds (min, max, median), for docs/performance.md's checked tables.

  bench_summary.py UQ OUT COMMAND [DIR...]

OUT is compare-peers.sh's --out folder (its runs.tsv and round*/ folders), COMMAND the command
line that made it (recorded), DIR the study folders whose time to the answer is costed
(study_time.py's rules: uq's side from each run's stage particle-steps at the round's uq rates,
or, for a study whose runs slept, from its rows' cpu_s; a peer's side from the study's run count
times the CPU seconds of its round's run). Written to stdout.
"""
import datetime
import glob
import json
import os
import statistics
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from study_time import rows, stage_steps  # noqa: E402


def cpu_of(d):
    user, system, wall = map(float, open(f"{d}/time").read().split()[-3:])
    return user + system, wall


def uq_rates(round_dir):
    """uq's (settle, discharge, whole) particle-steps per CPU second over a round's two runs."""
    work, cpu = [0.0, 0.0], [0.0, 0.0]
    for d in sorted(glob.glob(f"{round_dir}/uq*/")):
        r = json.load(open(f"{d}result.json"))
        c, _ = cpu_of(d)
        share = (r["wall_placement_s"] + r["wall_settle_s"]) / r["wall_s"]
        for stage, (steps, part) in enumerate(zip(stage_steps(r), (share, 1.0 - share))):
            work[stage] += steps
            cpu[stage] += c * part
    return work[0] / cpu[0], work[1] / cpu[1], sum(work) / sum(cpu)


def label(folder):
    """A study's key: its folder's last name (a JSON pointer then needs no escapes)."""
    return os.path.basename(os.path.normpath(folder))


def spread(values):
    return {"min": min(values), "max": max(values), "median": statistics.median(values)}


def main(uq, out, command, folders):
    table = [line.rstrip("\n").split("\t") for line in open(f"{out}/runs.tsv")]
    studies = {f: rows(uq, f) for f in folders}
    rounds = []
    round_dirs = sorted(glob.glob(f"{out}/round*/"), key=lambda d: int(d.rstrip("/").rsplit("round", 1)[1]))
    # runs.tsv holds each round's rows in order: uq, lammps, liggghts, uq again
    for k, rd in enumerate(round_dirs):
        part = table[4 * k:4 * k + 4]
        codes = {}
        for code, steps, cpu, wall, angle, note, _reused in part:
            c = codes.setdefault(code, {"particle_steps": [], "cpu_s": [], "wall_s": [], "angle_deg": []})
            c["particle_steps"].append(float(steps))
            c["cpu_s"].append(float(cpu))
            c["wall_s"].append(float(wall))
            c["angle_deg"].append(None if angle in ("None", "null") else float(angle))
        for c in codes.values():
            c["rate"] = statistics.mean(s / t for s, t in zip(c["particle_steps"], c["cpu_s"]))
        settle_rate, discharge_rate, _ = uq_rates(rd)
        one = {"round": k + 1, "codes": codes, "uq_settle_rate": settle_rate, "uq_discharge_rate": discharge_rate,
               "throughput_ratio": {p: codes["uq"]["rate"] / codes[p]["rate"] for p in ("lammps", "liggghts")},
               "studies": {}}
        for folder, runs in studies.items():
            fresh = sum(s / settle_rate + d / discharge_rate for s, d in map(stage_steps, runs))
            as_run = sum(d / discharge_rate + (0.0 if r.get("settle_reused") else s / settle_rate)
                         for r, (s, d) in zip(runs, map(stage_steps, runs)))
            slept = any((r.get("asleep_particle_steps") or 0) > 0 for r in runs)
            cpu = [r.get("cpu_s") for r in runs]
            measured = sum(cpu) if all(isinstance(c, (int, float)) for c in cpu) else None
            s = {"folder": folder, "runs": len(runs), "placements": len({r["seed_placement"] for r in runs}),
                 "mean_particle_steps": statistics.mean(r["particle_steps"] for r in runs), "slept": slept,
                 "uq_cpu_s_from_nothing": None if slept else fresh, "uq_cpu_s_as_run": None if slept else as_run,
                 "uq_cpu_s_as_measured": measured}
            for p in ("lammps", "liggghts"):
                total = len(runs) * statistics.mean(codes[p]["cpu_s"])
                s[p] = {"cpu_s": total,
                        "from_nothing": None if slept else total / fresh,
                        "as_run": None if slept else total / as_run,
                        "as_measured": None if measured is None else total / measured}
            one["studies"][label(folder)] = s
        rounds.append(one)
    over = {"throughput_ratio": {p: spread([r["throughput_ratio"][p] for r in rounds]) for p in ("lammps", "liggghts")},
            "cpu_s": {c: spread([t for r in rounds for t in r["codes"][c]["cpu_s"]]) for c in ("uq", "lammps", "liggghts")},
            "particle_steps": {c: spread([t for r in rounds for t in r["codes"][c]["particle_steps"]]) for c in ("uq", "lammps", "liggghts")},
            "studies": {}}
    for folder in folders:
        key = label(folder)
        over["studies"][key] = {
            p: {how: spread([r["studies"][key][p][how] for r in rounds])
                for how in ("from_nothing", "as_run", "as_measured") if rounds[0]["studies"][key][p][how] is not None}
            for p in ("lammps", "liggghts")}
    machine = subprocess.run(["lscpu"], capture_output=True, text=True).stdout
    model = next((l.split(":", 1)[1].strip() for l in machine.splitlines() if l.startswith("Model name")), "?")
    date = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d")
    print(json.dumps({"command": command, "date": date, "machine": f"{model}, {os.cpu_count()} vCPU", "rounds": rounds,
                      "over_rounds": over}, indent=1, sort_keys=True))


if __name__ == "__main__":
    if len(sys.argv) < 4:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4:])
