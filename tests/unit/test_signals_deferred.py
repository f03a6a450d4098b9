"""Ctrl-C and SIGTERM wait for a step that must not be cut short.

The library declares such steps (``_critical.critical``) and installs no
handler; ``ftc``'s handlers (``cli._signals.handled``) deliver the signal
once the step is done. The kernel delivers a signal sent to the process
to any thread that does not block it (numpy's BLAS workers are such
threads), and CPython runs the Python handler in the main thread wherever
it is: the tests send it to another thread on purpose.
"""

from __future__ import annotations

import signal
import threading
import time

import pytest

from finite_time_ctrl._critical import critical
from finite_time_ctrl.cli._signals import Terminated, handled


@pytest.fixture(autouse=True)
def python_handlers():
    """Python's own handlers, whatever the test runner was started with
    (``nohup`` starts it ignoring SIGINT)."""
    old = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)}
    signal.signal(signal.SIGINT, signal.default_int_handler)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    yield
    for s, handler in old.items():
        signal.signal(s, handler)


@pytest.fixture
def other_thread():
    done = threading.Event()
    worker = threading.Thread(target=done.wait)
    worker.start()
    yield worker
    done.set()
    worker.join()


def _run_bytecode(seconds=0.05):
    """Give the main thread's pending Python handlers every chance to run."""
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        time.sleep(0.001)


@pytest.mark.parametrize(
    ("signum", "raised"),
    [(signal.SIGINT, KeyboardInterrupt), (signal.SIGTERM, Terminated)],
)
def test_a_signal_sent_to_another_thread_waits_for_the_step(
    other_thread, signum, raised
):
    steps = []
    with handled():
        with pytest.raises(raised):
            with critical():
                signal.pthread_kill(other_thread.ident, signum)
                _run_bytecode()
                steps.append("finished")
            steps.append("not reached")
    assert steps == ["finished"]
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler


def test_outside_a_step_the_signal_acts_at_once(other_thread):
    steps = []
    with handled():
        with pytest.raises(Terminated):
            signal.pthread_kill(other_thread.ident, signal.SIGTERM)
            _run_bytecode()
            steps.append("not reached")
    assert steps == []


def test_nested_steps_are_one(other_thread):
    steps = []
    with handled():
        with pytest.raises(KeyboardInterrupt):
            with critical():
                with critical():
                    signal.pthread_kill(other_thread.ident, signal.SIGINT)
                    _run_bytecode()
                steps.append("outer goes on")
    assert steps == ["outer goes on"]


def test_the_handlers_are_restored_and_the_library_installs_none():
    before = [signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)]
    with critical():  # the library alone: no handler changes
        during = [signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)]
    with handled():
        _run_bytecode(0.005)
    after = [signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)]
    assert during == before == after


def test_outside_the_main_thread_nothing_is_held():
    seen = []

    def body():
        with critical():
            from finite_time_ctrl import _critical

            seen.append(_critical.active())

    worker = threading.Thread(target=body)
    worker.start()
    worker.join()
    assert seen == [False]
