"""``windpath plan`` timed as users run it: a whole process, start-up and imports included.

For each grid size a projected NetCDF wind file (x/y in metres, one cell = one file point) and a
time-objective mission (σ of speed 1 m/s, σ of direction 10°, start and goal near opposite
corners) are written; ``windpath plan MISSION --out DIR`` then runs as a child process: once
untimed (so that numba's compile cache and the OS file cache are warm), then N timed runs.

    python benchmarks/plan_process.py                    # 121², 256², 1024²; median of 3 runs
    python benchmarks/plan_process.py --runs 5 --large   # adds 4096² (several GB of MDP)
    python benchmarks/plan_process.py --sizes 121 --runs 1
    python benchmarks/plan_process.py --profile          # where the time of a 121² plan goes

Wall seconds are the median over the timed runs, CPU seconds the child's user + system time
(all its threads; on a shared, busy machine the wall time mostly measures the other load, the
CPU time much less).  Peak memory is the child's VmHWM, its own peak resident set, read from
/proc/<pid>/status while it runs; ``ru_maxrss`` is not used, since a child's counts from the
peak of the process that forked it.  The stage split (build, solve, ...) is report.json's.
``--profile`` runs the 121² plan through the command line in a child that times its imports
and its load / plan / write steps (found by name, see STAGES), beside the bare interpreter
and the whole ``windpath plan`` process.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from machine import speed_index_s, speed_note  # noqa: E402  (benchmarks/ is this script's folder)

HERE = Path(__file__).resolve().parent
SRC = HERE.parent / "src"
DEFAULT_SIZES = (121, 256, 1024)
LARGE_SIZE = 4096
CELL_M = 1000.0
SIGMA_SPEED_MPS = 1.0
SIGMA_DIRECTION_DEG = 10.0
#: rows of the wind file computed and written at a time (keeps a 4096² file's generation light)
ROW_BLOCK = 256
#: the wind file's projection: equal-area, centred on south-east Queensland
CRS_PROJ4 = "+proj=laea +lat_0=-27.5 +lon_0=153.0 +datum=WGS84 +units=m +no_defs"

MISSION = """\
# {n} x {n} time-objective benchmark mission (written by benchmarks/plan_process.py)
[wind]
file = "{wind}"
u = "u"
v = "v"
sigma_speed_mps = {sigma_speed}
sigma_direction_deg = {sigma_direction}

[vehicle]
preset = "paper"

[mission]
name = "bench-{n}"
start = {{ x_m = {start}, y_m = {start} }}
goal = {{ x_m = {goal}, y_m = {goal} }}

