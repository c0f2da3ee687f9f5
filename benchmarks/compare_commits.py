"""The commands users run, timed on an earlier commit and on this checkout in turn.

This machine's speed moves by half within an hour, so a change is measured against the commit
before it in the same run: the commit is checked out as a git worktree (its own numba cache,
filled by one untimed run of each command per tree), then the timed runs alternate between the
two trees, and each row shows both trees' medians.  Every run is a whole process, as in
plan_process.py and paper_command.py.

    python benchmarks/compare_commits.py e2a4034                          # plan 121² and 1024², paper, run
    python benchmarks/compare_commits.py HEAD~1 --commands plan --sizes 121 --runs 10
    python benchmarks/compare_commits.py e2a4034 --commands paper run --runs 6

Commands: ``plan`` (``windpath plan`` of plan_process.py's benchmark mission at each of
``--sizes``; wall, CPU and the process's peak memory), ``paper`` (``windpath paper --quiet``,
500 flights) and ``run`` (``windpath run paper-case1 --quiet``).  The worktree is removed at
the end.  Uncommitted changes of this checkout are part of "now".
"""

from __future__ import annotations

import argparse
import contextlib
import statistics
import subprocess
import sys
import tempfile
from collections.abc import Callable, Iterator
from pathlib import Path

from machine import speed_index_s, speed_note  # noqa: E402  (benchmarks/ is this script's folder)
from paper_command import run_once as run_paper  # noqa: E402
from plan_process import SRC, run_plan, run_windpath, write_problem  # noqa: E402

ROOT = SRC.parent
COMMANDS = ("plan", "paper", "run")
DEFAULT_SIZES = (121, 1024)
PAPER_FLIGHTS = 500
PAPER_SEED = 2012


@contextlib.contextmanager
def worktree(rev: str) -> Iterator[Path]:
    """A detached git worktree of ``rev`` for the duration of the block."""
    folder = Path(tempfile.mkdtemp(prefix="windpath-before-"))
    subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", "--force", str(folder), rev],
                   check=True, capture_output=True, text=True)
    try:
        yield folder
    finally:
        subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(folder)], check=False, capture_output=True)
        subprocess.run(["git", "-C", str(ROOT), "worktree", "prune"], check=False, capture_output=True)


def run_scenario(out_dir: Path, src: Path) -> dict:
    """Wall seconds of one ``windpath run paper-case1`` process of the tree ``src``."""
    return {"wall_s": run_windpath(["run", "paper-case1", "--out", str(out_dir), "--quiet", "--force"], src)}


def timed_commands(commands, sizes, workdir: Path) -> dict[str, Callable[[Path, Path], dict]]:
    """{row label: run(src, out_dir) -> {"wall_s", maybe "cpu_s", "peak_rss_mb"}}."""
    rows: dict[str, Callable[[Path, Path], dict]] = {}
    for command in commands:
        if command == "plan":
            for n in sizes:
                mission = write_problem(workdir / f"n{n}", n)

                def plan(src: Path, out: Path, mission=mission) -> dict:
                    result = run_plan(mission, out, src=src)
                    if "error" in result:
                        raise RuntimeError(f"windpath plan failed: {result['error']}")
                    return result

                rows[f"`windpath plan`, {n}²"] = plan
        elif command == "paper":
            rows["`windpath paper --quiet`"] = lambda src, out: {"wall_s": run_paper(str(out), PAPER_FLIGHTS, PAPER_SEED, src=src)}
        else:
            rows["`windpath run paper-case1 --quiet`"] = lambda src, out: run_scenario(out, src)
    return rows


def compare(rev: str, commands, sizes, runs: int) -> tuple[list[dict], float, float]:
    """Each command's timed runs on ``rev`` and on this checkout, alternating; and the speed index before and after."""
    with tempfile.TemporaryDirectory() as tmp, worktree(rev) as before_tree:
        workdir = Path(tmp)
        trees = {"before": before_tree / "src", "now": SRC}
        rows = timed_commands(commands, sizes, workdir)
        for label, run in rows.items():  # untimed: fills each tree's numba cache and the file cache
            for name, src in trees.items():
                print(f"warming {label} ({name})", file=sys.stderr, flush=True)
                run(src, workdir / f"warm-{name}")
        speed_before = speed_index_s()
        results = []
        for label, run in rows.items():
            got: dict[str, list[dict]] = {name: [] for name in trees}
            for k in range(runs):
                for name, src in trees.items():
                    got[name].append(run(src, workdir / f"out-{name}"))
                print(f"{label}: run {k + 1} of {runs}", file=sys.stderr, flush=True)
            results.append({"command": label, "runs": runs, **{name: got[name] for name in trees}})
        return results, speed_before, speed_index_s()


def _median(runs: list[dict], key: str) -> float | None:
    values = [r[key] for r in runs if r.get(key) is not None]
    return statistics.median(values) if values else None


def table(rev: str, results: list[dict]) -> str:
    """The markdown table of :func:`compare`'s results."""
    lines = [
        f"| command | runs each | wall s, {rev} (median, min) | wall s, now (median, min) | CPU s, {rev} / now | peak MB, {rev} / now |",
        "|---|---|---|---|---|---|",
    ]
    for row in results:
        before, now = row["before"], row["now"]
        walls = [f"{_median(r, 'wall_s'):.2f} ({min(x['wall_s'] for x in r):.2f})" for r in (before, now)]
        cpu = [_median(r, "cpu_s") for r in (before, now)]
        peak = [max((x["peak_rss_mb"] for x in r if x.get("peak_rss_mb")), default=None) for r in (before, now)]
        cpu_text = " / ".join(f"{c:.2f}" for c in cpu) if None not in cpu else "–"
        peak_text = " / ".join(f"{p:.0f}" for p in peak) if None not in peak else "–"
        lines.append(f"| {row['command']} | {row['runs']} | {walls[0]} | {walls[1]} | {cpu_text} | {peak_text} |")
    return "\n".join(lines)


def main(argv=None) -> list[dict]:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("rev", help="the earlier commit (any git revision)")
    parser.add_argument("--commands", nargs="+", choices=COMMANDS, default=list(COMMANDS))
    parser.add_argument("--sizes", type=int, nargs="+", default=list(DEFAULT_SIZES), help="grid sides of the plan command")
    parser.add_argument("--runs", type=int, default=5, help="timed runs per command and tree")
    args = parser.parse_args(argv)
    results, speed_before, speed_after = compare(args.rev, args.commands, args.sizes, args.runs)
    print(table(args.rev, results))
    print()
    print(speed_note(speed_before, speed_after))
    return results


if __name__ == "__main__":
    main()
