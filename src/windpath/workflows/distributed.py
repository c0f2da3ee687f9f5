"""Many plans at once on Dask: ensemble members, Case-3 perturbations, missions, Monte-Carlo runs.

Every task is independent (embarrassingly parallel), so each one is a Dask task that builds its own
MDP on the worker from the (small) wind field and sends back only the path and a few numbers —
never the transition arrays.  The solvers are deterministic, so the results are identical whatever
runs them: the serial loop, a ``LocalCluster`` with any number of workers, or an existing cluster.

Where the work runs (``scheduler``):
    * ``None`` — a ``dask.distributed.LocalCluster`` started for the call (``n_workers`` processes,
      one thread each, their numba kernels sharing the cores) and closed afterwards;
    * ``"serial"`` — a plain loop in this process (no Dask), the reference;
    * an address such as ``"tcp://10.0.0.5:8786"`` — an existing cluster's scheduler;
    * a ``distributed.Client`` — used as it is (not closed).
Results always come back in the order of the inputs.
"""

from __future__ import annotations

import contextlib
import os
from dataclasses import dataclass, field
from typing import Any, Callable, Iterator, Sequence

import numpy as np

from windpath.errors import InvalidParameterError
from windpath.objectives import as_objective
from windpath.paths.robust import visit_counts
from windpath.paths.walk import GridPath
from windpath.vehicle.model import Vehicle
from windpath.wind.field import WindField
from windpath.wind.scenarios import CASE3_ZETAS
from windpath.workflows.plan import PlanSettings, Problem, plan

__all__ = [
    "PlanningProblem",
    "PlanResult",
    "plan_problem",
    "plan_many",
    "ensemble_visit_counts",
    "perturbed_winds",
    "map_tasks",
    "submitted",
    "monte_carlo",
    "check_scheduler_address",
    "ensure_scheduler_reachable",
    "CONNECT_TIMEOUT_S",
]

#: seconds to wait for a scheduler at an address to answer before giving up (Dask's own default
#: is 30 s, long enough to look like a hang)
CONNECT_TIMEOUT_S = 5.0
#: address schemes of distributed's communication back ends that have a host and a port
_SCHEMES = ("tcp", "tls", "ws", "wss", "ucx")


@dataclass(frozen=True)
class PlanningProblem:
    """One mission: plan from ``start`` to ``goal`` in ``wind``.

    Attributes:
        wind, vehicle, start, goal: as everywhere in windpath.
        objective: objective settings (PaperObjective by default, TimeObjective, ...).
        method: solver method name (see :func:`windpath.solvers.solve`).
        solver_options: extra keywords for the solver (tolerance, ...).
        blocked: optional (rows, cols) bool obstacles.
    """

    wind: WindField
    vehicle: Vehicle
    start: tuple[int, int]
    goal: tuple[int, int]
    objective: Any = None
    method: str = "auto"
    solver_options: dict = field(default_factory=dict)
    blocked: np.ndarray | None = None


@dataclass(frozen=True)
class PlanResult:
    """What a task sends back: the most-likely path and the solve's summary.

    Attributes:
        path: the most-likely path from the start.
        start_value: V*(start).
        iterations, converged, residual: of the solve; method: the solver that ran.
    """

    path: GridPath
    start_value: float
    iterations: int
    converged: bool
    residual: float
    method: str = ""


def plan_problem(problem: PlanningProblem) -> PlanResult:
    """Plan one problem through the one plan step (what each Dask task runs): the grid path only."""
    unknown = sorted(set(problem.solver_options) - {"tolerance", "max_iter"})
    if unknown:
        raise InvalidParameterError(f"solver_options may set tolerance and max_iter only, got {unknown}")
    settings = PlanSettings(
        objective=as_objective(problem.objective), method=problem.method, smooth=False, refine=False,
        wind_model="cells",
        **problem.solver_options,
    )
    result = plan(Problem.from_cells(problem.wind, problem.vehicle, problem.start, problem.goal, problem.blocked), settings)
    return PlanResult(
        path=result.path,
        start_value=float(result.solution.values[result.path.cells[0][0], result.path.cells[0][1]]),
        iterations=result.solution.iterations,
        converged=result.solution.converged,
        residual=result.solution.residual,
        method=result.solution.method,
    )


