"""Sweeps: many independent runs of one function, in order, on this machine or a cluster.

Robustness grids, Monte Carlo runs over plant variations and design searches are
many independent evaluations of one function. :func:`sweep` returns
``[function(item) for item in items]``, in order, computed

- plainly in the calling process with ``workers=1`` (no Dask at all: the reference);
- by default on a Dask ``LocalCluster`` of this machine that the call starts and closes;
- on any Dask cluster, given its scheduler's address (``scheduler="tcp://host:8786"``) or a
  ``dask.distributed.Client`` connected to it.

Dask is optional (the ``dask`` extra: ``pip install 'resetlab[dask]'``): without it
``workers=1`` runs in the calling process, and a call that needs a cluster raises an
ImportError of one line naming the call and the extra.

**Why Dask** (``dask.distributed``). The same call runs on a laptop and on a cluster with no
change of code: a local cluster by default, any scheduler by its address, whatever started it
(``dask scheduler`` and ``dask worker`` by hand, a batch system through dask-jobqueue,
Kubernetes, a cloud service). Dask balances the tasks over the workers, ships the function
and the items to them (cloudpickle: functions of a script or a notebook travel by value),
returns a failure with its exception and shows progress; this module writes none of that.

**Processes by default on a local cluster.** The simulation kernel releases the GIL, so a
sweep of simulations of one discretised loop scales on threads too, but the typical sweep
item builds a loop for its own plant and analyses it (python-control, many small numpy
operations, all under the GIL), and there threads do not scale at all while processes do
(measurements in :func:`sweep`'s Notes). Processes also run the function exactly as a
remote cluster will (pickled, in another interpreter), so a sweep that works locally works
there. ``processes=False`` (threads, started in a fraction of a second) suits short sweeps
and kernel-bound ones; many simulations of one loop are faster still through
:func:`resetlab.sim.simulate_many` (threaded inside).

**The same results whatever runs them.** Every item is computed by the same function on the
same input, so the results equal (``==``, the same floats) those of ``workers=1``; a
function that draws random numbers must draw them from its item: a seed of
:func:`item_seeds`, which depends neither on the worker that uses it nor on their number.

Inputs for the typical sweeps: :func:`plant_grid` (every combination of relative changes of
a :class:`~resetlab.plant.ModalPlant`'s first mode, delay and gain) and
:func:`monte_carlo_plants` (uniform random changes of them, one seed per plant).
"""

from __future__ import annotations

import asyncio
import contextlib
import itertools
import logging
import math
import os
import pickle
import sys
import time
import traceback
import uuid
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from typing import Any

import numpy as np

from ._extras import require
from ._validate import count, describe, finite_scalar, positive_scalar
from .plant import ModalPlant, Mode

__all__ = ["SweepError", "sweep", "executor", "item_seeds", "plant_grid", "monte_carlo_plants"]

#: Seconds given to a scheduler address to answer before :func:`sweep` gives up.
CONNECT_TIMEOUT = 5.0

#: With ``progress=None``, a sweep still running after this many seconds shows its progress.
PROGRESS_AFTER = 2.0

#: Tasks per worker thread when ``chunk`` is not given (load balance against task overhead).
TASKS_PER_THREAD = 4


class SweepError(RuntimeError):
    """An item of a sweep failed; its exception is chained (``__cause__``).

    Parameters
    ----------
    index : int
        Position of the failing item in ``items``.
    item : object
        The failing item.
    error : BaseException
        What ``function(item)`` raised (also ``__cause__``).
    last : int, optional
        When the failure is not an item's own exception but its task's (e.g. its worker
        died), the last item of that task: the message names the items ``index`` to ``last``.

    Attributes
    ----------
    index : int
        Position of the failing item (the task's first item when ``last`` is given).
    item : object
        The item at ``index``.
    """

    def __init__(self, index: int, item: object, error: BaseException,
                 last: int | None = None) -> None:
        which = (f"item {index}" if last is None or last == index
                 else f"a task of items {index} to {last}")
        super().__init__(f"{which} of the sweep failed: {type(error).__name__}: {error} "
                         f"(item {index}: {describe(item)})")
        self.index = index
        self.item = item
        self._last = last

    def __reduce__(self):
        return (_sweep_error, (str(self), self.index, self.item, self._last))


