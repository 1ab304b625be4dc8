"""uq's Saltelli indices against SALib's on the same runs.

    python3 scripts/crosscheck/saltelli_salib.py RESULTS_DIR

RESULTS_DIR is a summarized uq results folder of a `kind = "saltelli"` study. Its rows (A, B and
AB:<input> of each sample) are laid out as SALib's `sobol.analyze` reads a Saltelli sample with
`calc_second_order=False` (per sample: A, AB_1 .. AB_d, B) and analysed there; the point values
are printed beside uq's from summary.json. SALib centres the outputs by their mean over all rows
and estimates S1 by Saltelli 2010 and ST by Jansen, as uq does (uq centres by the mean of the A
and B rows), so the two agree to O(1/N) on the same rows, not to the last digit.
Needs pyarrow and SALib (pip install pyarrow SALib).
"""
import glob
import json
import sys

import numpy as np
import pyarrow.parquet as pq
from SALib.analyze import sobol

folder = sys.argv[1]
summary = json.load(open(f"{folder}/summary/summary.json"))
plan = pq.read_table(f"{folder}/plan.parquet").to_pylist()
rows = {}
for part in sorted(glob.glob(f"{folder}/runs/*.parquet")):
    for r in pq.read_table(part).to_pylist():
        rows[r["run_id"]] = r
inputs = summary["varied_inputs"]
for output in sorted({s["output"] for s in summary["sobol"]}):
    by_sample = {}
    for p in plan:
        r = rows[p["run_id"]]
        if r["status"] != "ok":
            sys.exit(f"{folder}: run {p['run_id']} is {r['status']}; SALib needs every row of every sample")
        by_sample.setdefault(p["sample"], {})[p["block"]] = r[output]
    y = []
    for s in sorted(by_sample):
        b = by_sample[s]
        y += [b["A"]] + [b[f"AB:{i}"] for i in inputs] + [b["B"]]
    problem = {"num_vars": len(inputs), "names": inputs, "bounds": [[0, 1]] * len(inputs)}
    res = sobol.analyze(problem, np.array(y), calc_second_order=False, print_to_console=False, seed=1)
    ours = {s["input"]: s for s in summary["sobol"] if s["output"] == output}
    print(f"{folder}, output {output}, N = {len(by_sample)}")
    print(f"{'input':<28} {'S1 uq':>9} {'S1 SALib':>9} {'diff':>9} {'ST uq':>9} {'ST SALib':>9} {'diff':>9}")
    for k, name in enumerate(inputs):
        u = ours[name]
        print(f"{name:<28} {u['S1']:9.4f} {res['S1'][k]:9.4f} {u['S1'] - res['S1'][k]:9.1e} {u['ST']:9.4f} {res['ST'][k]:9.4f} {u['ST'] - res['ST'][k]:9.1e}")
