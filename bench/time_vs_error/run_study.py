#!/usr/bin/python3
"""Time against error: HPM, FDM-2, FDM-4 and FEM at several resolutions on three cases.

    bench/time_vs_error/run_study.py [--build DIR] [--work DIR] [--quick] [--cases a,b,c]
                                     [--force] [--dry-run] [--threads N]
                                     [--exact-bin PATH] [--half-space-flag FLAG] [--ref-h H]

Cases (scene files next to this script, their comments explain them):
  fullspace  homogeneous full space (box with free sides, reflections after the window);
             reference: the exact solution, `hpmseis exact SCENE`
  lamb       vertical force on the free surface of a half space (Lamb's problem); reference:
             the exact Lamb solution, `hpmseis exact SCENE --half-space` (EXACT_BIN / FLAG
             configurable; without it the runs are done and the misfits are left "pending")
  hill       vertical surface force, receiver behind a 30 m Gaussian hill; no FDM (flat
             surfaces only); reference: Richardson extrapolation of the Q4 FEM at element sizes
             h and h/2, R = (4 u_{h/2} - u_h) / 3 (h = --ref-h, default 1 m)

Every run is one `hpmseis run SCENE --method M --out DIR -q --threads N` process with the
snapshots off; the driver measures the wall time of the whole process, its peak RSS (os.wait4),
and reads summary.json (time-loop seconds, points, steps, dt). Misfit: relative L2 over vx and
vy together on the case's window, the run's trace interpolated (scipy CubicSpline) onto the
reference's sample times (5e-5 s).

Outputs in WORK (default <repo>/out/bench_time_vs_error, with --quick ..._quick):
  WORK/<case>/<run>/          hpmseis outputs of one run, measure.json, result.json
  WORK/<case>/reference/      the exact solution or the Richardson trace (reference.csv/.json)
  WORK/results.jsonl          one JSON line per run evaluation (appended; a run re-evaluated
                              against a new reference appends a new line: take the last line
                              per case/method/e_hat/spacing_m)
  WORK/<case>_time_vs_error.png   misfit vs wall time and vs time-loop time, log-log
  WORK/time_to_accuracy.md    time to reach 5 / 2 / 1 % per method, all runs, reference checks
  WORK/references.json        the reference checks (Richardson vs exact, finest-run spreads)
Each new result line is printed on stdout; progress goes to stderr.

Resume: a run whose result.json exists is not rerun (--force reruns everything); it is only
re-evaluated when the reference changed (e.g. the Lamb exact solution became available).
--dry-run lists the planned runs with a time estimate scaled from the runs already in WORK
(time loop ~ n_points * n_steps ~ h^-3, set-up ~ h^-2).

Exit status: 0 done, 1 some run failed, 2 bad input (unknown case, missing binary, ...).
The machine may be shared: the load average before each run is recorded (load_avg_1min).
"""
import argparse
import datetime
import json
import math
import os
import re
import shutil
import subprocess
import sys
import time
import tomllib
from pathlib import Path

import numpy as np
from scipy.interpolate import CubicSpline

HERE = Path(__file__).resolve().parent
REPO = HERE.parent.parent
sys.path.insert(0, str(REPO / "scripts"))
import hpmseis_io as hio  # noqa: E402  the project's reader of seismograms and summaries

# ------------------------------------------------------------------------------------------------
# The study: edit these lists.
# HPM spacings (m) per artificial force E_hat / E.
HPM_SPACINGS = {0.5: [2.5, 2.0, 1.25, 1.0, 0.8, 0.5], 0.25: [2.0, 1.0, 0.5], 1.0: [2.0, 1.0, 0.5]}
FDM_SPACINGS = [2.5, 2.0, 1.25, 1.0, 0.5]          # both orders; must divide the box sides
FDM_ORDERS = [2, 4]
FEM_SPACINGS = [2.5, 2.0, 1.25, 1.0, 0.5]          # element sizes
# HPM (E_hat = 0.5 E) with the conforming surface (particles on the free surface, Voronoi
# volumes near it; scene key particles.surface) on the cases with a free surface.
HPM_CONFORMING_SPACINGS = [1.0, 0.8, 0.5, 0.4]
# HPM (E_hat = 0.5 E, staircase) with the quadratic weight (1 - r/r_e)^2 instead of the default
# mps weight (hpm.weight): more accurate on the full space and on Lamb's problem.
HPM_QUADRATIC_SPACINGS = [1.25, 1.0, 0.8, 0.5]
# HPM (E_hat = 0.5 E) with the fitted surface (lattice columns bent to the surface, scene key
# particles.surface = "fitted"), with the default mps weight and with the quadratic weight, on
# the non-flat case (on a box the fitted surface is the staircase, bitwise).
HPM_FITTED_SPACINGS = [1.25, 1.0, 0.8, 0.625, 0.5]
REF_H = 1.0              # FEM-Richardson reference from element sizes REF_H and REF_H / 2
# --quick: a few coarse runs to test the pipeline (seconds each); the hill reference then comes
# from FEM at 4 m and 2 m and its misfits mean little.
QUICK_HPM_SPACINGS = {0.5: [2.5, 2.0], 0.25: [2.0], 1.0: [2.0]}
QUICK_FDM_SPACINGS = [2.5, 2.0]
QUICK_FEM_SPACINGS = [2.5, 2.0]
QUICK_HPM_CONFORMING_SPACINGS = [2.0]
QUICK_HPM_QUADRATIC_SPACINGS = [2.0]
QUICK_HPM_FITTED_SPACINGS = [2.0]
QUICK_REF_H = 4.0

REF_SAMPLE_S = 5e-5      # sample interval of the references (exact and Richardson)
TARGETS = [0.05, 0.02, 0.01]
S_WAVELENGTH_M = 18.5    # minimum S wavelength in the band: vs / (2.5 f0) = 2310 / 125 m
RECEIVER = "R1"
THREADS = 2