def _sweep_error(message: str, index: int, item: object, last: int | None) -> SweepError:
    """A SweepError rebuilt from its pickled parts (its chained exception is not kept)."""
    err = SweepError.__new__(SweepError)
    RuntimeError.__init__(err, message)
    err.index, err.item, err._last = index, item, last
    return err


# -- what runs on a worker ---------------------------------------------------------------------
@dataclass(frozen=True)
class _Chunk:
    """Consecutive items from ``start``, held in an object Dask does not look into (a tuple of
    items could otherwise be taken for a task)."""

    start: int
    items: tuple


class _ItemFailed(Exception):
    """Raised by a worker for a failing item: ``(index, exception, traceback text)``."""


def _run_chunk(function: Callable, chunk: _Chunk) -> list:
    out = []
    for k, item in enumerate(chunk.items):
        failed = None
        try:
            out.append(function(item))
        except Exception as exc:
            failed = _ItemFailed(chunk.start + k, _picklable(exc), traceback.format_exc())
        if failed is not None:  # raised out of the except block: no __context__ to pickle
            raise failed
    return out


def _picklable(exc: Exception) -> Exception:
    """``exc``, or a RuntimeError with its text if it cannot be pickled (Dask would otherwise
    send a bare text of the whole failure, without the item's index)."""
    import cloudpickle

    try:
        cloudpickle.dumps(exc)
    except Exception:
        return RuntimeError(f"{type(exc).__name__}: {exc} (the exception itself could not be "
                            "pickled to leave the worker)")
    return exc


def _pickled(obj: object) -> None:
    """Pickle ``obj`` as Dask does (pickle, then cloudpickle), raising what the last refused."""
    import cloudpickle

    try:
        pickle.dumps(obj, protocol=pickle.HIGHEST_PROTOCOL)
    except Exception:
        cloudpickle.dumps(obj, protocol=pickle.HIGHEST_PROTOCOL)


def _check_picklable(function: Callable, items: list) -> None:
    """Refuse, before a cluster starts, a function or an item that cannot travel to a Dask
    worker: Dask would log a serialisation failure of a whole task instead, without the item."""
    try:
        _pickled(function)
    except Exception as exc:
        raise TypeError(f"function cannot be pickled to be sent to the Dask workers "
                        f"({type(exc).__name__}: {exc}); got {describe(function)}: make it (and "
                        "what it refers to) picklable, or give workers=1 (run in this "
                        "process, nothing pickled)") from exc
    for i, item in enumerate(items):
        try:
            _pickled(item)
        except Exception as exc:
            kind = f"{type(item).__module__}.{type(item).__qualname__}"
            error = TypeError(f"item {i} (of type {kind}) cannot be pickled to "
                              f"be sent to a Dask worker ({type(exc).__name__}: {exc}); make "
                              "it picklable, or give workers=1 (run in this process, nothing "
                              "pickled)")
            error.__cause__ = exc
            raise SweepError(i, item, error) from error


# -- validation ----------------------------------------------------------------------------------
def _local_options(workers, threads_per_worker, processes) -> None:
    if workers is not None:
        count(workers, "workers")
    if threads_per_worker is not None:
        count(threads_per_worker, "threads_per_worker")
    if processes is not None and not isinstance(processes, bool):
        raise TypeError(f"processes must be True, False or None (True); "
                        f"got {describe(processes)}")
    if workers == 1 and (threads_per_worker not in (None, 1) or processes is not None):
        given = (f"threads_per_worker={threads_per_worker!r}"
                 if threads_per_worker not in (None, 1) else f"processes={processes!r}")
        raise ValueError(f"{given} describes a local cluster, but workers=1 runs serially in "
                         "the calling process: give workers=None (one per core) or >= 2")


