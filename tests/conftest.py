"""Shared test setup."""

from __future__ import annotations

import signal

import pytest


@pytest.fixture(autouse=True)
def _sigpipe_ignored():
    """Keep SIGPIPE ignored, as CPython sets it at start-up.

    ``gmsh.initialize()`` resets SIGPIPE to its default action in C, so after a test that opened a file
    with the gmsh package, a later write to a closed pipe (a test's dead worker process) would end the
    whole test run instead of raising BrokenPipeError.
    """
    if hasattr(signal, "SIGPIPE"):
        signal.signal(signal.SIGPIPE, signal.SIG_IGN)
    yield
    if hasattr(signal, "SIGPIPE"):
        signal.signal(signal.SIGPIPE, signal.SIG_IGN)