CASES = {
    "fullspace": dict(scene="fullspace.toml", window=(0.0, 0.2), reference="exact",
                      methods=["hpm", "hpmq", "fdm2", "fdm4", "fem"],
                      title="(a) full space, 300 m offset at 45 deg"),
    "lamb": dict(scene="lamb.toml", window=(0.0, 0.2), reference="exact_half_space",
                 methods=["hpm", "hpmq", "hpmc", "fdm2", "fdm4", "fem"],
                 title="(b) Lamb's problem, 300 m along the free surface"),
    "hill": dict(scene="hill.toml", window=(0.0, 0.22), reference="fem_richardson",
                 methods=["hpm", "hpmc", "hpmf", "hpmfq", "fem"],
                 title="(c) behind a 30 m Gaussian hill, 300 m from the source"),
}
REF_TEXT = {"exact_full_space": "the exact full-space solution",
            "exact_half_space": "the exact Lamb (half-space) solution",
            "fem_richardson": "FEM Richardson extrapolation", "pending": "(reference pending)"}
METHOD_LABEL = {"hpmc": "HPM 0.5E conforming", "hpmq": "HPM 0.5E quadratic weight",
                "hpmf": "HPM 0.5E fitted", "hpmfq": "HPM 0.5E fitted, quadratic weight", "fdm2": "FDM-2", "fdm4": "FDM-4", "fem": "FEM"}
# ------------------------------------------------------------------------------------------------


class BadInput(Exception):
    pass


def log(msg):
    print(f"[{datetime.datetime.now().strftime('%H:%M:%S')}] {msg}", file=sys.stderr, flush=True)


def series_label(method, e_hat=None):
    return f"HPM {e_hat:g}E" if method == "hpm" else METHOD_LABEL[method]


def run_name(method, spacing, e_hat=None):
    return f"hpm_E{e_hat:g}_h{spacing:g}" if method == "hpm" else f"{method}_h{spacing:g}"


def write_json(path, obj):
    tmp = path.with_suffix(path.suffix + ".tmp")
    tmp.write_text(json.dumps(obj, indent=1) + "\n")
    tmp.replace(path)


# ---------------------------------------------------------------- traces and misfits
def read_trace(path):
    """t, vx, vy of a seismogram CSV ('#' comments, one header line)."""
    s = hio.read_seismogram(path, min_samples=4)
    return s.t, s["vx"], s["vy"]


def resample(trace, t_new):
    t, vx, vy = trace
    return CubicSpline(t, vx)(t_new), CubicSpline(t, vy)(t_new)


def misfits(trace, ref, window):
    """relative L2 of trace against ref over vx and vy together, and per component, on the
    reference's sample times inside the window (and inside the trace's span)."""
    tr, rx, ry = ref
    t = trace[0]
    eps = 1e-9
    sel = (tr >= window[0] - eps) & (tr <= window[1] + eps) & (tr >= t[0] - eps) & (tr <= t[-1] + eps)
    tr, rx, ry = tr[sel], rx[sel], ry[sel]
    sx, sy = resample(trace, tr)
    dx, dy = sx - rx, sy - ry
    nx, ny = float(np.sum(rx ** 2)), float(np.sum(ry ** 2))
    return dict(misfit=math.sqrt(float(np.sum(dx ** 2 + dy ** 2)) / (nx + ny)),
                misfit_vx=math.sqrt(float(np.sum(dx ** 2)) / nx) if nx > 0 else None,
                misfit_vy=math.sqrt(float(np.sum(dy ** 2)) / ny) if ny > 0 else None,
                misfit_samples=int(tr.size))


def ref_axis(window):
    n = int(math.floor((window[1] - window[0]) / REF_SAMPLE_S + 1e-6)) + 1
    return window[0] + REF_SAMPLE_S * np.arange(n)


def on_axis(trace, axis):
    """a trace as a reference on the common axis (cubic spline)."""
    t = trace[0]
    axis = axis[(axis >= t[0] - 1e-9) & (axis <= t[-1] + 1e-9)]
    vx, vy = resample(trace, axis)
    return axis, vx, vy


def richardson(coarse, fine, window):
    """R = (4 u_{h/2} - u_h) / 3 on the common 5e-5 s axis, both traces by cubic spline."""
    axis = ref_axis(window)
    lo, hi = max(coarse[0][0], fine[0][0]), min(coarse[0][-1], fine[0][-1])
    axis = axis[(axis >= lo - 1e-9) & (axis <= hi + 1e-9)]
    cx, cy = resample(coarse, axis)
    fx, fy = resample(fine, axis)
    return axis, (4 * fx - cx) / 3, (4 * fy - cy) / 3


def write_trace(path, trace, comment):
    with open(path, "w") as f:
        for c in comment:
            f.write(f"# {c}\n")
        f.write("t,vx,vy\n")
        for t, vx, vy in zip(*trace):
            f.write(f"{t:.9g},{vx:.10e},{vy:.10e}\n")


# ---------------------------------------------------------------- environment
def machine_info():
    cpu = "unknown"
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return dict(nproc=os.cpu_count(), cpu_model=cpu, host=os.uname().nodename,
                kernel=f"{os.uname().sysname} {os.uname().release}")


def git_info():
    def git(*args):
        try:
            return subprocess.run(["git", "-C", str(REPO), *args], capture_output=True,
                                  text=True, timeout=20).stdout.strip()
        except (OSError, subprocess.SubprocessError):
            return ""
    return dict(git_commit=git("rev-parse", "--short", "HEAD") or "unknown",
                git_dirty=bool(git("status", "--porcelain", "--untracked-files=no")))


def hpmseis_version(exe):
    try:
        r = subprocess.run([str(exe), "--version"], capture_output=True, text=True, timeout=30)
        return (r.stdout or r.stderr).strip().splitlines()[0]
    except (OSError, subprocess.SubprocessError, IndexError):
        return "unknown"