def _executor(caller, client, scheduler, workers, threads_per_worker, processes) -> str:
    """``"client"``, ``"scheduler"``, ``"local"`` or ``"serial"``, after checking the options
    (and, but for ``"serial"``, that Dask is installed) for the public function ``caller``."""
    local_given = [n for n, v in (("workers", workers), ("threads_per_worker",
                                                          threads_per_worker),
                                  ("processes", processes)) if v is not None]
    if client is not None and scheduler is not None:
        raise ValueError(f"give client or scheduler, not both; got client={describe(client)} "
                         f"and scheduler={describe(scheduler)}")
    if client is None and scheduler is None:
        _local_options(workers, threads_per_worker, processes)
        if workers == 1:
            return "serial"
        _require_dask(f"{caller}()" if workers is None else f"{caller}(workers={workers})",
                      "a local Dask cluster" if workers is None else "a Dask cluster")
        return "local"
    where = "client" if client is not None else "scheduler"
    if local_given:
        raise ValueError(f"{', '.join(local_given)} describe a local cluster and cannot be "
                         f"given with {where} (that cluster has its own workers)")
    if client is not None:
        _require_dask(f"{caller}(client=...)", "a Dask cluster")
        from distributed import Client

        if not isinstance(client, Client):
            raise TypeError(f"client must be a dask.distributed.Client; got {describe(client)}")
        return "client"
    if not isinstance(scheduler, str):
        raise TypeError(f"scheduler must be the address of a Dask scheduler (a str such as "
                        f"'tcp://host:8786'); got {describe(scheduler)}")
    _require_dask(f"{caller}(scheduler={describe(scheduler, 80)})", "a Dask cluster")
    return "scheduler"


def _require_dask(call: str, where: str) -> None:
    """Import dask.distributed, or raise one line saying that ``call`` needs the dask extra."""
    require("distributed", "dask", f"resetlab.sweep.{call} runs on {where}",
            otherwise="give workers=1 to run in this process without Dask")


def _progress_mode(progress) -> str:
    if progress is None:
        return "auto"
    if not isinstance(progress, bool):
        raise TypeError(f"progress must be True, False or None (automatic); "
                        f"got {describe(progress)}")
    return "on" if progress else "off"


# -- the executors -------------------------------------------------------------------------------
def _serial(function: Callable, items: list) -> list:
    out = []
    for i, item in enumerate(items):
        try:
            out.append(function(item))
        except Exception as exc:
            raise SweepError(i, item, exc) from exc
    return out


def _probe(address: str, timeout: float) -> None:
    """Connect to ``address`` and close, within ``timeout`` seconds, in a thread of its own (so
    that it works where an event loop already runs, as in Jupyter). A Client that fails to
    connect would linger and block for twice the timeout when collected; this leaves nothing."""
    from distributed.comm import connect

    async def attempt() -> None:
        comm = await connect(address, timeout=timeout)
        await comm.close()

    with ThreadPoolExecutor(1) as pool:
        try:
            pool.submit(asyncio.run, attempt()).result()
        except ValueError as exc:
            raise ValueError(f"scheduler must be a Dask scheduler address such as "
                             f"'tcp://host:8786'; got {describe(address, 120)} ({exc})"
                             ) from exc
        except OSError as exc:
            raise ConnectionError(
                f"scheduler={describe(address, 120)}: no Dask scheduler answered within "
                f"{timeout:g} s (connect_timeout); is it running and reachable from here?"
            ) from exc


@contextlib.contextmanager
def _connected(mode, client, scheduler, workers, threads_per_worker, processes,
               connect_timeout) -> Iterator:
    """The Client to run on; what this call started (Client, LocalCluster) it closes, whatever
    happens (an error, KeyboardInterrupt)."""
    from distributed import Client

    if mode == "client":
        yield client
        return
    if mode == "scheduler":
        _probe(scheduler, connect_timeout)
        own = Client(scheduler, timeout=connect_timeout, set_as_default=False)
        try:
            yield own
        finally:
            own.close()
        return
    with _dask_logs(logging.WARNING):
        cluster = _local_cluster(workers, threads_per_worker, processes)
        try:
            own = Client(cluster, set_as_default=False)
            try:
                yield own
            finally:
                with _dask_logs(logging.CRITICAL):
                    own.close()
        finally:
            with _dask_logs(logging.CRITICAL):
                cluster.close()


