"""A stage's work computed in a forked child while this process goes on with the next stage.

Threads (:class:`~ipmcfab.slicer.geos.GeosThreads`) run the GEOS calls of a stage in
parallel, but between those calls the stage runs Python, one thread at a time. A forked child
starts with this process's memory (the modules loaded, the layers sliced), so handing it a
stage costs the fork and the pickled results only: no interpreter to start, nothing to import.

A fork copies only the thread that calls it; a lock held by any other thread would stay held
in the child for ever. So a stage forks only on Linux (macOS's system libraries are not
fork-safe, and Windows has no fork), with more than one CPU, while no other Python thread
runs (:func:`fork_is_safe`). Otherwise this process does the work itself, with the same
result.
"""

from __future__ import annotations

import gc
import os
import pickle
import signal
import struct
import sys
import threading
import warnings
from collections.abc import Callable, Iterable, Iterator
from contextlib import contextmanager, suppress
from itertools import islice
from typing import BinaryIO, TypeVar

from ipmcfab.slicer.geos import available_cpus

__all__ = ["fork_is_safe", "forked_stream"]

R = TypeVar("R")

#: Bytes the pipe from the child holds. assumption: 1 MiB, Linux's default ceiling for an
#: unprivileged process; a child that gets that far ahead waits for this process to read.
PIPE_BYTES = 1 << 20


def fork_is_safe() -> bool:
    """True on Linux with more than one CPU, while no other Python thread runs here.

    Threads that libraries start for themselves (OpenBLAS's pool, manifold3d's TBB workers)
    sit idle between the calls made from this thread, holding no lock; a child never calls
    into manifold3d, and OpenBLAS resets its pool in a child. A Python thread may hold any
    lock (the import lock, a stream's), so one is reason enough not to fork.
    """
    if not sys.platform.startswith("linux") or not hasattr(os, "fork"):
        return False
    return threading.active_count() == 1 and available_cpus() > 1


@contextmanager
def forked_stream(produce: Callable[[], Iterable[R]], fork: bool = True) -> Iterator[Iterator[R]]:
    """The items of ``produce()``, computed in a forked child while this process uses them.

    Use as ``with forked_stream(produce) as items: for item in items: ...``. ``produce`` must
    depend on nothing this process changes after the call, and its items must pickle. The
    child sends each item as soon as it is made. Without ``fork``, or when
    :func:`fork_is_safe` says no, the items are made here, one as each is asked for. A child
    that fails (an exception, a crash, a kill) is replaced here: ``produce()`` runs again in
    this process and its first items, those already received, are skipped; so an error
    surfaces here as it would without a child, and the items never depend on it. Leaving the
    ``with`` block stops the child.
    """
    if not fork or not fork_is_safe():
        yield iter(produce())
        return
    read, write = os.pipe()
    import fcntl  # Unix only: imported where a fork is known to be possible

    with suppress(OSError):  # room for the child to run ahead; the kernel caps it
        fcntl.fcntl(write, fcntl.F_SETPIPE_SZ, PIPE_BYTES)
    # Objects moved to the permanent generation are never visited by the child's collector,
    # which would otherwise write to (and so copy) every page of this process's heap.
    gc.freeze()
    try:
        with warnings.catch_warnings():
            # Python 3.12+ warns of any thread at a fork; fork_is_safe says why the libraries'
            # idle pools are no danger to a child that does not call into them.
            warnings.simplefilter("ignore", DeprecationWarning)
            pid = os.fork()
        if pid == 0:  # the child: make and send the items, then leave without any cleanup
            os.close(read)
            _child(produce, write)
    finally:
        gc.unfreeze()
    os.close(write)
    pipe = os.fdopen(read, "rb", buffering=PIPE_BYTES)
    try:
        yield _received(pipe, pid, produce)
    finally:
        pipe.close()
        _reap(pid, kill=True)


def _child(produce: Callable[[], Iterable[R]], write: int) -> None:
    status = 1
    try:
        with os.fdopen(write, "wb") as out:
            for item in produce():
                frame = pickle.dumps(item, protocol=pickle.HIGHEST_PROTOCOL)
                out.write(struct.pack("<Q", len(frame)))
                out.write(frame)
                out.flush()
            out.write(struct.pack("<Q", _END))
        status = 0
    finally:
        os._exit(status)


#: Frame length that marks the end of the child's items.
_END = 2**64 - 1


def _received(pipe: BinaryIO, pid: int, produce: Callable[[], Iterable[R]]) -> Iterator[R]:
    """The child's items as they arrive; after a failure, the rest made here."""
    count = 0
    while True:
        head = pipe.read(8)
        size = struct.unpack("<Q", head)[0] if len(head) == 8 else None
        if size == _END:
            return
        frame = pipe.read(size) if size is not None else b""
        try:
            if size is None or len(frame) != size:
                raise EOFError("the child stopped before its last item")
            item: R = pickle.loads(frame)
        except Exception:
            break
        count += 1
        yield item
    _reap(pid, kill=True)
    yield from islice(produce(), count, None)


def _reap(pid: int, kill: bool = False) -> int:
    """Wait for child ``pid`` (killing it first if asked); its exit code (negative: the signal
    that ended it). A child already reaped returns 0."""
    if kill:
        try:
            os.kill(pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
    try:
        _, status = os.waitpid(pid, 0)
    except ChildProcessError:
        return 0
    return os.waitstatus_to_exitcode(status)
