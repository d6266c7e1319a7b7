"""Fixtures shared by the runtime's tests."""

from __future__ import annotations

import pytest

from dsm_runtime import rclpy_compat as rclpy
from dsm_runtime.rclpy_compat.signals import SignalHandlerOptions


@pytest.fixture
def context(monkeypatch):
    """An initialised context of its own on the in-process transport."""
    monkeypatch.setenv('DSM_TRANSPORT', 'inprocess')
    ctx = rclpy.Context()
    rclpy.init(args=[], context=ctx, signal_handler_options=SignalHandlerOptions.NO)
    yield ctx
    rclpy.try_shutdown(context=ctx)