def supports_flag(exe, flag):
    try:
        r = subprocess.run([str(exe), "exact", "--help"], capture_output=True, text=True, timeout=30)
        return flag in (r.stdout + r.stderr)
    except (OSError, subprocess.SubprocessError):
        return False


def repo_relative(path):
    """a path as recorded in the results: relative to the repository (the commands run there),
    so that committed records hold no machine paths."""
    path = str(path)
    return os.path.relpath(path, REPO) if os.path.isabs(path) else path


def recorded_command(cmd):
    """a command line with every absolute path made relative to the repository."""
    return " ".join(repo_relative(a) if os.path.isabs(str(a)) else str(a) for a in cmd)


def timed_process(cmd, logfile, env):
    """runs cmd; returns (exit code, wall s, peak RSS MB, user+sys CPU s) of the child."""
    with open(logfile, "w") as out:
        t0 = time.perf_counter()
        p = subprocess.Popen(cmd, stdout=out, stderr=subprocess.STDOUT, env=env, cwd=str(REPO))
        _, status, ru = os.wait4(p.pid, 0)
        wall = time.perf_counter() - t0
    p.returncode = os.waitstatus_to_exitcode(status)
    return p.returncode, wall, ru.ru_maxrss / 1024.0, ru.ru_utime + ru.ru_stime


