"""Long calls: progress callbacks, Ctrl-C, the GIL released, and a forked child."""

from __future__ import annotations

import multiprocessing
import os
import signal
import threading
import time

import numpy as np
import pytest
import radiosity as rad


def slow_view_factors(progress: rad.Progress | None = None) -> None:
    """About two minutes of form factors on two cores: long enough to interrupt."""
    rad.view_factors(
        rad.scenes.cornell_box(),
        elements=3000,
        rays_per_pair=256,
        emitter_rays_per_pair=256,
        progress=progress,
    )


def test_progress_reports_each_stage_from_start_to_end() -> None:
    calls: list[tuple[str, int, int]] = []
    sol = rad.solve(
        rad.scenes.cornell_box(),
        quality="draft",
        elements=300,
        progress=lambda *args: calls.append(args),
    )
    stages = list(dict.fromkeys(stage for stage, _, _ in calls))
    assert stages == ["form factors", "solve (gauss-seidel)"]
    for stage in stages:
        seen = [(done, total) for s, done, total in calls if s == stage]
        assert seen[0][0] == 0
        assert seen[-1][0] == seen[-1][1] > 0
        assert all(0 <= done <= total for done, total in seen)
        assert [d for d, _ in seen] == sorted(d for d, _ in seen)
    render_calls: list[tuple[str, int, int]] = []
    sol.render(width=32, height=32, progress=lambda *args: render_calls.append(args))
    assert render_calls[0][1] == 0
    assert render_calls[-1][1] == render_calls[-1][2] > 0


def test_an_exception_in_the_callback_cancels_the_work_and_is_raised() -> None:
    class StopError(Exception):
        pass

    def stop(stage: str, done: int, total: int) -> None:
        if done > 0:
            raise StopError(stage)

    start = time.perf_counter()
    with pytest.raises(StopError, match="form factors"):
        slow_view_factors(progress=stop)
    assert time.perf_counter() - start < 3.0  # the whole call takes far longer


def test_ctrl_c_raises_keyboard_interrupt_promptly() -> None:
    # Python's own SIGINT handler, even where the test runner was started with SIGINT
    # ignored (a background job of a non-interactive shell is).
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    timer = threading.Timer(0.5, os.kill, (os.getpid(), signal.SIGINT))
    timer.start()
    start = time.perf_counter()
    try:
        with pytest.raises(KeyboardInterrupt):
            slow_view_factors()
    finally:
        timer.cancel()
        signal.signal(signal.SIGINT, previous)
    assert time.perf_counter() - start < 2.5
    # The engine is usable afterwards.
    assert rad.view_factors(rad.scenes.furnace(), elements=60).shape == (6, 6)


def test_other_python_threads_run_during_a_long_call() -> None:
    ticks = 0
    running = True

    def tick() -> None:
        nonlocal ticks
        while running:
            ticks += 1
            time.sleep(0.001)

    thread = threading.Thread(target=tick)
    thread.start()
    try:
        rad.view_factors(rad.scenes.cornell_box(), elements=800)
    finally:
        running = False
        thread.join()
    assert ticks > 50


def _child_solve(queue: multiprocessing.Queue[list[float]]) -> None:
    sol = rad.solve(rad.scenes.furnace(), quality="draft", elements=200)
    queue.put(sol.surface_radiosity[:, 0].tolist())


def test_a_forked_child_solves_without_the_parents_thread_pool() -> None:
    # The parent's rayon pool exists (started by this solve); a forked child must not use it.
    parent = rad.solve(rad.scenes.furnace(), quality="draft", elements=200).surface_radiosity[:, 0]
    context = multiprocessing.get_context("fork")
    queue: multiprocessing.Queue[list[float]] = context.Queue()
    child = context.Process(target=_child_solve, args=(queue,))
    child.start()
    child.join(timeout=60)
    if child.is_alive():
        child.kill()
        pytest.fail("the forked child hung")
    assert child.exitcode == 0
    assert np.array_equal(np.array(queue.get(timeout=5)), parent)
