"""A second implementation of the summary's p-box section (src/summary/pbox.rs), in numpy and
scipy, run on a nested results folder: the p-box's bounds (type-7 quantiles of the samples'
empirical CDFs), the area of the experiment's CDF outside it by quadrature on a fine grid, the
pooled within-sample sd with its chi-square interval and its F interval against the
experiment's sd. Prints both and exits 1 when they differ.

    python3 scripts/crosscheck/pbox_scipy.py results/table2/nested
"""
import glob, json, sys, tomllib
import numpy as np
import pyarrow.parquet as pq
from scipy import stats

folder = sys.argv[1]
runs = {}
for f in sorted(glob.glob(f"{folder}/runs/*.parquet")):
    t = pq.read_table(f).to_pydict()
    for i in range(len(t["run_id"])):
        # the row that counts is the last attempt (docs/results-format.md)
        key = t["run_id"][i]
        if key not in runs or t["attempt"][i] >= runs[key]["attempt"]:
            runs[key] = {k: t[k][i] for k in t}
summary = json.load(open(f"{folder}/summary/summary.json"))
output = summary["pbox"][0]["output"]
groups = {}
for r in runs.values():
    if r["status"] == "ok" and np.isfinite(r[output]):
        groups.setdefault(r["sample"], []).append(r[output])
groups = [np.sort(v) for k, v in sorted(groups.items()) if len(v) >= 2]

study = tomllib.load(open(f"{folder}/study.toml", "rb"))
exp = study["validation"]["experiment"]
if isinstance(exp, str):
    table, key = exp.split(".")
    paper = tomllib.load(open("studies/reference/paper.toml", "rb"))
    exp = paper[table][key]
mean, sd, n = exp["mean"], exp["sd"], exp.get("n")

x = np.linspace(min(g[0] for g in groups) - 12 * sd, max(g[-1] for g in groups) + 12 * sd, 2_000_001)
cdfs = np.array([np.searchsorted(g, x, side="right") / len(g) for g in groups])
lo = np.quantile(cdfs, 0.05, axis=0)  # numpy's default is type 7
hi = np.quantile(cdfs, 0.95, axis=0)
G = stats.norm.cdf(x, mean, sd)
area = np.trapezoid(np.maximum(0, G - hi) + np.maximum(0, lo - G), x)

ss = sum(((g - g.mean()) ** 2).sum() for g in groups)
df = sum(len(g) - 1 for g in groups)
s = np.sqrt(ss / df)
s_lo, s_hi = s * np.sqrt(df / stats.chi2.ppf(0.975, df)), s * np.sqrt(df / stats.chi2.ppf(0.025, df))
r = s**2 / sd**2
dfe = n - 1 if n else np.inf
f_hi, f_lo = (stats.f.ppf(0.975, df, dfe), stats.f.ppf(0.025, df, dfe)) if n else (stats.chi2.ppf(0.975, df) / df, stats.chi2.ppf(0.025, df) / df)

p = summary["pbox"][0]
pairs = [("area_metric", area, p["area_metric"], 1e-4), ("sd_within", s, p["sd_within"], 1e-12),
         ("sd_within_lo", s_lo, p["sd_within_lo"], 1e-9), ("sd_within_hi", s_hi, p["sd_within_hi"], 1e-9),
         ("variance_ratio", r, p["variance_ratio"], 1e-12), ("variance_ratio_lo", r / f_hi, p["variance_ratio_lo"], 1e-7),
         ("variance_ratio_hi", r / f_lo, p["variance_ratio_hi"], 1e-7)]
bad = 0
for name, a, b, tol in pairs:
    ok = abs(a - b) <= tol * max(1, abs(a))
    bad += not ok
    print(f"{name:18s} scipy {a:.10g}  uq {b:.10g}  {'ok' if ok else 'DIFFERENT'}")
sys.exit(1 if bad else 0)