# ---------------------------------------------------------------- the study
class Study:
    def __init__(self, args):
        self.args = args
        self.exe = Path(args.build) / "cli" / "hpmseis"
        if not (self.exe.is_file() and os.access(self.exe, os.X_OK)):
            raise BadInput(f"no hpmseis binary at '{self.exe}' (use --build DIR with DIR/cli/hpmseis)")
        self.exact_exe = Path(args.exact_bin) if args.exact_bin else self.exe
        if not (self.exact_exe.is_file() and os.access(self.exact_exe, os.X_OK)):
            raise BadInput(f"--exact-bin: no executable at '{self.exact_exe}'")
        self.work = Path(args.work)
        self.quick = args.quick
        self.hpm_sp = QUICK_HPM_SPACINGS if self.quick else HPM_SPACINGS
        self.fdm_sp = QUICK_FDM_SPACINGS if self.quick else FDM_SPACINGS
        self.fem_sp = QUICK_FEM_SPACINGS if self.quick else FEM_SPACINGS
        self.hpmc_sp = QUICK_HPM_CONFORMING_SPACINGS if self.quick else HPM_CONFORMING_SPACINGS
        self.hpmq_sp = QUICK_HPM_QUADRATIC_SPACINGS if self.quick else HPM_QUADRATIC_SPACINGS
        self.hpmf_sp = QUICK_HPM_FITTED_SPACINGS if self.quick else HPM_FITTED_SPACINGS
        self.ref_h = args.ref_h if args.ref_h else (QUICK_REF_H if self.quick else REF_H)
        self.env = dict(os.environ)
        # Passive OpenMP waiting: with active spinning a run slows down many times over when
        # another process shares the cores (samples/paper/run_all.sh).
        self.env.setdefault("OMP_WAIT_POLICY", "passive")
        self.static = dict(threads=args.threads, hpmseis=repo_relative(self.exe),
                           hpmseis_version=hpmseis_version(self.exe),
                           hpmseis_mtime=datetime.datetime.fromtimestamp(
                               self.exe.stat().st_mtime).isoformat(timespec="seconds"),
                           **git_info(), omp_wait_policy=self.env["OMP_WAIT_POLICY"],
                           machine=machine_info(), mode="quick" if self.quick else "full")
        self.failed = []

    # -- plan
    def box(self, case):
        scene = tomllib.loads((HERE / CASES[case]["scene"]).read_text())
        d = scene["domain"]
        if d["type"] != "box":
            return None
        return d["xmax"] - d["xmin"], d["ymax"] - d["ymin"]

    def plan(self, case, quiet=False):
        """the runs of a case, (method, spacing, e_hat), FEM reference pair included, ordered
        coarse to fine (the hill's reference pair first)."""
        c = CASES[case]
        runs = []
        for m in c["methods"]:
            if m == "hpm":
                for e, sps in self.hpm_sp.items():
                    runs += [("hpm", h, e) for h in sps]
            elif m == "hpmc":
                runs += [("hpmc", h, None) for h in self.hpmc_sp]
            elif m == "hpmq":
                runs += [("hpmq", h, None) for h in self.hpmq_sp]
            elif m in ("hpmf", "hpmfq"):
                runs += [(m, h, None) for h in self.hpmf_sp]
            elif m.startswith("fdm"):
                runs += [(m, h, None) for h in self.fdm_sp]
            elif m == "fem":
                sps = list(self.fem_sp)
                for h in (self.ref_h, self.ref_h / 2):
                    if not any(abs(h - s) < 1e-12 for s in sps):
                        sps.append(h)
                runs += [("fem", h, None) for h in sps]
        box = self.box(case)
        keep = []
        for r in runs:
            if box and r[0] != "fem" and any(abs(L / r[1] - round(L / r[1])) > 1e-9 for L in box):
                if not quiet:
                        log(f"{case}: skipping {run_name(*r)}: spacing {r[1]:g} m does not divide the box "
                        f"{box[0]:g} m x {box[1]:g} m")
                continue
            keep.append(r)
        order = {"hpm": 0, "hpmq": 0.4, "hpmc": 0.5, "hpmf": 0.6, "hpmfq": 0.7, "fdm4": 1, "fdm2": 2, "fem": 3}
        keep.sort(key=lambda r: (-r[1], order[r[0]], r[2] or 0))
        if c["reference"] == "fem_richardson":
            pair = [r for r in keep if r[0] == "fem" and
                    any(abs(r[1] - h) < 1e-12 for h in (self.ref_h, self.ref_h / 2))]
            keep = pair + [r for r in keep if r not in pair]
        return keep

    def command(self, case, method, h, e_hat, out):
        cmd = [str(self.exe), "run", str(HERE / CASES[case]["scene"]),
               "--method", "fdm" if method.startswith("fdm") else "hpm" if method in ("hpmc", "hpmq", "hpmf", "hpmfq") else method,
               "--out", str(out), "-q", "--threads", str(self.args.threads),
               "--set", f"particles.spacing={h:g}", "--set", "output.snapshot_interval=0"]
        if method == "hpm":
            cmd += ["--set", f"hpm.artificial_force={e_hat:g}"]
        elif method == "hpmc":
            cmd += ["--set", "hpm.artificial_force=0.5", "--set", "particles.surface=conforming"]
        elif method == "hpmq":
            cmd += ["--set", "hpm.artificial_force=0.5", "--set", "hpm.weight=quadratic"]
        elif method == "hpmf":
            cmd += ["--set", "hpm.artificial_force=0.5", "--set", "particles.surface=fitted"]
        elif method == "hpmfq":
            cmd += ["--set", "hpm.artificial_force=0.5", "--set", "particles.surface=fitted",
                    "--set", "hpm.weight=quadratic"]
        elif method.startswith("fdm"):
            cmd += ["--set", f"fdm.order={method[3]}", "--set", f"fdm.spacing={h:g}"]
        else:
            cmd += ["--set", f"fem.element_size={h:g}"]
        return cmd

    # -- simulate
    def simulate(self, case, method, h, e_hat):
        """runs one simulation unless its measure.json exists; returns the measurement."""
        out = self.work / case / run_name(method, h, e_hat)
        mpath = out / "measure.json"
        if mpath.exists() and not self.args.force:
            return json.loads(mpath.read_text()), False
        if out.exists():
            shutil.rmtree(out)
        out.mkdir(parents=True)
        cmd = self.command(case, method, h, e_hat, out)
        load = os.getloadavg()[0]
        log(f"{case}: run {run_name(method, h, e_hat)} (load {load:.2f})")
        date = datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")
        rc, wall, rss, cpu = timed_process(cmd, out / "driver.log", self.env)
        m = dict(returncode=rc, wall_s=wall, peak_rss_mb=rss, cpu_s=cpu, load_avg_1min=load,
                 date=date, command=recorded_command(cmd))
        write_json(mpath, m)
        log(f"{case}: {run_name(method, h, e_hat)} exit {rc}, {wall:.2f} s, {rss:.0f} MB")
        return m, True

    # -- references
    def exact_reference(self, case, half_space, may_run=True):
        rdir = self.work / case / "reference"
        csv = rdir / "exact" / f"{RECEIVER}.csv"
        ref_id = "exact_half_space" if half_space else "exact_full_space"
        info_path = rdir / "reference.json"
        if not may_run:
            ok = csv.exists() and info_path.exists()
            return dict(id=ref_id, trace=read_trace(csv), file=repo_relative(csv)) if ok else None
        if half_space and not supports_flag(self.exact_exe, self.args.half_space_flag):
            log(f"{case}: reference PENDING: '{self.exact_exe} exact' has no "
                f"{self.args.half_space_flag} (use --exact-bin / --half-space-flag); the runs "
                f"are done, their misfits left empty")
            return None
        if not (csv.exists() and info_path.exists()) or self.args.force:
            rdir.mkdir(parents=True, exist_ok=True)
            cmd = [str(self.exact_exe), "exact", str(HERE / CASES[case]["scene"]), "--out",
                   str(rdir), "-q", "--sample-interval", f"{REF_SAMPLE_S:g}"]
            if half_space:
                cmd.append(self.args.half_space_flag)
            log(f"{case}: exact reference: {' '.join(cmd)}")
            rc, wall, _, _ = timed_process(cmd, rdir / "exact.log", self.env)
            if rc != 0 or not csv.exists():
                log(f"{case}: the exact command failed (exit {rc}), see {rdir / 'exact.log'}; "
                    f"reference pending")
                return None
            header = [l for l in open(csv) if l.startswith("#")]
            refl = None
            for l in header:
                mm = re.search(r"reflections.*from t = ([0-9.eE+-]+) s", l)
                if mm:
                    refl = float(mm.group(1))
            info = dict(reference=ref_id, command=recorded_command(cmd), wall_s=wall,
                        file=repo_relative(csv),
                        box_reflections_from_s=refl, window_s=list(CASES[case]["window"]))
            write_json(info_path, info)
        info = json.loads(info_path.read_text())
        refl = info.get("box_reflections_from_s")
        if refl is not None:
            ok = refl > CASES[case]["window"][1]
            log(f"{case}: box reflections reach the receiver from {refl:g} s: "
                f"{'after' if ok else 'INSIDE'} the window ending at {CASES[case]['window'][1]:g} s")
        return dict(id=ref_id, trace=read_trace(csv), file=repo_relative(csv))

    def fem_pair(self, case):
        """traces of the FEM runs at ref_h and ref_h / 2 (None if missing)."""
        out = []
        for h in (self.ref_h, self.ref_h / 2):
            d = self.work / case / run_name("fem", h)
            s = d / "summary.json"
            csv = d / "seismograms" / f"{RECEIVER}.csv"
            if not (s.exists() and csv.exists() and hio.read_summary(s).get("status") == "completed"):
                return None
            out.append(read_trace(csv))
        return out

    def richardson_reference(self, case):
        pair = self.fem_pair(case)
        if pair is None:
            return None
        window = CASES[case]["window"]
        R = richardson(pair[0], pair[1], window)
        rid = f"fem_richardson_h{self.ref_h:g}_h{self.ref_h / 2:g}"
        rdir = self.work / case / "reference"
        rdir.mkdir(parents=True, exist_ok=True)
        write_trace(rdir / "richardson.csv", R,
                    [f"Richardson extrapolation of FEM at h = {self.ref_h:g} m and {self.ref_h / 2:g} m: "
                     "R = (4 u_h/2 - u_h)/3, cubic splines on a 5e-5 s axis", f"receiver {RECEIVER}"])
        return dict(id=rid, trace=R, file=repo_relative(rdir / "richardson.csv"))

    # -- evaluate
    def evaluate(self, case, method, h, e_hat, meas, new_run, ref, alt_ref):
        out = self.work / case / run_name(method, h, e_hat)
        rpath = out / "result.json"
        ref_id = ref["id"] if ref else "pending"
        if rpath.exists() and not new_run:
            old = json.loads(rpath.read_text())
            if old.get("reference") == ref_id:
                return old, False
        res = dict(case=case, method=method, e_hat=e_hat, spacing_m=h,
                   ppw=S_WAVELENGTH_M / h, status="failed", reference=ref_id)
        summary = {}
        if (out / "summary.json").exists():
            try:
                summary = hio.read_summary(out)
            except json.JSONDecodeError:
                summary = {}
        if meas["returncode"] == 0 and summary.get("status") == "completed":
            res["status"] = "completed"
        ws = summary.get("wall_seconds", {})
        loop = ws.get("time_loop")
        res.update(n_points=summary.get("n_points"), n_steps=summary.get("n_steps"),
                   dt_s=summary.get("dt"), courant=summary.get("courant"),
                   wall_s=meas["wall_s"],
                   setup_s=meas["wall_s"] - loop if loop is not None else None,
                   loop_s=loop, summary_total_s=ws.get("total"),
                   summary_wall_s=ws, peak_rss_mb=meas["peak_rss_mb"], cpu_s=meas["cpu_s"],
                   memory_model_mb=(summary["memory_bytes"] / 2 ** 20) if "memory_bytes" in summary else None,
                   points_per_s_wavelength=summary.get("points_per_s_wavelength"),
                   energy_drift=summary.get("energy_drift"),
                   misfit=None, misfit_vx=None, misfit_vy=None, misfit_window_s=list(CASES[case]["window"]))
        csv = out / "seismograms" / f"{RECEIVER}.csv"
        if res["status"] == "completed" and ref is not None and csv.exists():
            trace = read_trace(csv)
            res.update(misfits(trace, ref["trace"], CASES[case]["window"]))
            if alt_ref is not None:
                res["misfit_vs_fem_finest"] = misfits(trace, alt_ref["trace"], CASES[case]["window"])["misfit"]
                res["fem_finest"] = alt_ref["id"]
        if res["status"] != "completed":
            err = summary.get("error")
            if not err and (out / "driver.log").exists():
                lines = (out / "driver.log").read_text().strip().splitlines()
                err = lines[-1] if lines else ""
            res["error"] = err
        res.update(date=meas["date"], load_avg_1min=meas["load_avg_1min"],
                   returncode=meas["returncode"], run_dir=repo_relative(out),
                   command=meas["command"] if isinstance(meas["command"], str)
                   else recorded_command(meas["command"]), **self.static)
        write_json(rpath, res)
        return res, True

    def emit(self, res):
        with open(self.work / "results.jsonl", "a") as f:
            f.write(json.dumps(res) + "\n")
        print(json.dumps(res), flush=True)

    def collect(self, case):
        """the results already in WORK for a case that is not run now (for the report)."""
        c = CASES[case]
        if c["reference"] == "fem_richardson":
            ref = self.richardson_reference(case)
        else:
            ref = self.exact_reference(case, c["reference"] == "exact_half_space", may_run=False)
        results = []
        for r in self.plan(case, quiet=True):
            p = self.work / case / run_name(*r) / "result.json"
            if p.exists():
                results.append(json.loads(p.read_text()))
        if not results:
            return None
        return dict(case=case, results=results, reference=ref["id"] if ref else "pending",
                    reference_file=ref["file"] if ref else None, checks=self.reference_checks(case, ref))

    # -- one case
    def case(self, case):
        c = CASES[case]
        runs = self.plan(case)
        if self.args.dry_run:
            return self.dry_run(case, runs)
        (self.work / case).mkdir(parents=True, exist_ok=True)
        ref = alt = None
        if c["reference"] == "exact":
            ref = self.exact_reference(case, half_space=False)
        elif c["reference"] == "exact_half_space":
            ref = self.exact_reference(case, half_space=True)
        else:  # the FEM pair first
            fresh = False
            for r in runs:
                if r[0] == "fem" and any(abs(r[1] - h) < 1e-12 for h in (self.ref_h, self.ref_h / 2)):
                    _, new = self.simulate(case, *r)
                    fresh = fresh or new
            ref = self.richardson_reference(case)
            if ref is None:
                log(f"{case}: the FEM reference runs failed: misfits left empty")
            finest = self.work / case / run_name("fem", self.ref_h / 2) / "seismograms" / f"{RECEIVER}.csv"
            if finest.exists():
                alt = dict(id=f"fem_h{self.ref_h / 2:g}", trace=on_axis(read_trace(finest), ref_axis(c["window"])))
        results = []
        for r in runs:
            meas, new = self.simulate(case, *r)
            res, changed = self.evaluate(case, *r, meas, new, ref, alt)
            if changed:
                self.emit(res)
            else:
                log(f"{case}: {run_name(*r)}: result exists (misfit "
                    f"{'-' if res.get('misfit') is None else '%.4f' % res['misfit']}), skipped")
            if res["status"] != "completed":
                self.failed.append(f"{case}/{run_name(*r)}: {res.get('error', '')}")
            results.append(res)
        checks = self.reference_checks(case, ref)
        return dict(case=case, results=results, reference=ref["id"] if ref else "pending",
                    reference_file=ref["file"] if ref else None, checks=checks)

    def reference_checks(self, case, ref):
        """Richardson vs exact (cases with an exact solution) and the spreads between the finest
        HPM run, the finest FEM run and the Richardson trace."""
        c = CASES[case]
        w = c["window"]
        axis = ref_axis(w)
        traces = {}
        R = self.richardson_reference(case) if c["reference"] != "fem_richardson" else ref
        if R is not None:
            traces[R["id"]] = R["trace"]
        fem_fine = self.work / case / run_name("fem", self.ref_h / 2) / "seismograms" / f"{RECEIVER}.csv"
        if fem_fine.exists():
            traces[f"fem_h{self.ref_h / 2:g}"] = on_axis(read_trace(fem_fine), axis)
        hpm = [(h, self.work / case / run_name("hpm", h, 0.5) / "seismograms" / f"{RECEIVER}.csv")
               for h in self.hpm_sp.get(0.5, [])]
        hpm = [x for x in hpm if x[1].exists()]
        if hpm:
            h, p = min(hpm)
            traces[f"hpm_E0.5_h{h:g}"] = on_axis(read_trace(p), axis)
        if ref is not None and ref["id"].startswith("exact"):
            traces[ref["id"]] = ref["trace"]
        names = list(traces)
        pairs = []
        for i, a in enumerate(names):
            for b in names[i + 1:]:
                # the second one is the reference of the pair: exact > Richardson > FEM > HPM
                rank = lambda n: (0 if n.startswith("exact") else 1 if "richardson" in n
                                  else 2 if n.startswith("fem") else 3)
                x, y = (a, b) if rank(a) > rank(b) else (b, a)
                m = misfits(traces[x], traces[y], w)
                pairs.append(dict(trace=x, reference=y, misfit=m["misfit"], misfit_vx=m["misfit_vx"],
                                  misfit_vy=m["misfit_vy"]))
        return pairs

    # -- dry run
    def dry_run(self, case, runs):
        done = []
        for p in self.work.glob("*/*/result.json"):
            r = json.loads(p.read_text())
            if r.get("status") == "completed" and r.get("loop_s"):
                done.append(r)
        total = 0.0
        print(f"# {case}: {len(runs)} runs")
        for r in runs:
            m, h, e = r
            d = self.work / case / run_name(m, h, e) / "result.json"
            have = json.loads(d.read_text()) if d.exists() else None
            est = None
            same = [x for x in done if x["case"] == case and x["method"] == m and x.get("e_hat") == e] or \
                [x for x in done if x["case"] == case and x["method"] == m]
            if have and have.get("status") == "completed":
                est, how = have["wall_s"], "measured"
            elif same:   # scaled from the finest run of the same kind
                b = min(same, key=lambda x: x["spacing_m"])
                s = b["spacing_m"] / h
                est = b["loop_s"] * s ** 3 + b["setup_s"] * s ** 2
                how = f"scaled from {run_name(b['method'], b['spacing_m'], b.get('e_hat'))}"
            total += est or 0.0
            print(f"{case:10s} {run_name(m, h, e):18s} "
                  f"{'?' if est is None else '%9.1f s' % est}  {how if est is not None else 'no run to scale from'}")
            print("   " + " ".join(self.command(case, m, h, e, self.work / case / run_name(m, h, e))))
        print(f"# {case}: estimated {total:.0f} s = {total / 3600:.2f} h")
        return dict(case=case, estimate_s=total)


