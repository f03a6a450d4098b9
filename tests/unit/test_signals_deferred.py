"""Ctrl-C and SIGTERM wait for a step that must not be cut short.

The kernel delivers a signal sent to the process to any thread that does
not block it (numpy's BLAS workers are such threads), and CPython runs
the Python handler in the main thread wherever it is. Blocking the
signal in the main thread alone (``pthread_sigmask``), as the library
once did, let such a signal through: the tests send it to another thread
on purpose.
"""

from __future__ import annotations

import signal
import threading
import time

import pytest

from finite_time_ctrl._signals import interrupts_deferred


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


def test_ctrl_c_sent_to_another_thread_waits_for_the_end(other_thread):
    steps = []
    with pytest.raises(KeyboardInterrupt):
        with interrupts_deferred():
            signal.pthread_kill(other_thread.ident, signal.SIGINT)
            _run_bytecode()
            steps.append("finished")
    assert steps == ["finished"]
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler


def test_sigterm_is_delivered_to_the_handler_it_had(other_thread):
    class Terminated(Exception):
        pass

    def terminated(signum, frame):
        raise Terminated

    old = signal.signal(signal.SIGTERM, terminated)
    try:
        steps = []
        with pytest.raises(Terminated):
            with interrupts_deferred():
                signal.pthread_kill(other_thread.ident, signal.SIGTERM)
                _run_bytecode()
                steps.append("finished")
        assert steps == ["finished"]
        assert signal.getsignal(signal.SIGTERM) is terminated
    finally:
        signal.signal(signal.SIGTERM, old)


def test_no_signal_no_change():
    before = [signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)]
    with interrupts_deferred():
        _run_bytecode(0.005)
    assert [signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)] == (
        before
    )


def test_outside_the_main_thread_it_changes_nothing():
    seen = []

    def body():
        with interrupts_deferred():
            seen.append(signal.getsignal(signal.SIGINT))

    worker = threading.Thread(target=body)
    worker.start()
    worker.join()
    assert seen == [signal.default_int_handler]
