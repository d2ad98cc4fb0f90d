"""Dask distributed helpers: clusters, task fan-out and a chunked population evaluator.

This is the only module of ``wmr_pymoo`` that imports ``dask`` / ``distributed`` (imported lazily,
so the rest of the package works without them).

* :func:`open_client` -- a context manager yielding a ``distributed.Client``: on a new
  ``LocalCluster`` of ``workers`` single-threaded worker processes, or connected to an existing
  scheduler (``scheduler="tcp://host:8786"``).
* :func:`run_unordered` -- submit one task per item and yield ``(item, result, error)`` as tasks
  finish (the benchmark grid uses it).
* :class:`DaskProblem` -- wraps a vectorized pymoo ``Problem`` and spreads the evaluation of one
  population over the cluster: ``X`` is split into contiguous row chunks, each chunk is evaluated
  on a worker by the wrapped problem (sent once with ``client.scatter(..., broadcast=True)``) and
  the outputs are concatenated in order.  pymoo's own parallel runners only serve elementwise
  problems; this keeps the problem vectorized within each chunk.  The rows of ``WMRProblem`` are
  evaluated independently, so ``F`` and ``G`` are identical to the serial evaluation (tested).

Worker processes are started with ``OMP_NUM_THREADS=1`` (and the OpenBLAS/MKL equivalents) unless
these are already set, so that N workers use N cores and do not oversubscribe them.
"""
from __future__ import annotations

import contextlib
import os

import numpy as np
from pymoo.core.problem import Problem

__all__ = ["DaskProblem", "chunk_bounds", "n_workers", "open_client", "run_unordered"]

_THREAD_VARS = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")


@contextlib.contextmanager
def open_client(workers: int | None = None, scheduler: str | None = None, threads_per_worker: int = 1,
                dashboard: bool = False, silence_logs: bool = True):
    """Yield a ``distributed.Client``; close it (and the cluster it started) on exit.

    Parameters
    ----------
    workers : int, optional
        Number of worker processes of the new ``LocalCluster`` (default: ``os.cpu_count()``).
        Ignored when ``scheduler`` is given.
    scheduler : str, optional
        Address of a running scheduler (e.g. ``"tcp://10.0.0.5:8786"``); its workers are used as they
        are (they must have ``wmr_pymoo`` installed).
    threads_per_worker : int
        Threads per local worker (default 1: the tasks are CPU-bound Python).
    dashboard : bool
        Serve the local cluster's dashboard on the usual port 8787 (default: the scheduler's HTTP
        server gets a free port on 127.0.0.1, so several clusters can run side by side).
    """
    import logging

    from distributed import Client, LocalCluster

    if scheduler:
        client = Client(scheduler)
        try:
            yield client
        finally:
            client.close()
        return
    n = int(workers) if workers else (os.cpu_count() or 1)
    if n < 1:
        raise ValueError(f"workers must be >= 1, got workers={workers!r}")
    for var in _THREAD_VARS:  # inherited by the worker processes
        os.environ.setdefault(var, "1")
    kwargs = dict(n_workers=n, threads_per_worker=int(threads_per_worker), processes=True,
                  host="127.0.0.1", dashboard_address=":8787" if dashboard else "127.0.0.1:0")
    if silence_logs:
        kwargs["silence_logs"] = logging.ERROR
    import dask

    # Dask's nanny starts workers with MALLOC_TRIM_THRESHOLD_=65536, so glibc hands every large
    # NumPy temporary back to the OS and faults it in again: a population evaluation ran 1.6x
    # slower that way (benchmarks/bench_scaling.py).  Local workers keep glibc's default.
    environ = {k: v for k, v in dask.config.get("distributed.nanny.pre-spawn-environ", {}).items()
               if k != "MALLOC_TRIM_THRESHOLD_"}
    with dask.config.set({"distributed.nanny.pre-spawn-environ": environ}):
        cluster = LocalCluster(**kwargs)
        try:
            client = Client(cluster)
            try:
                yield client
            finally:
                client.close()
        finally:
            cluster.close()


def n_workers(client) -> int:
    """Number of workers currently connected to the client's scheduler (at least 1)."""
    return max(1, len(client.scheduler_info().get("workers", {})))


def run_unordered(client, fn, items, keys=None, **kwargs):
    """Submit ``fn(item, **kwargs)`` for every item; yield ``(item, result, error)`` as they finish.

    ``error`` is ``None`` on success, else the exception raised on the worker (``result`` is then
    ``None``); one failing task does not stop the others.  ``keys`` (optional, one string per item)
    name the tasks on the scheduler.
    """
    from distributed import as_completed

    items = list(items)
    if not items:
        return
    futures = {}
    for i, item in enumerate(items):
        key = None if keys is None else keys[i]
        fut = client.submit(fn, item, pure=False, key=key, **kwargs)
        futures[fut] = item
    for fut in as_completed(list(futures)):
        item = futures.pop(fut)
        try:
            yield item, fut.result(), None
        except Exception as exc:  # noqa: BLE001 - reported to the caller per task
            yield item, None, exc
        finally:
            fut.release()