def _local_cluster(workers: int | None, threads_per_worker: int | None,
                   processes: bool | None):
    """The LocalCluster of :func:`sweep`: ``workers`` (default one per core) of
    ``threads_per_worker`` (default 1) threads, processes unless ``processes`` is False.

    Three of Dask's habits changed. Its HTTP server listens on a free port of this machine only
    (by default on 8787, often taken by another cluster, and Dask then warns and moves). The
    worker processes start without ``MALLOC_TRIM_THRESHOLD_=65536``, with which glibc gives
    every large array back to the system when it is freed: a simulation then runs 1.7 times
    slower there than in the calling process (its result arrays are faulted in anew each run;
    for a cluster that lives one call, the memory Dask saves this way does not matter). Each
    worker runs the simulation kernel on its own threads only (``NUMBA_NUM_THREADS``, as Dask
    sets ``OMP_NUM_THREADS`` for BLAS): a kernel spreading its runs over every core in every
    worker would put two threads on each core. And
    the variables Dask sets in this process's environment to pass them to its workers
    (``OMP_NUM_THREADS=1``, ``PYTHONHASHSEED``, ...) are restored once they have started, so
    that nothing started later by the caller inherits them.
    """
    import dask
    from dask.system import CPU_COUNT
    from distributed import LocalCluster

    keys = [*dask.config.get("distributed.nanny.pre-spawn-environ"), "PYTHONHASHSEED",
            "NUMBA_NUM_THREADS"]
    saved = {k: os.environ.get(k) for k in keys}
    try:
        with dask.config.set({"distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_":
                              None, "distributed.nanny.pre-spawn-environ.NUMBA_NUM_THREADS":
                              str(threads_per_worker or 1)}):
            return LocalCluster(n_workers=workers or CPU_COUNT,
                                threads_per_worker=threads_per_worker or 1,
                                processes=processes is not False,
                                dashboard_address="127.0.0.1:0")
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


@contextlib.contextmanager
def _dask_logs(level: int) -> Iterator[None]:
    """Dask's messages below ``level`` off: below WARNING while a cluster this call started
    runs (it logs every connection), all but CRITICAL while it closes (it logs the tasks and
    streams it cancels, e.g. the progress bar's feed, as errors: its work is done)."""
    logger = logging.getLogger("distributed")
    old = logger.level
    if logger.getEffectiveLevel() < level:
        logger.setLevel(level)
    try:
        yield
    finally:
        logger.setLevel(old)


def _show_progress(mode: str) -> bool:
    """Whether an automatic progress bar may show: output to a terminal or a Jupyter kernel."""
    if mode != "auto":
        return mode == "on"
    from distributed.utils import is_kernel

    return is_kernel() or bool(getattr(sys.stdout, "isatty", lambda: False)())


def _on_client(client, function: Callable, items: list, chunk: int | None,
               progress: str) -> list:
    from distributed import as_completed
    from distributed import progress as progress_bar

    threads = sum(client.nthreads().values()) or 1
    size = chunk or max(1, math.ceil(len(items) / (TASKS_PER_THREAD * threads)))
    token = uuid.uuid4().hex[:12]
    fn = client.scatter(function, hash=False)
    futures = [client.submit(_run_chunk, fn, _Chunk(s, tuple(items[s:s + size])),
                             key=f"resetlab-sweep-{token}-{k}", retries=0)
               for k, s in enumerate(range(0, len(items), size))]
    try:
        if _show_progress(progress) and (progress == "on" or _still_running(futures)):
            progress_bar(futures, notebook=False, scheduler=client.scheduler.address)
        for future in as_completed(futures, loop=client.loop):
            if future.status == "error":
                _raise_failure(future, items, size)
        return [r for part in client.gather(futures) for r in part]
    except BaseException:  # a failure, Ctrl-C: nothing of this sweep goes on running
        client.cancel(futures + [fn])
        raise


def _still_running(futures: list) -> bool:
    """True if the futures are still running ``PROGRESS_AFTER`` seconds from now (and none
    has failed: a failure ends the sweep)."""
    end = time.monotonic() + PROGRESS_AFTER
    while time.monotonic() < end:
        if all(f.done() for f in futures) or any(f.status == "error" for f in futures):
            return False
        time.sleep(min(0.05, PROGRESS_AFTER))
    return True


def _raise_failure(future, items: list, size: int) -> None:
    exc = future.exception()
    if isinstance(exc, _ItemFailed) and len(exc.args) == 3:
        index, error, text = exc.args
        if error.__traceback__ is None:  # it crossed a process: keep the worker's traceback
            error.add_note(f"traceback on the worker:\n{text.rstrip()}")
        raise SweepError(index, items[index], error) from error
    # not the item's own exception (e.g. its worker died: Dask's KilledWorker)
    start = int(future.key.rsplit("-", 1)[1]) * size
    last = min(start + size, len(items)) - 1
    raise SweepError(start, items[start], exc, last=last) from exc


