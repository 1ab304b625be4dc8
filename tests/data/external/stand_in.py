#!/usr/bin/env python3
"""A stand-in for an external simulator (tests/external_*.rs): reads params.txt (rendered by
uq's command model), computes y = x1 + 10 x2 and z = x1 x2, and reports them three ways:
out.json, a key = value file out.txt, and a line on stdout. `mode` picks a failure:
0 works, 1 exits 3 after writing to stderr, 2 hangs (for timeouts), 3 writes an unreadable output.
"""
import json
import sys
import time

params = {}
with open("params.txt") as f:
    for line in f:
        key, sep, value = line.partition("=")
        if sep:
            params[key.strip()] = value.strip()
x1, x2, mode = float(params["x1"]), float(params["x2"]), int(params["mode"])

if mode == 1:
    for i in range(30):
        sys.stderr.write(f"solver: step {i} diverged\n")
    sys.stderr.write("solver: giving up\n")
    sys.exit(3)
if mode == 2:
    time.sleep(60)

y = x1 + 10.0 * x2
with open("out.json", "w") as f:
    json.dump({"y": "not a number" if mode == 3 else y, "nested": {"z": x1 * x2}}, f)
with open("out.txt", "w") as f:
    f.write(f"# stand-in results\nrun_id = {params['run_id']}\ny2 = {repr(2.0 * y)}\n")
print(f"RESULT w = {repr(x1 - x2)}")
