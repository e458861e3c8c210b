"""Living with numba's compiled kernels: a notice when they compile, and Ctrl-C that ends a compiled call cleanly.

Why the notice: the first run compiles every kernel (about 12 s of silence); later runs load them from
numba's cache. numba reports a real compilation (never a cache load) as a "numba:compile" event, so the notice
appears exactly when the wait happens.

Why the interrupt guard: CPython runs the Python-level SIGINT handler at the next bytecode it executes. During a
long compiled call that is none; the first Python code after it is numba's own `_numba_unpickle`, which the
native wrapper calls while it boxes the arrays the call returns. The KeyboardInterrupt raised there cannot pass
through the wrapper and surfaces as "SystemError: ... returned a result with an exception set". Inside
`deferred_interrupt()` a Ctrl-C only sets a flag, the call returns normally, and the KeyboardInterrupt is
raised from Python as soon as the block ends (at once while numba is compiling, which is Python code).
"""

from __future__ import annotations

import signal
import threading
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from types import FrameType

from numba.core import event

COMPILE_EVENT = "numba:compile"


class _Compilations(event.Listener):
    """Tracks whether numba is compiling, and tells the callbacks about the first compilation."""

    def __init__(self) -> None:
        self.depth = 0
        self.notice: Callable[[], None] | None = None

    def on_start(self, ev: event.Event) -> None:
        self.depth += 1
        notice, self.notice = self.notice, None
        if notice is not None:
            notice()

    def on_end(self, ev: event.Event) -> None:
        self.depth -= 1


_compilations = _Compilations()
event.register(COMPILE_EVENT, _compilations)


def on_next_compile(notice: Callable[[], None] | None) -> None:
    """Call `notice` once, when numba next compiles a kernel in this process (cache loads do not count).

    A later call replaces a notice that has not fired yet; None cancels it.
    """
    _compilations.notice = notice


@contextmanager
def deferred_interrupt() -> Iterator[None]:
    """Hold a Ctrl-C that arrives inside the block until the block ends; see the module docstring.

    Only in the main thread and only over Python's default handler (a SIGINT that is ignored, or handled by
    someone else, stays as it was).
    """
    if threading.current_thread() is not threading.main_thread() or (
        signal.getsignal(signal.SIGINT) is not signal.default_int_handler
    ):
        yield
        return
    pending = False

    def hold(signum: int, frame: FrameType | None) -> None:
        nonlocal pending
        if _compilations.depth:
            raise KeyboardInterrupt
        pending = True

    signal.signal(signal.SIGINT, hold)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, signal.default_int_handler)
    if pending:
        raise KeyboardInterrupt