[planner]
objective = "time"
cell_size_m = {cell}
margin_m = {margin}
"""


# ---- the problem ------------------------------------------------------------------------------
def wind_rows(n: int, rows: slice) -> tuple[np.ndarray, np.ndarray]:
    """u, v (m/s, float32) of the benchmark field on ``rows`` of an n x n grid.

    A 6 m/s head wind along the start–goal diagonal, weakening away from it, a vortex of
    8 m/s peak south-east of the diagonal and a meander: the fastest route leaves the
    diagonal, so the solver has structure to resolve.
    """
    y = (np.arange(n)[rows, None] + 0.5) / n  # 0..1 south to north, (rows, 1)
    x = (np.arange(n)[None, :] + 0.5) / n  # 0..1 west to east, (1, n)
    off_diagonal = (x - y) / np.sqrt(2.0)
    head = -6.0 / np.sqrt(2.0) * np.exp(-((off_diagonal / 0.25) ** 2))
    u = head + 1.5 * np.sin(2.0 * np.pi * (x + 0.3 * y))
    v = head + 1.5 * np.cos(2.0 * np.pi * (y - 0.2 * x))
    dx, dy = x - 0.62, y - 0.38
    swirl = 8.0 * np.exp(-(dx * dx + dy * dy) / 0.02) / 0.14  # solid-body core, peak ~8 m/s
    u = u - swirl * dy
    v = v + swirl * dx
    return u.astype(np.float32), v.astype(np.float32)


def axis_m(n: int) -> np.ndarray:
    """x (and y) of the file's points, metres: CELL_M apart, centred on the projection's origin."""
    return (np.arange(n, dtype=np.float64) - n // 2) * CELL_M


def write_wind_file(path: Path, n: int) -> Path:
    """An n x n projected NetCDF wind file at CELL_M spacing, written in blocks of rows.

    The grid carries a CF grid mapping (CRS_PROJ4 as WKT), so the plan gets longitudes and
    latitudes and writes every file (mission.plan, map.html, ...), as a user's projected
    forecast does.
    """
    import netCDF4
    import pyproj

    axis = axis_m(n)
    with netCDF4.Dataset(path, "w", format="NETCDF4") as ds:
        crs = ds.createVariable("crs", "i4")
        crs.crs_wkt = pyproj.CRS.from_proj4(CRS_PROJ4).to_wkt()
        ds.createDimension("y", n)
        ds.createDimension("x", n)
        for name, values in (("y", axis), ("x", axis)):
            var = ds.createVariable(name, "f8", (name,))
            var.standard_name = f"projection_{name}_coordinate"
            var.units = "m"
            var[:] = values
        u = ds.createVariable("u", "f4", ("y", "x"))
        v = ds.createVariable("v", "f4", ("y", "x"))
        for var, std in ((u, "eastward_wind"), (v, "northward_wind")):
            var.standard_name, var.units, var.grid_mapping = std, "m s-1", "crs"
        for r0 in range(0, n, ROW_BLOCK):
            rows = slice(r0, min(r0 + ROW_BLOCK, n))
            u[rows, :], v[rows, :] = wind_rows(n, rows)
    return path


def write_problem(folder: Path, n: int) -> Path:
    """Wind file and mission for an n x n plan in ``folder``; returns the mission's path.

    Start and goal sit two cells in from opposite corners with a two-cell margin, so the
    planning grid is exactly the file's n x n points.
    """
    folder.mkdir(parents=True, exist_ok=True)
    wind = write_wind_file(folder / f"wind_{n}.nc", n)
    mission = folder / f"mission_{n}.toml"
    mission.write_text(
        MISSION.format(
            n=n, wind=wind.name, sigma_speed=SIGMA_SPEED_MPS, sigma_direction=SIGMA_DIRECTION_DEG,
            start=axis_m(n)[2], goal=axis_m(n)[n - 3], cell=CELL_M, margin=2 * CELL_M,
        ),
        encoding="utf-8",
    )
    return mission


# ---- running the command ----------------------------------------------------------------------
def child_env(src: Path = SRC) -> dict:
    """This environment for a timed ``windpath`` child, as on a user's machine: this source tree
    (or ``src``, another checkout's) first on the path, and Python's bytecode cache on
    (``PYTHONDONTWRITEBYTECODE``, set in some containers, would have every run compile windpath's
    modules again: 0.3 s of a 121² plan)."""
    env = dict(os.environ)
    env.pop("PYTHONDONTWRITEBYTECODE", None)
    env["PYTHONPATH"] = os.pathsep.join([str(src), *filter(None, [env.get("PYTHONPATH")])])
    return env


def windpath_command() -> list[str]:
    """The ``windpath`` console script beside this interpreter, else ``python -m windpath.cli.main``."""
    script = Path(sys.executable).with_name("windpath")
    if script.exists():
        return [str(script)]
    return [sys.executable, "-m", "windpath.cli.main"]


def run_windpath(args: list[str], src: Path = SRC) -> float:
    """Wall seconds of one ``windpath ARGS`` process of the source tree ``src``; RuntimeError
    with the end of its stderr if it fails."""
    began = time.perf_counter()
    done = subprocess.run([*windpath_command(), *args], capture_output=True, text=True, check=False, env=child_env(src))
    wall = time.perf_counter() - began
    if done.returncode != 0:
        raise RuntimeError(f"windpath {args[0]} failed ({done.returncode}): {done.stderr.strip()[-500:]}")
    return wall


def _vm_hwm_mb(pid: int) -> float | None:
    try:
        with open(f"/proc/{pid}/status", encoding="ascii") as fh:
            for line in fh:
                if line.startswith("VmHWM:"):
                    return int(line.split()[1]) / 1024.0
    except OSError:
        return None
    return None


def run_plan(mission: Path, out_dir: Path, *, poll_s: float = 0.01, timeout_s: float = 3600.0, src: Path = SRC) -> dict:
    """Run ``windpath plan`` once (of the source tree ``src``): wall seconds, the child's CPU
    seconds and peak resident memory (MB), and its report.json.

    The child is polled with ``wait4(WNOHANG)``, reading its VmHWM before each poll; VmHWM only
    grows, so the last value read is its peak to within the final ``poll_s`` (the files are
    written after the solve, so the peak is not in the last milliseconds).  ``wait4`` gives the
    child's own CPU time; its ``ru_maxrss`` is not used, since it counts from the parent's peak.
    """
    if out_dir.exists():
        shutil.rmtree(out_dir)
    cmd = [*windpath_command(), "plan", str(mission), "--out", str(out_dir), "--quiet"]
    with tempfile.TemporaryFile() as err:
        started = time.perf_counter()
        child = subprocess.Popen(cmd, env=child_env(src), stdout=subprocess.DEVNULL, stderr=err)
        peak = 0.0
        while True:
            hwm = _vm_hwm_mb(child.pid)  # a zombie's status has no VmHWM: keep the last value
            if hwm is not None:
                peak = max(peak, hwm)
            pid, status, usage = os.wait4(child.pid, os.WNOHANG)
            if pid:
                break
            if time.perf_counter() - started > timeout_s:
                child.kill()
            time.sleep(poll_s)
        wall = time.perf_counter() - started
        child.returncode = os.waitstatus_to_exitcode(status)  # reaped here, not by Popen
        err.seek(0)
        stderr = err.read().decode(errors="replace")
    if child.returncode != 0:
        lines = stderr.strip().splitlines()
        return {"error": lines[-1] if lines else f"exit {child.returncode}", "wall_s": wall}
    return {
        "wall_s": wall,
        "cpu_s": usage.ru_utime + usage.ru_stime,
        "peak_rss_mb": peak,
        "report": json.loads((out_dir / "report.json").read_text(encoding="utf-8")),
    }


#: keys of report.json that are not stage timings although they end in _s
_NOT_STAGES = ("time_s", "path_time_s", "grid_path_time_s", "straight_line_time_s")


def stage_seconds(report: dict) -> dict:
    """{stage_s: seconds} of the stages the report times, wherever it keeps them: top-level
    keys such as ``build_s`` / ``solve_s``, or the entries of a table such as
    ``timings_s = {"build": ..., "solve": ...}``; flight times (``path_time_s``) are not stages."""
    found: dict = {}
    for key, value in report.items():
        if isinstance(value, dict) and key.endswith("_s") and key not in ("route_stage_times_s",):
            for stage, seconds in value.items():
                if isinstance(seconds, (int, float)) and not isinstance(seconds, bool):
                    found.setdefault(f"{stage}_s", float(seconds))
        elif (isinstance(value, (int, float)) and not isinstance(value, bool) and key.endswith("_s")
              and key not in _NOT_STAGES and any(word in key for word in ("build", "solve", "walk", "route"))):
            found.setdefault(key, float(value))
    return found


def bench_size(n: int, runs: int, workdir: Path) -> dict:
    """Median wall time and peak memory of ``windpath plan`` on the n x n problem."""
    t0 = time.perf_counter()
    mission = write_problem(workdir / f"n{n}", n)
    generate_s = time.perf_counter() - t0
    out_dir = workdir / f"n{n}" / "out"
    warm = run_plan(mission, out_dir)  # untimed: fills numba's cache and the OS file cache
    if "error" in warm:
        return {"n": n, "error": warm["error"]}
    results = [run_plan(mission, out_dir) for _ in range(runs)]
    errors = [r["error"] for r in results if "error" in r]
    if errors:
        return {"n": n, "error": errors[0]}
    walls = [r["wall_s"] for r in results]
    seconds = stage_seconds(results[-1]["report"])
    return {
        "n": n,
        "runs": runs,
        "generate_s": generate_s,
        "wall_s": statistics.median(walls),
        "wall_min_s": min(walls),
        "cpu_s": statistics.median(r["cpu_s"] for r in results),
        "peak_rss_mb": max(r["peak_rss_mb"] for r in results),
        "stages": seconds,
    }


def table(rows: list[dict]) -> str:
    """The markdown table of :func:`bench_size` rows."""
    keys = list(dict.fromkeys(k for r in rows for k in r.get("stages", {})))
    head = ["grid", "wall s (median)", "wall s (min)", "CPU s (median)", "peak RSS MB", *keys]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in rows:
        if "error" in r:
            lines.append(f"| {r['n']}² | {r['error']} |" + " |" * (len(head) - 2))
            continue
        cells = [f"{r['n']}²", f"{r['wall_s']:.2f}", f"{r['wall_min_s']:.2f}", f"{r['cpu_s']:.2f}", f"{r['peak_rss_mb']:.0f}"]
        cells += [f"{r['stages'][k]:.3f}" if k in r["stages"] else "-" for k in keys]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


# ---- the breakdown ----------------------------------------------------------------------------
#: (stage, modules that define it, function names): the steps ``windpath plan`` calls
STAGES = (
    ("load", ("windpath.inputs.mission",), ("load_mission",)),
    ("plan", ("windpath.workflows.mission",), ("plan_mission",)),
    ("write", ("windpath.outputs.plan_files",), ("write_plan_files",)),
)


def profile_child(mission: str, out_dir: str) -> dict:
    """In this process: run ``windpath plan`` through the command line with its load, plan and
    write steps wrapped in timers; {stage: (wall s, CPU s)}.

    The steps are found by name in their modules and replaced wherever a loaded windpath module
    holds them, so the command runs exactly as the ``windpath`` script runs it.
    """
    import importlib  # this child times its imports: windpath is imported below, on purpose

    clock = {"start": (time.perf_counter(), time.process_time())}
    import windpath.cli.main as command_line

    run = getattr(command_line, "run", command_line.main)  # main(argv) returns where run is absent

    importlib.import_module("windpath.cli.plan")
    originals = {}
    for stage, modules, names in STAGES:
        for module_name in modules:
            try:
                module = importlib.import_module(module_name)
            except ImportError:
                continue
            for name in names:
                if callable(getattr(module, name, None)):
                    originals[stage] = getattr(module, name)
                    break
            if stage in originals:
                break
    clock["import"] = (time.perf_counter(), time.process_time())
    spent = {stage: [0.0, 0.0] for stage in originals}

    def timed(stage, fn):
        def wrapper(*args, **kwargs):
            w, c = time.perf_counter(), time.process_time()
            try:
                return fn(*args, **kwargs)
            finally:
                spent[stage][0] += time.perf_counter() - w
                spent[stage][1] += time.process_time() - c

        return wrapper

    wrappers = {id(fn): timed(stage, fn) for stage, fn in originals.items()}
    for module in [m for name, m in sys.modules.items() if name.startswith("windpath") and m is not None]:
        for attr, value in list(vars(module).items()):
            if id(value) in wrappers and value in originals.values():
                setattr(module, attr, wrappers[id(value)])
    status = run(["plan", mission, "--out", out_dir, "--quiet"])
    if status != 0:
        raise SystemExit(f"windpath plan failed with status {status}")
    end = (time.perf_counter(), time.process_time())
    out = {"import": tuple(b - a for a, b in zip(clock["start"], clock["import"]))}
    out.update({stage: tuple(values) for stage, values in spent.items()})
    total = tuple(b - a for a, b in zip(clock["import"], end))
    out["other (command line, staging)"] = tuple(t - sum(v[i] for v in spent.values()) for i, t in enumerate(total))
    return out


def _cpu_s(usage_before, usage_after) -> float:
    return (usage_after.ru_utime - usage_before.ru_utime) + (usage_after.ru_stime - usage_before.ru_stime)


def profile(workdir: Path, n: int = 121, runs: int = 3) -> dict:
    """Median (wall, CPU) seconds of the import / load / plan / write stages of an n x n plan,
    each run a fresh process, beside the bare interpreter and the whole ``windpath plan``.

    CPU seconds (user + system, all threads) are shown because on a shared machine the wall
    time mostly measures the other load; numba's parallel kernels add CPU on every core.
    """
    mission = write_problem(workdir / f"n{n}", n)
    out_dir = workdir / f"n{n}" / "profile_out"
    child = [sys.executable, str(Path(__file__).resolve()), "--profile-child", str(mission), str(out_dir)]
    plan_cmd = [*windpath_command(), "plan", str(mission), "--out", str(out_dir), "--quiet"]
    samples: dict[str, list] = {}

    def timed(cmd) -> tuple[float, float, str]:
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        t0 = time.perf_counter()
        done = subprocess.run(cmd, env=child_env(), capture_output=True, text=True, check=True)
        return time.perf_counter() - t0, _cpu_s(before, resource.getrusage(resource.RUSAGE_CHILDREN)), done.stdout

    run_plan(mission, out_dir)  # warm the caches
    for _ in range(runs):
        wall, cpu, _ = timed([sys.executable, "-c", "pass"])
        samples.setdefault("interpreter", []).append((wall, cpu))
        shutil.rmtree(out_dir, ignore_errors=True)
        _, _, stdout = timed(child)
        for key, value in json.loads(stdout.strip().splitlines()[-1]).items():
            samples.setdefault(key, []).append(tuple(value))
        report = json.loads((out_dir / "report.json").read_text(encoding="utf-8"))
        for key, value in stage_seconds(report).items():
            samples.setdefault(f"({key[:-2]}, from report.json)", []).append((value, None))
        shutil.rmtree(out_dir, ignore_errors=True)
        wall, cpu, _ = timed(plan_cmd)
        samples.setdefault("whole windpath plan process", []).append((wall, cpu))
    result = {}
    for key, values in samples.items():
        walls = [w for w, _ in values]
        cpus = [c for _, c in values if c is not None]
        result[key] = (statistics.median(walls), statistics.median(cpus) if cpus else None)
    return result


def profile_table(result: dict) -> str:
    """The markdown table of :func:`profile`'s result."""
    lines = ["| 121² stage | wall s (median) | CPU s (median) |", "|---|---|---|"]
    for key, (wall, cpu) in result.items():
        lines.append(f"| {key} | {wall:.3f} | {'-' if cpu is None else f'{cpu:.3f}'} |")
    return "\n".join(lines)


def main(argv=None) -> list[dict]:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=list(DEFAULT_SIZES))
    parser.add_argument("--large", action="store_true", help=f"add the {LARGE_SIZE} x {LARGE_SIZE} plan")
    parser.add_argument("--runs", type=int, default=3, help="timed runs per size (the median is shown)")
    parser.add_argument("--profile", action="store_true", help="import / load / plan / write seconds of a 121² plan")
    parser.add_argument("--workdir", type=Path, help="keep the generated files here (default: a temporary folder)")
    parser.add_argument("--profile-child", nargs=2, metavar=("MISSION", "OUT"), help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.runs < 1:
        parser.error("--runs must be at least 1")
    if args.profile_child:
        print(json.dumps(profile_child(*args.profile_child)))
        return []
    speed_before = speed_index_s()
    with tempfile.TemporaryDirectory(prefix="windpath-plan-bench-") as tmp:
        workdir = args.workdir or Path(tmp)
        if args.profile:
            result = profile(workdir, runs=args.runs)
            print(profile_table(result))
            print(speed_note(speed_before, speed_index_s()))
            return [result]
        sizes = list(args.sizes) + ([LARGE_SIZE] if args.large and LARGE_SIZE not in args.sizes else [])
        rows = [bench_size(n, args.runs, workdir) for n in sizes]
    print(table(rows))
    print(speed_note(speed_before, speed_index_s()))
    return rows


if __name__ == "__main__":
    main()
