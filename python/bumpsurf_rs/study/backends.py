"""Where chunks of trials run: a local process pool, or Ray (one machine or a cluster).

Both run :func:`run_chunk` on each chunk and hand every finished chunk to the caller's
``done`` in the calling process, which writes it; a chunk's rows depend on its trials
only, so either backend, with any chunking, gives the same rows.
"""

from __future__ import annotations

import json
import multiprocessing
import signal
import time
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from typing import Any

import bumpsurf_rs as bs
from bumpsurf_rs.study.spec import StudySpec
from bumpsurf_rs.study.trials import run_trials

__all__ = ["Done", "run_chunk", "run_local", "run_ray"]

#: called with a finished chunk's rows and the seconds it took
Done = Callable[[list[dict[str, Any]], float], None]


#: the specs a worker has read, by their JSON text (a worker runs chunks of one study)
_SPECS: dict[str, StudySpec] = {}


def _spec(text: str) -> StudySpec:
    if text not in _SPECS:
        _SPECS.clear()
        _SPECS[text] = StudySpec.from_dict(json.loads(text))
    return _SPECS[text]


def run_chunk(spec: str, ids: Sequence[int]) -> tuple[list[dict[str, Any]], float]:
    """The rows of trials ``ids`` of the spec ``spec`` (``StudySpec.to_dict`` as JSON
    text), and the seconds they took: what a worker runs."""
    started = time.perf_counter()
    rows = run_trials(_spec(spec), ids)
    return rows, time.perf_counter() - started


def _ignore_sigint() -> None:
    """Ctrl-C is the driver's to handle: a worker finishes its chunk."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _windowed(
    chunks: Sequence[Sequence[int]], window: int, submit: Callable[[Sequence[int]], Any]
) -> Iterator[list[Any]]:
    """Submits at most ``window`` chunks ahead; yields the list of handles in flight."""
    queue = iter(chunks)
    in_flight = [submit(c) for c in _take(queue, window)]
    while in_flight:
        yield in_flight
        in_flight.extend(submit(c) for c in _take(queue, window - len(in_flight)))


def _take(queue: Iterator[Sequence[int]], n: int) -> list[Sequence[int]]:
    out = []
    for _ in range(max(n, 0)):
        c = next(queue, None)
        if c is None:
            break
        out.append(c)
    return out


def run_local(spec: StudySpec, chunks: Sequence[Sequence[int]], workers: int, done: Done) -> None:
    """Runs ``chunks`` on ``workers`` processes (in this process when ``workers == 1``)."""
    text = json.dumps(spec.to_dict())
    if workers == 1:
        for c in chunks:
            done(*run_chunk(text, c))
        return
    context = multiprocessing.get_context("spawn")  # a fresh interpreter: no forked threads
    with ProcessPoolExecutor(workers, mp_context=context, initializer=_ignore_sigint) as pool:
        try:
            for in_flight in _windowed(
                chunks, 2 * workers, lambda c: pool.submit(run_chunk, text, c)
            ):
                finished, _ = wait(in_flight, return_when=FIRST_COMPLETED)
                for f in finished:
                    in_flight.remove(f)
                    done(*f.result())
        except BaseException:
            pool.shutdown(wait=False, cancel_futures=True)
            raise


def run_ray(
    spec: StudySpec,
    chunks: Sequence[Sequence[int]],
    workers: int,
    address: str | None,
    done: Done,
) -> None:
    """Runs ``chunks`` as Ray tasks of one CPU each: on the cluster at ``address``, else on
    a one-node Ray started here with ``workers`` CPUs and the node address 127.0.0.1. A Ray that
    is already initialised in this process is used as it is."""
    try:
        import ray
    except ImportError as e:
        raise bs.ArgumentError(
            "--ray: ray is not installed (pip install 'bumpsurf_rs[ray]')"
        ) from e
    started_here = not ray.is_initialized()
    if started_here:
        if address:
            ray.init(address=address, log_to_driver=False)
        else:
            ray.init(
                num_cpus=workers,
                include_dashboard=False,
                log_to_driver=False,
                _node_ip_address="127.0.0.1",
            )
    try:
        task = ray.remote(num_cpus=1, max_retries=3)(run_chunk)
        text = ray.put(json.dumps(spec.to_dict()))
        cpus = int(ray.cluster_resources().get("CPU", workers))
        for in_flight in _windowed(chunks, 2 * max(cpus, 1), lambda c: task.remote(text, list(c))):
            finished, _ = ray.wait(in_flight, num_returns=1)
            for ref in finished:
                in_flight.remove(ref)
                done(*ray.get(ref))
    finally:
        if started_here:
            ray.shutdown()
