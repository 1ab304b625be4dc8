#!/usr/bin/env python3
"""A study's time to the answer: uq, each run until its heap rests, against a peer's fixed-time
run long enough to bring every run of the study to rest (docs/performance.md, "Time to the
answer of a study").

  study_time.py span UQ DIR...         the fixed time the peers need: "FILL,DISCHARGE" (s), the
                                       longest settle and the longest discharge among the runs
  study_time.py report UQ OUT DIR...   after scripts/compare-peers.sh --out OUT: each study's CPU
                                       time in uq and in each peer, and their ratios

A study's runs are read with `uq status DIR --rows`. uq's cost for a study is not run again: each
run's settle and discharge particle-steps (counts, the same on any machine) at the settle and
discharge rates of the uq runs in OUT (two a round, before and after the peers; particle-steps per CPU second, each stage's CPU seconds
split off by its share of the wall time). A peer's cost is the study's run count times the CPU
seconds of its run in OUT, which must have been made with the span this script gives.

A study whose runs slept (`asleep_particle_steps` > 0, docs/scene.md "Sleeping") costs less per
particle-step than the round's uq runs, which do not sleep, so its rates do not apply: its cost
is the CPU seconds its rows recorded when it ran (`cpu_s`, measured by the runner), printed for
every study that has them.
"""
import math
import glob
import json
import subprocess
import sys


def rows(uq, folder):
    out = subprocess.run([uq, "status", folder, "--rows"], capture_output=True, text=True, check=True).stdout
    runs = [json.loads(line) for line in out.splitlines() if line.strip()]
    need = ("sim_settle_s", "sim_discharge_s", "particle_steps", "dt_s", "n_in_box", "n_removed")
    runs = [r for r in runs if all(r.get(k) is not None for k in need)]
    if not runs:
        sys.exit(f"study_time.py: {folder}: no finished run with all of {', '.join(need)} (a repose-box study?)")
    return runs


def stage_steps(r):
    """(settle, discharge) particle-steps of a run: every particle takes part in the settle."""
    settle = round(r["sim_settle_s"] / r["dt_s"]) * (r["n_in_box"] + r["n_removed"])
    return settle, r["particle_steps"] - settle


def span(uq, folders):
    runs = [r for f in folders for r in rows(uq, f)]
    print(f"{max(r['sim_settle_s'] for r in runs)!r},{max(r['sim_discharge_s'] for r in runs)!r}")


def rates(out):
    """uq's settle and discharge particle-steps per CPU second over the rounds in `out`."""
    work, cpu = [0.0, 0.0], [0.0, 0.0]
    # Each round's uq runs: before the peers (`uq`) and after them (`uq-after`).
    for d in sorted(glob.glob(f"{out}/round*/uq*/")):
        r = json.load(open(f"{d}result.json"))
        user, system, _ = map(float, open(f"{d}time").read().split()[-3:])
        share = (r["wall_placement_s"] + r["wall_settle_s"]) / r["wall_s"]
        for stage, (steps, part) in enumerate(zip(stage_steps(r), (share, 1.0 - share))):
            work[stage] += steps
            cpu[stage] += (user + system) * part
    whole = sum(work) / sum(cpu)
    if min(cpu) <= 0.0:
        # A run that never reached a stage (a --quick round stops in the settle).
        print(f"uq's runs in {out} have a stage without CPU time: one rate for both stages")
        return whole, whole
    return work[0] / cpu[0], work[1] / cpu[1]


def report(uq, out, folders):
    settle_rate, discharge_rate = rates(out)
    peer_cpu = {}
    for line in open(f"{out}/runs.tsv"):
        code, _steps, cpu, *_ = line.rstrip("\n").split("\t")
        if code != "uq":
            peer_cpu.setdefault(code, []).append(float(cpu))
    print(f"\nuq's rates in {out}: settle {settle_rate / 1e6:.2f}, discharge {discharge_rate / 1e6:.2f} M particle-steps per CPU second")
    for folder in folders:
        runs = rows(uq, folder)
        fresh, reused = 0.0, 0.0
        for r in runs:
            settle, discharge = stage_steps(r)
            fresh += settle / settle_rate + discharge / discharge_rate
            # As the runner did: a run that found its placement settled (`settle_reused`) costs
            # its discharge only.
            reused += discharge / discharge_rate + (0.0 if r.get("settle_reused") else settle / settle_rate)
        n, placements = len(runs), len({r["seed_placement"] for r in runs})
        slept = any((r.get("asleep_particle_steps") or 0) > 0 for r in runs)
        cpu = [r.get("cpu_s") for r in runs]
        measured = sum(cpu) if all(c is not None and math.isfinite(c) for c in cpu) else None
        print(f"{folder}: {n} runs, {placements} placements, {sum(1 for r in runs if r.get('settle_reused'))} runs reused "
              f"a settled placement; uq {fresh:.0f} CPU s with every run from nothing, {reused:.0f} as run"
              + (" (at the round's rates, which do not apply: its runs slept)" if slept else ""))
        if measured is not None:
            print(f"  uq as measured when the study ran: {measured:.0f} CPU s (its rows' cpu_s)")
        for peer, cpus in peer_cpu.items():
            each = sum(cpus) / len(cpus)
            line = f"  {peer}: {n} fixed-time runs x {each:.1f} CPU s = {n * each:.0f} CPU s; time to the answer "
            if not slept:
                line += f"{n * each / fresh:.2f}x from nothing, {n * each / reused:.2f}x as run"
            if measured is not None:
                line += ("; " if not slept else "") + f"{n * each / measured:.2f}x as measured"
            print(line)


if __name__ == "__main__":
    cmd = sys.argv[1] if len(sys.argv) > 1 else ""
    if cmd == "span" and len(sys.argv) > 3:
        span(sys.argv[2], sys.argv[3:])
    elif cmd == "report" and len(sys.argv) > 4:
        report(sys.argv[2], sys.argv[3], sys.argv[4:])
    else:
        sys.exit(__doc__)