def chunk_bounds(n: int, n_chunks: int) -> list[tuple[int, int]]:
    """Contiguous ``(start, stop)`` row ranges splitting ``n`` rows into at most ``n_chunks`` parts.

    Sizes differ by at most one (the first ``n % k`` chunks get one row more); empty chunks are
    not returned.
    """
    if n_chunks < 1:
        raise ValueError(f"n_chunks must be >= 1, got n_chunks={n_chunks!r}")
    k = min(int(n_chunks), max(n, 1))
    sizes = [n // k + (1 if i < n % k else 0) for i in range(k)]
    out, start = [], 0
    for s in sizes:
        if s:
            out.append((start, start + s))
        start += s
    return out


def _evaluate_chunk(problem, X, keys):
    """Worker side: evaluate one chunk with the wrapped (vectorized) problem."""
    out = problem.evaluate(X, return_values_of=list(keys), return_as_dictionary=True)
    return {k: np.asarray(out[k]) for k in keys if out.get(k) is not None}


class DaskProblem(Problem):
    """Evaluate a vectorized pymoo ``Problem``'s populations in chunks on Dask workers.

    Parameters
    ----------
    problem : pymoo.core.problem.Problem
        A vectorized (not elementwise) problem that pickles, e.g. ``WMRProblem``.
    client : distributed.Client
    n_chunks : int, optional
        Chunks per population (default: the number of workers when the first population is
        evaluated).  A population smaller than ``min_chunk`` rows per chunk uses fewer chunks.
    min_chunk : int
        Smallest chunk worth a task (default 8 rows); a population of fewer rows is evaluated in
        this process.

    Notes
    -----
    The wrapped problem is scattered to every worker once (``broadcast=True``); each population
    costs one task per chunk.  ``F``, ``G`` (and ``H`` if present) are concatenated in row order,
    so they are identical to ``problem.evaluate(X)`` for a problem whose rows are evaluated
    independently.  The client is not pickled: an unpickled ``DaskProblem`` evaluates serially
    until :meth:`attach` gives it a client again.
    """

    def __init__(self, problem, client, n_chunks: int | None = None, min_chunk: int = 8):
        if not isinstance(problem, Problem):
            raise ValueError(f"problem must be a pymoo Problem, got problem={problem!r}")
        if problem.elementwise:
            raise ValueError("DaskProblem wraps vectorized problems; use pymoo's runners for elementwise ones")
        if n_chunks is not None and int(n_chunks) < 1:
            raise ValueError(f"n_chunks must be >= 1, got n_chunks={n_chunks!r}")
        super().__init__(n_var=problem.n_var, n_obj=problem.n_obj, n_ieq_constr=problem.n_ieq_constr,
                         n_eq_constr=problem.n_eq_constr, xl=problem.xl, xu=problem.xu, vtype=problem.vtype)
        self.problem = problem
        self.n_chunks = None if n_chunks is None else int(n_chunks)
        self.min_chunk = max(1, int(min_chunk))
        self.n_tasks = 0
        self.attach(client)

    def attach(self, client) -> None:
        """Use ``client`` (or ``None``: evaluate in this process) from now on."""
        self.client = client
        self._remote = None

    def __getstate__(self):
        state = dict(self.__dict__)
        state["client"], state["_remote"] = None, None
        return state

    def _keys(self):
        keys = ["F"]
        if self.n_ieq_constr:
            keys.append("G")
        if self.n_eq_constr:
            keys.append("H")
        return keys

    def _evaluate(self, x, out, *args, **kwargs):
        keys = self._keys()
        x = np.asarray(x, dtype=float)
        k = self.n_chunks or (n_workers(self.client) if self.client is not None else 1)
        k = min(k, max(1, len(x) // self.min_chunk))
        if self.client is None or k <= 1:
            res = [_evaluate_chunk(self.problem, x, keys)]
        else:
            if self._remote is None:
                self._remote = self.client.scatter(self.problem, broadcast=True, hash=False)
            bounds = chunk_bounds(len(x), k)
            # one chunk per worker in turn: left to itself the scheduler may queue two chunks on one
            # worker (seen on 2 workers: the population then took as long as serially)
            addresses = sorted(self.client.scheduler_info().get("workers", {})) or [None]
            futures = [self.client.submit(_evaluate_chunk, self._remote, x[a:b], keys, pure=False,
                                          workers=None if addresses[0] is None else [addresses[i % len(addresses)]],
                                          allow_other_workers=True)
                       for i, (a, b) in enumerate(bounds)]
            res = self.client.gather(futures)
            self.n_tasks += len(futures)
        for key in keys:
            parts = [r[key] for r in res if key in r]
            if parts:
                out[key] = np.concatenate(parts, axis=0)

    def _calc_pareto_front(self, *args, **kwargs):
        return self.problem.pareto_front(*args, **kwargs)

    def __repr__(self):
        return f"DaskProblem({self.problem!r}, n_chunks={self.n_chunks})"
