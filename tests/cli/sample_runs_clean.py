"""A sample scene runs as shipped and clean: exit 0, a completed summary.json, every receiver
records motion, and no warning in summary.json's run_warnings except those the scene documents
on purpose, each of which must occur (so the documentation stays true).

    sample_runs_clean.py HPMSEIS SCENE WORK [--expect-warning TEXT]... [hpmseis run options...]

A scene documents a warning it gives on purpose with a comment line

    # expected warning (METHOD): TEXT

(METHOD: hpm, fdm or fem; TEXT: a piece of the warning's text), next to the comment that says
why. --expect-warning declares a warning that the test's own options cause (e.g. a reference
solver run on a coarser mesh than the sample's particles, to keep the test short). WORK is
removed when the check passes.
"""
import os
import re
import shutil
import subprocess
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts"))
import hpmseis_io as hio  # noqa: E402

exe, scene, work = sys.argv[1:4]
options = sys.argv[4:]
declared = []
while len(options) >= 2 and options[0] == "--expect-warning":
    declared.append(options[1])
    options = options[2:]
method = "hpm"
for k, a in enumerate(options):
    if a == "--method" and k + 1 < len(options):
        method = options[k + 1]

expected = []
with open(scene) as f:
    for line in f:
        m = re.match(r"\s*#\s*expected warning \((hpm|fdm|fem)\):\s*(.+?)\s*$", line)
        if m and m.group(1) == method:
            expected.append(m.group(2))
expected += declared

shutil.rmtree(work, ignore_errors=True)
cmd = [exe, "run", scene, "--out", work, "-q"] + options
run = subprocess.run(cmd, capture_output=True, text=True)
fails = []
if run.returncode != 0:
    fails.append(f"exit status {run.returncode}: {run.stderr.strip()}")
else:
    summary = hio.read_summary(work)
    if summary.get("status") != "completed":
        fails.append(f"summary.json status {summary.get('status')!r}")
    warnings = [w["text"] for w in summary.get("run_warnings", [])]
    for w in warnings:
        if not any(e in w for e in expected):
            fails.append(f"warning the scene does not document: {w}")
    for e in expected:
        if not any(e in w for w in warnings):
            fails.append(f"the scene documents the warning '{e}' ({method}), which did not occur")
    traces = hio.read_seismograms(work)
    if not traces:
        fails.append("no seismograms")
    for name, s in sorted(traces.items()):
        peak = max(abs(s["vx"]).max(), abs(s["vy"]).max())
        if not peak > 0.0:
            fails.append(f"receiver {name} recorded no motion")
    print(f"{os.path.basename(scene)} ({method}): {len(traces)} receivers, "
          f"{len(warnings)} warning(s), {len(expected)} documented")
    for w in warnings:
        print(f"  warning: {w}")
if fails:
    print("FAIL: " + "\n      ".join(fails))
    print(f"(outputs kept in {work})")
    sys.exit(1)
shutil.rmtree(work, ignore_errors=True)
