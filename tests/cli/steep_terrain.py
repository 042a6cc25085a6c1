#!/usr/bin/env python3
"""Steep terrain runs to the end at the default dt, with its warning.

    steep_terrain.py HPMSEIS SCENE SURFACE OUTDIR PLACE_REGEX MAX_ENERGY_RATIO MAX_DRIFT

Runs `hpmseis run SCENE --set particles.surface=SURFACE` at the scene's default dt and checks:
exit status 0 and status "completed" (the blow-up guard did not stop it); run.log and
summary.json run_warnings carry the warning about features thinner than the spacing, whose
places match PLACE_REGEX and whose total area is the summary's hpm.lost_ground_m2; the energy
stays bounded: the largest total energy is at most MAX_ENERGY_RATIO times the largest work the
source did, and the summary's energy_drift (the balance's drift relative to that work) is at
most MAX_DRIFT.
"""
import csv
import json
import re
import shutil
import subprocess
import sys


def fail(msg):
    print("FAIL: " + msg)
    sys.exit(1)


def main():
    exe, scene, surface, out, place, max_ratio, max_drift = sys.argv[1:8]
    shutil.rmtree(out, ignore_errors=True)
    run = subprocess.run([exe, "run", scene, "-q", "--out", out,
                          "--set", 'particles.surface="%s"' % surface],
                         capture_output=True, text=True, timeout=600)
    print(run.stderr)
    if run.returncode != 0:
        fail("exit status %d" % run.returncode)
    summary = json.load(open(out + "/summary.json"))
    if summary["status"] != "completed":
        fail("status %s" % summary["status"])
    log = open(out + "/run.log").read()
    m = re.search(r"warning      (features thinner than the spacing h = [0-9.]+ m are "
                  r"approximated: ([0-9.e+-]+) m\^2 of ground \(([0-9.e+-]+) % of the domain's "
                  r"([0-9.e+-]+) m\^2\) lies farther than 1.5 h from every particle.*)", log)
    if not m:
        fail("run.log has no warning about features thinner than the spacing:\n" + log)
    text, lost, share, area = m.group(1), float(m.group(2)), float(m.group(3)), float(m.group(4))
    print("warning: " + text)
    if not re.search(place, text):
        fail("the warning does not name the place /%s/" % place)
    if not any(w["phase"] == "setup" and w["text"] == text for w in summary["run_warnings"]):
        fail("summary.json run_warnings lacks the warning")
    reported = summary["hpm"]["lost_ground_m2"]
    # The warning prints 6 significant digits.
    if abs(lost - reported) > 1e-5 * reported or abs(share - 100 * reported / area) > 1e-2 * share:
        fail("warning says %g m^2 (%g %%), summary %g m^2" % (lost, share, reported))
    rows = [r for r in csv.DictReader(l for l in open(out + "/energy.csv") if not l.startswith("#"))]
    total = max(float(r["total"]) for r in rows)
    work = max(abs(float(r["source_work"])) for r in rows)
    drift = summary["energy_drift"]
    print("max total energy %.4g J/m, max source work %.4g J/m (ratio %.3f), drift %.3g, dt %s s"
          % (total, work, total / work, drift, summary.get("dt")))
    if not total / work <= float(max_ratio):
        fail("the total energy reached %.3f of the source's work (at most %s)" % (total / work, max_ratio))
    if not abs(drift) <= float(max_drift):
        fail("energy drift %.3g above %s" % (drift, max_drift))


if __name__ == "__main__":
    main()