def sweep(function: Callable[[Any], Any], items: Iterable, *, client=None,
          scheduler: str | None = None, workers: int | None = None,
          threads_per_worker: int | None = None, processes: bool | None = None,
          progress: bool | None = None, chunk: int | None = None,
          connect_timeout: float = CONNECT_TIMEOUT) -> list:
    """Compute ``[function(item) for item in items]``, in order, serially or on a Dask cluster.

    Where: on ``client`` if given; else on the cluster whose scheduler is at ``scheduler`` (a
    Client connects for the call and closes after it); else, with ``workers=1``, plainly in
    the calling process (no Dask); else on a ``LocalCluster`` of this machine that the call
    starts and closes, even on an error or Ctrl-C (pass a Client to reuse one).

    Parameters
    ----------
    function : callable
        ``function(item)``, deterministic (the results are then the same, ``==``, wherever
        they are computed). Off the calling process it and the items are pickled
        (cloudpickle): functions of ``__main__`` (a script, a notebook) travel by value,
        those of other modules by reference (the workers must import those modules,
        resetlab included). A script that starts local processes must call :func:`sweep`
        under ``if __name__ == "__main__":`` (each worker process imports it).
    items : iterable
        The inputs, one run each. Off the calling process each one (and ``function``) is
        pickled once before any cluster starts, so that one that cannot travel to a worker
        is refused by its index (an item of megabytes costs that pickling twice).
    client : dask.distributed.Client, optional
        The client to run on (left open; the sweep's tasks are cancelled if the call fails).
    scheduler : str, optional
        Address of a Dask scheduler, e.g. ``"tcp://10.0.0.5:8786"``.
    workers : int, optional
        Local cluster: 1 runs serially in the calling process, ``n >= 2`` starts ``n``
        workers, None (default) one per core.
    threads_per_worker : int, optional
        Local cluster: threads of each worker, >= 1 (default 1).
    processes : bool, optional
        Local cluster: workers in processes of their own (True, the default None) or threads
        of this process (False); see Notes.
    progress : bool, optional
        Show Dask's progress bar (on standard output) while the sweep runs (True), never
        (False), or (None, default) when standard output is a terminal or a Jupyter kernel
        and the sweep is still running after ``PROGRESS_AFTER`` seconds. A serial
        sweep shows none.
    chunk : int, optional
        Items per Dask task, >= 1 (default: about ``TASKS_PER_THREAD`` tasks per worker
        thread; a larger chunk saves the overhead of a task, about a millisecond, on
        short items).
    connect_timeout : float
        Seconds, > 0, that ``scheduler`` has to answer.

    Returns
    -------
    list
        ``function(item)`` of every item, in the order of ``items``.

    Raises
    ------
    SweepError
        If ``function(item)`` raised: it names the item's index and chains the exception
        (``__cause__``; one from another process carries the worker's traceback as a note);
        or, off the calling process, if an item cannot be pickled (checked before any
        cluster starts: a TypeError naming the item's index and type is chained).
    TypeError
        If ``function`` is not callable, ``items`` not iterable, ``client`` not a Client,
        ``scheduler`` not a str, or ``processes`` or ``progress`` not a bool or None; or,
        off the calling process, if ``function`` cannot be pickled.
    ValueError
        If ``client`` and ``scheduler`` are both given, local-cluster options are given with
        either or with ``workers=1``, ``scheduler`` is not an address, a count is not an
        integer >= 1, or ``connect_timeout`` is not > 0.
    ConnectionError
        If no Dask scheduler answers at ``scheduler`` within ``connect_timeout`` seconds.
    ImportError
        Off the calling process, if Dask is not installed: one line naming the call and the
        dask extra (``pip install 'resetlab[dask]'``).

    Notes
    -----
    Threads or processes, measured on the project's shared 2-core machine: two workers of one
    thread against the serial sweep, 50 items, each kind in a process of its own, the range
    over repeated runs (it is the machine's other load):

    ====================================================  ===========  ===========  ===========
    each item                                             serial       threads      processes
    ====================================================  ===========  ===========  ===========
    ``simulate`` of one discretised loop, 10^6 steps      1.3 s        1.0-1.9 s    1.3-1.8 s
    margins and pseudo-sensitivity of a loop per plant    0.43-0.46 s  0.48-0.58 s  0.27-0.59 s
    ====================================================  ===========  ===========  ===========

    The kernel releases the GIL: the simulations scale on threads when a core is free. The
    items that build a loop per plant hold it (python-control, numpy on 1000 points): on
    threads they never ran faster than serially, on processes 1.5-1.8 times faster when the
    machine was quiet.
    Starting the cluster took 0.05 s with threads, 2.4-3.7 s with processes, whose first
    items took 0.8-1.2 s more (each worker imports resetlab): a sweep worth processes lasts
    tens of seconds or more; pass a Client to reuse a cluster, ``processes=False`` for short
    sweeps. On threads the items share the objects the function holds: it must not change
    them. The worker processes start without Dask's ``MALLOC_TRIM_THRESHOLD_``, which made a
    simulation 1.7 times slower there than in the calling process (45 ms against 26 ms for
    10^6 steps; its large arrays were given back to the system and faulted in at every run).

    Examples
    --------
    Serially (the reference), and a Monte Carlo whose draws come from the items' seeds:

    >>> import numpy as np
    >>> from resetlab.sweep import item_seeds, sweep
    >>> sweep(abs, [-1.5, 2.0, -3.0], workers=1)
    [1.5, 2.0, 3.0]
    >>> draws = sweep(lambda s: np.random.default_rng(s).uniform(), item_seeds(1, 3), workers=1)
    >>> [round(x, 6) for x in draws]
    [0.699035, 0.475765, 0.233168]

    On a local cluster of two threads, the same numbers:

    >>> sweep(lambda s: np.random.default_rng(s).uniform(), item_seeds(1, 3), workers=2,
    ...       processes=False, progress=False) == draws
    True
    """
    if not callable(function):
        raise TypeError(f"function must be callable; got {describe(function)}")
    if isinstance(items, str | bytes) or not isinstance(items, Iterable):
        raise TypeError(f"items must be an iterable of inputs (a list, a tuple, a generator); "
                        f"got {describe(items)}")
    mode = _executor("sweep", client, scheduler, workers, threads_per_worker, processes)
    show = _progress_mode(progress)
    if chunk is not None:
        count(chunk, "chunk")
    timeout = positive_scalar(connect_timeout, "connect_timeout", "s")
    items = list(items)
    if mode == "serial":
        return _serial(function, items)
    if not items:
        return []
    _check_picklable(function, items)  # before a cluster starts
    with _connected(mode, client, scheduler, workers, threads_per_worker, processes,
                    timeout) as c:
        return _on_client(c, function, items, chunk, show)