@contextlib.contextmanager
def _client(scheduler, n_workers: int | None) -> Iterator[Any]:
    """A distributed.Client for ``scheduler`` (see module docstring); None for "serial"."""
    if isinstance(scheduler, str) and scheduler == "serial":
        yield None
        return
    from distributed import Client, LocalCluster

    if isinstance(scheduler, Client):
        yield scheduler
        return
    if scheduler is None:
        workers = n_workers if n_workers is not None else min(4, os.cpu_count() or 1)
        if int(workers) != workers or workers < 1:
            raise InvalidParameterError(f"n_workers must be a positive integer, got {n_workers}")
        # each worker's numba kernels get their share of the cores, not all of them each: two
        # workers of two threads on two cores ran no faster than one process
        share = max(1, (os.cpu_count() or 1) // int(workers))
        with LocalCluster(n_workers=int(workers), threads_per_worker=1, processes=True, dashboard_address=":0",
                          env={"NUMBA_NUM_THREADS": str(share)}) as cluster, Client(cluster) as client:
            yield client
        return
    if isinstance(scheduler, str):
        address = check_scheduler_address(scheduler)
        client = _connect(address, CONNECT_TIMEOUT_S)
        with client:
            yield client
        return
    raise InvalidParameterError(
        f"scheduler must be None, 'serial', a scheduler address or a distributed.Client; got {scheduler!r}"
    )


def check_scheduler_address(address: str) -> str:
    """``address`` of a Dask scheduler as ``scheme://host:port``, or an InvalidParameterError saying why not.

    A bare ``host:port`` means TCP.  Only the form is checked; see :func:`ensure_scheduler_reachable`.
    """
    text = str(address).strip()
    example = "an address such as tcp://10.0.0.5:8786"
    scheme, sep, rest = text.partition("://")
    if not sep:
        scheme, rest = "tcp", text
    if scheme not in _SCHEMES:
        raise InvalidParameterError(
            f"{text!r} is not a Dask scheduler address: the scheme must be one of {', '.join(_SCHEMES)}; give {example}"
        )
    if rest.startswith("["):  # IPv6 in brackets: [::1]:8786
        host, close, port = rest[1:].partition("]")
        good_host = bool(close and host) and all(ch in "0123456789abcdefABCDEF:." for ch in host)
        host_text = f"[{host}]"
        port = port[1:] if port.startswith(":") else ""
    else:
        if ":" not in rest:
            raise InvalidParameterError(f"{text!r} is not a Dask scheduler address: it has no port; give {example}")
        host, _, port = rest.rpartition(":")
        good_host = bool(host) and all(ch.isprintable() and not ch.isspace() and ch not in "/:@?#[]" for ch in host)
        host_text = host
    if not good_host:
        raise InvalidParameterError(
            f"{text!r} is not a Dask scheduler address: {host_text!r} is not a host name; give {example}"
        )
    if not (port.isascii() and port.isdigit() and 0 < int(port) < 65536):
        raise InvalidParameterError(
            f"{text!r} is not a Dask scheduler address: the port must be a number in 1..65535; give {example}"
        )
    return f"{scheme}://{host_text}:{int(port)}"


def _connect(address: str, timeout_s: float):
    from distributed import Client

    try:
        return Client(address, timeout=timeout_s, set_as_default=False)
    except Exception:  # refused, timed out, unknown host, or not a Dask scheduler at all
        raise InvalidParameterError(
            f"could not reach the Dask scheduler at {address} within {timeout_s:g} s"
        ) from None


def ensure_scheduler_reachable(address: str, timeout_s: float | None = None) -> None:
    """Connect to the scheduler at ``address`` and disconnect, or raise InvalidParameterError.

    Gives up after ``timeout_s`` seconds (default :data:`CONNECT_TIMEOUT_S`).
    """
    _connect(check_scheduler_address(address), CONNECT_TIMEOUT_S if timeout_s is None else timeout_s).close()


def map_tasks(
    fn: Callable, items: Sequence, *, scheduler=None, n_workers: int | None = None, on_done: Callable | None = None
) -> list:
    """[fn(item) for item in items], each call one Dask task; results in input order.

    ``on_done()``, when given, is called in this process once per finished task, in the order
    they finish (a progress bar's ``advance``).
    """
    with submitted(fn, items, scheduler=scheduler, n_workers=n_workers) as wait:
        return wait(on_done)


@contextlib.contextmanager
def submitted(fn: Callable, items: Sequence, *, scheduler=None, n_workers: int | None = None) -> Iterator[Callable]:
    """Start [fn(item) for item in items] as Dask tasks and yield ``wait(on_done=None)``, which
    returns their results in input order (calling ``on_done()`` as each finishes).

    The tasks run while the caller does other work inside the ``with`` block (a cluster's workers
    start and warm up meanwhile); with ``scheduler="serial"`` they run in this process, in
    ``wait``.  Leaving the block without waiting cancels them.
    """
    items = list(items)
    with _client(scheduler, n_workers) as client:
        if client is None:

            def wait(on_done: Callable | None = None) -> list:
                results = []
                for item in items:
                    results.append(fn(item))
                    if on_done is not None:
                        on_done()
                return results

            yield wait
            return
        futures = client.map(fn, items, pure=False)

        def wait(on_done: Callable | None = None) -> list:
            if on_done is not None:
                from distributed import as_completed

                for _ in as_completed(futures):
                    on_done()
            return client.gather(futures)

        try:
            yield wait
        finally:
            client.cancel(futures)


def plan_many(problems: Sequence[PlanningProblem], *, scheduler=None, n_workers: int | None = None) -> list[PlanResult]:
    """Plan every problem as its own task; results in input order."""
    problems = list(problems)
    for i, p in enumerate(problems):
        if not isinstance(p, PlanningProblem):
            raise InvalidParameterError(f"problem {i} is a {type(p).__name__}, not a PlanningProblem")
    return map_tasks(plan_problem, problems, scheduler=scheduler, n_workers=n_workers)


def perturbed_winds(wind: WindField, zetas=CASE3_ZETAS) -> list[WindField]:
    """The Case-3 family: ``wind.perturbed(ζ)`` for each ζ (default −1.0 … 1.0 in steps of 0.1)."""
    return [wind.perturbed(float(z)) for z in np.asarray(zetas, dtype=np.float64).ravel()]


def ensemble_visit_counts(
    winds: Sequence[WindField],
    vehicle: Vehicle,
    start,
    goal,
    objective: Any = None,
    *,
    method: str = "auto",
    solver_options: dict | None = None,
    scheduler=None,
    n_workers: int | None = None,
) -> tuple[np.ndarray, list[GridPath]]:
    """Plan in every member of an ensemble; count how many members' paths visit each cell.

    Returns:
        (visit_counts (rows, cols) int64 — the number of members whose most-likely path reaches
        the goal and passes through the cell, each path counted once per cell, as in
        :func:`windpath.paths.robust.visit_counts` — and the paths in member order).
    """
    winds = list(winds)
    if not winds:
        raise InvalidParameterError("the ensemble is empty: give at least one wind field")
    shape = winds[0].shape
    if any(w.shape != shape for w in winds):
        raise InvalidParameterError("all ensemble members must be on the same grid")
    problems = [
        PlanningProblem(w, vehicle, tuple(start), tuple(goal), objective, method, dict(solver_options or {}))
        for w in winds
    ]
    results = plan_many(problems, scheduler=scheduler, n_workers=n_workers)
    paths = [r.path for r in results]
    return visit_counts(shape, paths), paths


def monte_carlo(
    fn: Callable[[np.random.Generator], Any],
    n_runs: int,
    *,
    seed: int,
    scheduler=None,
    n_workers: int | None = None,
) -> list:
    """[fn(rng_i) for i in range(n_runs)], each run a task with its own independent generator.

    The generators come from ``np.random.SeedSequence(seed).spawn(n_runs)``, so run i sees the
    same random numbers however many workers there are.
    """
    if int(n_runs) != n_runs or n_runs < 0:
        raise InvalidParameterError(f"n_runs must be a non-negative integer, got {n_runs}")
    children = np.random.SeedSequence(seed).spawn(int(n_runs))
    return map_tasks(_SeededRun(fn), children, scheduler=scheduler, n_workers=n_workers)


@dataclass(frozen=True)
class _SeededRun:
    """fn applied to a generator built from a SeedSequence (picklable, unlike a closure)."""

    fn: Callable[[np.random.Generator], Any]

    def __call__(self, seed_sequence: np.random.SeedSequence) -> Any:
        return self.fn(np.random.default_rng(seed_sequence))