# ---------------------------------------------------------------- report
STYLE = {
    "HPM 0.25E": dict(color="tab:cyan", marker="o", ls="-"),
    "HPM 0.5E": dict(color="tab:blue", marker="o", ls="-"),
    "HPM 1E": dict(color="tab:purple", marker="o", ls="-"),
    "HPM 0.5E conforming": dict(color="navy", marker="*", ls="-"),
    "HPM 0.5E quadratic weight": dict(color="black", marker="v", ls="-"),
    "HPM 0.5E fitted": dict(color="tab:brown", marker="P", ls="-"),
    "HPM 0.5E fitted, quadratic weight": dict(color="magenta", marker="X", ls="-"),
    "FDM-2": dict(color="tab:orange", marker="s", ls="--"),
    "FDM-4": dict(color="tab:red", marker="^", ls="--"),
    "FEM": dict(color="tab:green", marker="D", ls="-."),
}


def series(results):
    out = {}
    for r in results:
        if r.get("status") == "completed" and r.get("misfit") is not None:
            out.setdefault(series_label(r["method"], r.get("e_hat")), []).append(r)
    for k in out:
        out[k].sort(key=lambda r: -r["spacing_m"])
    return {k: out[k] for k in STYLE if k in out}


def plot_case(study, cr, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.ticker import FuncFormatter
    ser = series(cr["results"])
    richardson_case = CASES[cr["case"]]["reference"] == "fem_richardson"

    def in_ref(r):
        return richardson_case and r["method"] == "fem" and any(
            abs(r["spacing_m"] - h) < 1e-12 for h in (study.ref_h, study.ref_h / 2))
    fig, axes = plt.subplots(1, 2, figsize=(13, 5.6), sharey=True)
    for ax, key, xlabel in ((axes[0], "wall_s", "wall time of the run (s, whole process)"),
                            (axes[1], "loop_s", "time loop only (s, without set-up)")):
        for name, rs in ser.items():
            x = [r[key] for r in rs]
            y = [100 * r["misfit"] for r in rs]
            ax.plot(x, y, label=name, ms=5, lw=1.3, **STYLE[name])
            for r, xi, yi in zip(rs, x, y):
                star = "*" if in_ref(r) else ""
                ax.annotate(f"{r['spacing_m']:g}{star}", (xi, yi), textcoords="offset points",
                            xytext=(4, 3), fontsize=7, color=STYLE[name]["color"])
        for t in TARGETS:
            ax.axhline(100 * t, color="0.4", ls=":", lw=1)
            ax.annotate(f"{100 * t:g} %", (0.0, 100 * t), xycoords=("axes fraction", "data"),
                        xytext=(3, 2), textcoords="offset points", ha="left", fontsize=8, color="0.3")
        ax.margins(x=0.06)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.xaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
        ax.xaxis.set_minor_formatter(FuncFormatter(
            lambda v, _: f"{v:g}" if round(v / 10 ** math.floor(math.log10(v) + 1e-9)) in (2, 5) else ""))
        ax.yaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
        ax.tick_params(axis="x", which="minor", labelsize=8)
        ax.set_xlabel(xlabel)
        ax.grid(True, which="both", alpha=0.25)
    ys = [100 * r["misfit"] for rs in ser.values() for r in rs]
    if ys:
        axes[0].set_ylim(min(0.5, min(ys) / 1.6), max(10.0, max(ys) * 1.6))
    axes[0].set_ylabel("misfit (relative L2 of vx and vy, %)")
    handles, labels = axes[0].get_legend_handles_labels()
    if handles:
        fig.legend(handles, labels, loc="lower center", ncol=len(labels), fontsize=9, frameon=False)
    rid = cr["reference"]
    rtext = REF_TEXT.get(rid) or (f"the FEM Richardson extrapolation of h = {study.ref_h:g} m and "
                                  f"{study.ref_h / 2:g} m" if rid.startswith("fem_richardson") else rid)
    fig.suptitle(f"{CASES[cr['case']]['title']}: misfit against {rtext}"
                 f"\n(labels: spacing in m; {study.static['threads']} threads, {study.static['mode']} mode)",
                 fontsize=11)
    if richardson_case:
        axes[1].text(0.99, 0.99, "* FEM run that is part of the reference", transform=axes[1].transAxes,
                     ha="right", va="top", fontsize=8, color="tab:green")
    if not ser:
        for ax in axes:
            ax.text(0.5, 0.5, "no misfits (reference pending)", transform=ax.transAxes, ha="center")
    fig.tight_layout(rect=(0, 0.05, 1, 1))
    fig.savefig(path, dpi=110)
    plt.close(fig)


def interp_time(rs, target):
    """log-log interpolation of wall time between the last run above and the first at or below
    the target (runs in order of decreasing spacing)."""
    for a, b in zip(rs, rs[1:]):
        if a["misfit"] > target >= b["misfit"]:
            la, lb = math.log(a["misfit"]), math.log(b["misfit"])
            f = (math.log(target) - la) / (lb - la)
            return math.exp(math.log(a["wall_s"]) + f * (math.log(b["wall_s"]) - math.log(a["wall_s"]))), a, b
    return None


def fmt_pct(x):
    return "–" if x is None else f"{100 * x:.2f} %"


def write_report(study, case_results, path):
    st = study.static
    L = ["# Time against error: HPM, FDM-2, FDM-4, FEM", "",
         f"Written by `bench/time_vs_error/run_study.py` ({st['mode']} mode), "
         f"{datetime.datetime.now(datetime.timezone.utc).strftime('%Y-%m-%d %H:%M UTC')}.  ",
         f"hpmseis: `{st['hpmseis']}` ({st['hpmseis_version']}, built {st['hpmseis_mtime']}; paths "
         f"relative to the repository); "
         f"checkout {st['git_commit']}{' (with local changes)' if st['git_dirty'] else ''}.  ",
         f"Machine: {st['machine']['cpu_model']}, {st['machine']['nproc']} cores; every run with "
         f"--threads {st['threads']}, OMP_WAIT_POLICY={st['omp_wait_policy']}, one run at a time.  ",
         "Wall time = the whole `hpmseis run` process (start-up, set-up, time loop, output); "
         "set-up = wall time - the time loop of summary.json. Misfit = relative L2 of vx and vy "
         "together on the window, against the case's reference, the run interpolated onto the "
         "reference's 5e-5 s samples (cubic spline). ppw = 18.5 m / spacing (points per minimum S "
         "wavelength, vs / 2.5 f0).", ""]
    loads = [r["load_avg_1min"] for cr in case_results for r in cr["results"] if r.get("load_avg_1min") is not None]
    if loads and max(loads) > 0.5 * st["machine"]["nproc"]:
        L += [f"**Shared machine**: the 1-minute load average before the runs ranged "
              f"{min(loads):.2f}-{max(loads):.2f} on {st['machine']['nproc']} cores; times measured "
              f"under load are longer than on an idle machine (column 'load').", ""]
    for cr in case_results:
        case = cr["case"]
        L += [f"## {CASES[case]['title']}", "",
              f"Scene `bench/time_vs_error/{CASES[case]['scene']}`, window {CASES[case]['window'][0]:g}-"
              f"{CASES[case]['window'][1]:g} s, reference **{cr['reference']}**"
              + (f" (`{cr['reference_file']}`)" if cr["reference_file"] else
                 " — the exact solution is not available yet: misfits pending") + ".", "",
              f"![{case}]({case}_time_vs_error.png)", ""]
        ser = series(cr["results"])
        if ser:
            L += ["Fastest run at or below the target (wall time, spacing, share of set-up):", "",
                  "| method | " + " | ".join(f"{100 * t:g} %" for t in TARGETS) + " |",
                  "|---|" + "---|" * len(TARGETS)]
            for name, rs in ser.items():
                cells = []
                for t in TARGETS:
                    ok = [r for r in rs if r["misfit"] <= t]
                    if ok:
                        b = min(ok, key=lambda r: r["wall_s"])
                        cells.append(f"{b['wall_s']:.2f} s (h = {b['spacing_m']:g} m, set-up "
                                     f"{100 * b['setup_s'] / b['wall_s']:.0f} %)")
                    else:
                        b = min(rs, key=lambda r: r["misfit"])
                        cells.append(f"not reached (best {100 * b['misfit']:.2f} % in {b['wall_s']:.2f} s)")
                L.append(f"| {name} | " + " | ".join(cells) + " |")
            L += ["", "Interpolated estimate (log-log in misfit and wall time between the two "
                  "runs that bracket the target; **interpolated, not measured**):", "",
                  "| method | " + " | ".join(f"{100 * t:g} %" for t in TARGETS) + " |",
                  "|---|" + "---|" * len(TARGETS)]
            for name, rs in ser.items():
                cells = []
                for t in TARGETS:
                    it = interp_time(rs, t)
                    cells.append("–" if it is None else
                                 f"≈ {it[0]:.2f} s (between h = {it[1]['spacing_m']:g} and {it[2]['spacing_m']:g} m)")
                L.append(f"| {name} | " + " | ".join(cells) + " |")
            L.append("")
        L += ["All runs:", "",
              "| method | spacing (m) | ppw | points | steps | wall (s) | set-up (s) | loop (s) | "
              "peak RSS (MB) | misfit | vx | vy | load |",
              "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
        order = {k: i for i, k in enumerate(STYLE)}
        rows = sorted(cr["results"], key=lambda r: (order.get(series_label(r["method"], r.get("e_hat")), 9),
                                                    -r["spacing_m"]))
        for r in rows:
            name = series_label(r["method"], r.get("e_hat"))
            if r["status"] != "completed":
                L.append(f"| {name} | {r['spacing_m']:g} | {r['ppw']:.1f} | | | {r['wall_s']:.2f} | | | | "
                         f"FAILED: {str(r.get('error', '')).replace('|', '/')[:120]} | | | |")
                continue
            L.append(f"| {name} | {r['spacing_m']:g} | {r['ppw']:.1f} | {r['n_points']} | {r['n_steps']} | "
                     f"{r['wall_s']:.2f} | {r['setup_s']:.2f} | {r['loop_s']:.2f} | {r['peak_rss_mb']:.0f} | "
                     f"{fmt_pct(r['misfit'])} | {fmt_pct(r['misfit_vx'])} | {fmt_pct(r['misfit_vy'])} | "
                     f"{r['load_avg_1min']:.1f} |")
        L.append("")
        if cr["checks"]:
            L += ["Reference checks (relative L2 of vx, vy on the window; the second trace is the "
                  "reference of the pair):", "",
                  "| trace | against | misfit | vx | vy |", "|---|---|---|---|---|"]
            for p in cr["checks"]:
                L.append(f"| {p['trace']} | {p['reference']} | {fmt_pct(p['misfit'])} | "
                         f"{fmt_pct(p['misfit_vx'])} | {fmt_pct(p['misfit_vy'])} |")
            L.append("")
        if CASES[case]["reference"] == "fem_richardson":
            L += [f"The FEM runs at {study.ref_h:g} m and {study.ref_h / 2:g} m make up the reference "
                  "itself, so their misfits here measure only the Richardson correction, not their "
                  "error.", ""]
    path.write_text("\n".join(L) + "\n")


# ---------------------------------------------------------------- main
def parse_args(argv):
    p = argparse.ArgumentParser(
        prog="run_study.py", description=__doc__.split("\n")[0],
        formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__.split("\n", 5)[5])
    p.add_argument("--build", default=os.environ.get("HPMSEIS_BUILD", str(REPO / "build")),
                   help="build folder with cli/hpmseis (default $HPMSEIS_BUILD, else <repo>/build)")
    p.add_argument("--work", help="work folder (default <repo>/out/bench_time_vs_error[_quick])")
    p.add_argument("--quick", action="store_true", help="a few coarse runs only, for testing")
    p.add_argument("--cases", default=",".join(CASES), help=f"comma-separated, of {','.join(CASES)}")
    p.add_argument("--force", action="store_true", help="rerun runs whose results exist")
    p.add_argument("--dry-run", action="store_true", help="list the runs and a time estimate")
    p.add_argument("--threads", type=int, default=THREADS, help=f"OpenMP threads per run (default {THREADS})")
    p.add_argument("--exact-bin", help="hpmseis binary for the `exact` references (default: the --build one)")
    p.add_argument("--half-space-flag", default="--half-space",
                   help="flag of `hpmseis exact` for the Lamb solution (default --half-space)")
    p.add_argument("--ref-h", type=float, help=f"FEM-Richardson pair h, h/2 (default {REF_H:g}, quick {QUICK_REF_H:g})")
    a = p.parse_args(argv)
    cases = [c.strip() for c in a.cases.split(",") if c.strip()]
    bad = [c for c in cases if c not in CASES]
    if bad or not cases:
        p.error(f"unknown case(s) {', '.join(map(repr, bad)) or '(none given)'}; known: {', '.join(CASES)}")
    a.cases = cases
    if a.threads < 1:
        p.error("--threads must be at least 1")
    if a.ref_h is not None and not a.ref_h > 0:
        p.error("--ref-h must be positive")
    if a.work is None:
        a.work = str(REPO / "out" / ("bench_time_vs_error_quick" if a.quick else "bench_time_vs_error"))
    return a


def main(argv):
    args = parse_args(argv)
    try:
        study = Study(args)
        Path(args.work).mkdir(parents=True, exist_ok=True)
    except BadInput as e:
        print(f"run_study.py: error: {e}", file=sys.stderr)
        return 2
    except OSError as e:
        print(f"run_study.py: error: work folder '{args.work}': {e.strerror}", file=sys.stderr)
        return 2
    t0 = time.perf_counter()
    case_results = [study.case(c) for c in args.cases]
    if args.dry_run:
        tot = sum(c["estimate_s"] for c in case_results)
        print(f"# total estimated {tot:.0f} s = {tot / 3600:.2f} h")
        return 0
    work = Path(args.work)
    # the report covers every case with results in WORK, also those not run this time
    done = {cr["case"]: cr for cr in case_results}
    case_results = [done[c] if c in done else study.collect(c) for c in CASES]
    case_results = [cr for cr in case_results if cr is not None]
    for cr in case_results:
        png = work / f"{cr['case']}_time_vs_error.png"
        plot_case(study, cr, png)
        log(f"figure {png}")
    write_report(study, case_results, work / "time_to_accuracy.md")
    write_json(work / "references.json", {cr["case"]: dict(reference=cr["reference"], checks=cr["checks"])
                                          for cr in case_results})
    log(f"report {work / 'time_to_accuracy.md'}; {time.perf_counter() - t0:.0f} s")
    if study.failed:
        log("failed runs:\n  " + "\n  ".join(study.failed))
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