# -- seeds and plant variations --------------------------------------------------------------------
@contextlib.contextmanager
def executor(*, scheduler: str | None = None, workers: int | None = None,
             threads_per_worker: int | None = None, processes: bool | None = None,
             connect_timeout: float = CONNECT_TIMEOUT) -> Iterator[Callable]:
    """A ``map(function, items)`` on one cluster for many sweeps: started once, closed after.

    The same choice of where to run as :func:`sweep` (the cluster at ``scheduler``; else
    ``workers=1`` in this process; else a ``LocalCluster`` started for the block), but the
    cluster lives for the ``with`` block, so that many sweeps share it instead of each
    starting its own (a local cluster of processes takes seconds to start).

    Parameters
    ----------
    scheduler, workers, threads_per_worker, processes, connect_timeout
        As for :func:`sweep`.

    Returns
    -------
    contextlib.AbstractContextManager
        Entered, it gives ``map(function, items) -> list``, in order, as :func:`sweep`
        computes it.

    Raises
    ------
    ValueError, TypeError, ConnectionError, ImportError
        As :func:`sweep` for the same options (raised when the block is entered).

    Examples
    --------
    >>> from resetlab.sweep import executor
    >>> with executor(workers=1) as run:  # in this process, no Dask
    ...     run(abs, [-1, 2, -3])
    [1, 2, 3]
    """
    mode = _executor("executor", None, scheduler, workers, threads_per_worker, processes)
    connect_timeout = positive_scalar(connect_timeout, "connect_timeout", "s")
    if mode == "serial":
        yield lambda function, items: sweep(function, items, workers=1)
        return
    with _connected(mode, None, scheduler, workers, threads_per_worker, processes,
                    connect_timeout) as client:
        yield lambda function, items: sweep(function, items, client=client)


