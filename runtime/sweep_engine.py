"""Where the chunks of a parameter study run: this process, local worker processes, or Dask.

    with engine("dask:tcp://10.0.0.5:8786") as run:        # or "local", "processes", "dask"
        results = run(task, chunks, progress=bar)          # [task(c) for c in chunks], in order

- ``local``: one after the other in this process;
- ``processes``: a ``concurrent.futures.ProcessPoolExecutor`` of ``jobs`` workers on this
  machine (today's ``--jobs``);
- ``dask``: a ``distributed.LocalCluster`` on this machine (``jobs`` workers, one thread each);
- ``dask:ADDRESS``: any running Dask cluster (``dask scheduler`` + ``dask worker``); the
  workers import ``flexsym.runtime`` and read the generated artifacts at the same path.

Every engine calls the same task on the same chunks and returns the results in chunk order, so
the numbers do not depend on the engine. The connection is made (and an unreachable address
reported as one line) before any chunk is computed.
"""
from __future__ import annotations

import contextlib
import os
from concurrent.futures import ProcessPoolExecutor, as_completed

from .errors import ConfigError

SCHEDULERS = ("local", "processes", "dask")
CONNECT_TIMEOUT = "2s"          # an unreachable scheduler is an error within seconds
WORKER_TIMEOUT = 30             # s to wait for the first worker of a fresh cluster


def parse_scheduler(text: str):
    """``(kind, address)`` of a ``--scheduler`` value; address is None unless ``dask:ADDR``."""
    kind, sep, address = str(text).partition(":")
    if kind not in SCHEDULERS or (sep and kind != "dask") or (sep and not address):
        raise ConfigError(f"--scheduler expects local, processes, dask or dask:ADDRESS, "
                          f"got {text!r:.60}")
    return kind, (address or None)


def _ordered(futures, progress):
    """Results of {future: index} in index order, ``progress(done, total)`` as they finish."""
    out = [None] * len(futures)
    for done, fut in enumerate(as_completed(futures), 1):
        out[futures[fut]] = fut.result()
        if progress:
            progress(done, len(futures))
    return out


@contextlib.contextmanager
def engine(scheduler: str = "processes", jobs: int | None = None):
    """A callable ``run(task, chunks, progress=None) -> list`` on the chosen scheduler."""
    kind, address = parse_scheduler(scheduler)
    jobs = jobs or os.cpu_count() or 1
    if kind == "local" or (kind == "processes" and jobs == 1):
        def run(task, chunks, progress=None):
            out = []
            for i, chunk in enumerate(chunks, 1):
                out.append(task(chunk))
                if progress:
                    progress(i, len(chunks))
            return out
        yield run
    elif kind == "processes":
        with ProcessPoolExecutor(jobs) as pool:
            yield lambda task, chunks, progress=None: _ordered(
                {pool.submit(task, c): i for i, c in enumerate(chunks)}, progress)
    else:
        with _dask_client(address, jobs) as client:
            def run(task, chunks, progress=None):
                from distributed import as_completed as dask_completed
                futures = client.map(task, chunks, pure=False)
                index = {f.key: i for i, f in enumerate(futures)}
                out = [None] * len(futures)
                for done, fut in enumerate(dask_completed(futures), 1):
                    out[index[fut.key]] = fut.result()
                    if progress:
                        progress(done, len(futures))
                return out
            yield run


@contextlib.contextmanager
def _dask_client(address, jobs):
    """A ``distributed.Client`` of the cluster at ``address``, or of a new LocalCluster."""
    import logging

    from distributed import Client, LocalCluster
    logging.getLogger("distributed").setLevel(logging.ERROR)
    if address is None:
        with LocalCluster(n_workers=jobs, threads_per_worker=1, processes=True,
                          dashboard_address=None, silence_logs=logging.ERROR) as cluster, \
                Client(cluster) as client:
            yield client
        return
    try:
        client = Client(address, timeout=CONNECT_TIMEOUT)
    except (OSError, TimeoutError, ValueError, TypeError) as exc:
        raise ConfigError(f"--scheduler: cannot reach the Dask scheduler at {address} "
                          f"({type(exc).__name__})") from None
    try:
        if not client.scheduler_info().get("workers"):
            try:
                client.wait_for_workers(1, timeout=WORKER_TIMEOUT)
            except (TimeoutError, OSError):
                raise ConfigError(f"--scheduler: the Dask scheduler at {address} has no "
                                  f"workers (waited {WORKER_TIMEOUT} s)") from None
        yield client
    finally:
        client.close()