def item_seeds(seed: int, n: int) -> list[np.random.SeedSequence]:
    """``n`` independent seeds, one per item of a sweep: ``SeedSequence(seed).spawn(n)``.

    Seed ``i`` depends on ``seed`` and ``i`` only (not on ``n``, nor on which worker uses
    it), so a Monte Carlo sweep gives the same numbers on one worker and on many, and its
    first items stay the same when it is made longer.

    Parameters
    ----------
    seed : int
        The sweep's seed, >= 0.
    n : int
        Number of items, >= 0.

    Returns
    -------
    list of numpy.random.SeedSequence
        Pass one to ``numpy.random.default_rng``.

    Raises
    ------
    ValueError
        If ``seed`` or ``n`` is not an integer >= 0.

    Examples
    --------
    >>> import numpy as np
    >>> from resetlab.sweep import item_seeds
    >>> a = [np.random.default_rng(s).integers(1000) for s in item_seeds(5, 4)]
    >>> b = [np.random.default_rng(s).integers(1000) for s in item_seeds(5, 2)]
    >>> a[:2] == b
    True
    """
    seed = count(seed, "seed", 0)
    return np.random.SeedSequence(seed).spawn(count(n, "n", 0))


def _first_flexible(plant: ModalPlant) -> int:
    for i, m in enumerate(plant.modes):
        if not m.rigid:
            return i
    raise ValueError("plant has no flexible mode (omega > 0) to vary")  # pragma: no cover


def _varied(plant: ModalPlant, factors: tuple[float, float, float]) -> ModalPlant:
    """``plant`` with its first flexible mode's frequency, delay and gain times ``factors``."""
    f_mode, f_delay, f_gain = factors
    modes = list(plant.modes)
    i = _first_flexible(plant)
    m = modes[i]
    modes[i] = Mode(m.omega * f_mode, m.zeta, m.residue)
    out = plant.with_parameters(gain=plant.gain * f_gain, delay=plant.delay * f_delay,
                                modes=tuple(modes))
    out.provenance["variation"] = {"first_mode": f_mode, "delay": f_delay, "gain": f_gain}
    return out


def _check_first_mode(plant: ModalPlant, highest: float, name: str) -> None:
    """Refuse a factor that would move the first flexible mode to or past the next one (it
    would no longer be the first)."""
    i = _first_flexible(plant)
    if i + 1 < len(plant.modes) and plant.modes[i].omega * highest >= plant.modes[i + 1].omega:
        raise ValueError(f"{name} up to a factor {highest:g} moves the first mode "
                         f"({plant.modes[i].omega:.6g} rad/s) to or above the second "
                         f"({plant.modes[i + 1].omega:.6g} rad/s)")


def _check_plant(plant: object) -> ModalPlant:
    if not isinstance(plant, ModalPlant):
        raise TypeError(f"plant must be a ModalPlant; got {describe(plant)}")
    if all(m.rigid for m in plant.modes):
        raise ValueError("plant must have a flexible mode (omega > 0) to vary; got only "
                         "rigid-body modes")
    return plant


def _factors(spec: object, name: str) -> np.ndarray:
    """The relative factors of a ``(low, high, n)`` range (None: the parameter unchanged)."""
    if spec is None:
        return np.ones(1)
    if not isinstance(spec, tuple) or len(spec) != 3:
        raise TypeError(f"{name} must be a tuple (low, high, n) of relative factors and a "
                        f"count, or None; got {describe(spec)}")
    low, high = (finite_scalar(x, name) for x in spec[:2])
    n = count(spec[2], f"{name}'s n")
    if not 0 < low <= high or (n == 1 and low != high):
        raise ValueError(f"{name} must be (low, high, n) with 0 < low <= high (low == high "
                         f"when n == 1); got {describe(spec)}")
    return np.linspace(low, high, n)


def plant_grid(plant: ModalPlant, *, first_mode: tuple | None = None,
               delay: tuple | None = None, gain: tuple | None = None) -> list[ModalPlant]:
    """Every combination of relative changes of a plant's first mode, delay and gain.

    Each range is ``(low, high, n)``: ``n`` factors ``numpy.linspace(low, high, n)`` applied
    to the first flexible mode's natural frequency (its damping ratio and residue kept), to
    the delay and to the gain, through :meth:`ModalPlant.with_parameters`. The plants come
    in the order of ``itertools.product`` (first mode outermost, gain innermost); each one's
    ``provenance["variation"]`` holds its three factors. Other fields (``omega_lag``, other
    modes) are varied with ``with_parameters`` directly.

    Parameters
    ----------
    plant : ModalPlant
        The nominal plant, with a flexible mode.
    first_mode, delay, gain : tuple, optional
        ``(low, high, n)``: factors ``0 < low <= high`` and their number ``n >= 1``; None
        (default) leaves the parameter as it is.

    Returns
    -------
    list of ModalPlant
        ``n_first_mode * n_delay * n_gain`` plants.

    Raises
    ------
    TypeError
        If ``plant`` is not a ModalPlant or a range is not a 3-tuple.
    ValueError
        If a range is out of order or not positive, or moves the first mode to or above the
        second.

    Examples
    --------
    >>> from resetlab import ModalPlant, Mode
    >>> from resetlab.sweep import plant_grid
    >>> G = ModalPlant(2.0, 1e-4, 1e4, (Mode(1000.0, 0.02, 0.8), Mode(3000.0, 0.02, 0.2)))
    >>> grid = plant_grid(G, first_mode=(0.9, 1.1, 3), gain=(0.8, 1.2, 2))
    >>> len(grid), [round(p.modes[0].omega, 6) for p in grid[::2]]
    (6, [900.0, 1000.0, 1100.0])
    >>> [p.gain for p in grid[:2]], grid[1].provenance["variation"]
    ([1.6, 2.4], {'first_mode': 0.9, 'delay': 1.0, 'gain': 1.2})
    """
    plant = _check_plant(plant)
    axes = [_factors(first_mode, "first_mode"), _factors(delay, "delay"),
            _factors(gain, "gain")]
    _check_first_mode(plant, float(axes[0][-1]), "first_mode")
    return [_varied(plant, tuple(float(f) for f in fs)) for fs in itertools.product(*axes)]


def _half_width(value: object, name: str) -> float:
    w = finite_scalar(value, name)
    if not 0 <= w < 1:
        raise ValueError(f"{name} must be a relative half-width in [0, 1) (the factor is "
                         f"uniform in [1 - {name}, 1 + {name}]); got {w!r}")
    return w


def monte_carlo_plants(plant: ModalPlant, n: int, seed: int, *, first_mode: float = 0.1,
                       delay: float = 0.2, gain: float = 0.2) -> list[ModalPlant]:
    """``n`` random variations of a plant's first mode, delay and gain, one seed each.

    Plant ``i`` multiplies the first flexible mode's natural frequency, the delay and the gain
    by ``1 + w u`` with ``u`` uniform in [-1, 1) and ``w`` the parameter's half-width (in this
    order, three draws of ``numpy.random.default_rng(item_seeds(seed, n)[i]).uniform(-1, 1,
    3)``), through :meth:`ModalPlant.with_parameters`; its ``provenance["variation"]`` holds
    the factors. Plant ``i`` depends on ``seed`` and ``i`` only: the first plants of a longer
    run are the same.

    Parameters
    ----------
    plant : ModalPlant
        The nominal plant, with a flexible mode.
    n : int
        Number of plants, >= 0.
    seed : int
        Seed, >= 0 (see :func:`item_seeds`).
    first_mode, delay, gain : float
        Relative half-widths [-], in [0, 1) (0 leaves the parameter as it is).

    Returns
    -------
    list of ModalPlant
        ``n`` plants.

    Raises
    ------
    TypeError
        If ``plant`` is not a ModalPlant or a half-width not a real number.
    ValueError
        If ``n`` or ``seed`` is not an integer >= 0, a half-width is outside [0, 1), or
        ``first_mode`` could move the first mode to or above the second.

    Examples
    --------
    >>> from resetlab import ModalPlant, Mode
    >>> from resetlab.sweep import monte_carlo_plants
    >>> G = ModalPlant(2.0, 1e-4, 1e4, (Mode(1000.0, 0.02, 0.8), Mode(3000.0, 0.02, 0.2)))
    >>> plants = monte_carlo_plants(G, 100, seed=3)
    >>> all(1.6 <= p.gain <= 2.4 and 900 <= p.modes[0].omega <= 1100 for p in plants)
    True
    >>> monte_carlo_plants(G, 5, seed=3) == plants[:5]
    True
    """
    plant = _check_plant(plant)
    widths = np.array([_half_width(first_mode, "first_mode"), _half_width(delay, "delay"),
                       _half_width(gain, "gain")])
    _check_first_mode(plant, 1.0 + widths[0], "first_mode")
    out = []
    for s in item_seeds(seed, n):
        u = np.random.default_rng(s).uniform(-1.0, 1.0, 3)
        out.append(_varied(plant, tuple(float(f) for f in 1.0 + widths * u)))
    return out

