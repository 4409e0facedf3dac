"""The live view's frame loop, driven headless on an Agg figure, frame by frame."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from assembly_sim import Run, load
from assembly_sim.render import view as view_module
from assembly_sim.render.live import LiveScene, read_state
from assembly_sim.render.view import SPEEDS, ViewLoop

SIZE = (240, 240)


def _figure() -> Figure:
    fig = Figure(figsize=(SIZE[0] / 100, (SIZE[1] + view_module.STATUS) / 100), dpi=100)
    FigureCanvasAgg(fig)
    return fig


def _reference_frames(name, overrides, steps_wanted):
    """Frames of the same scenario drawn from a second, independent run."""
    run = Run(load(name, overrides))
    run.reset()
    scene = LiveScene(run, size=SIZE)
    frames = {0: scene.draw(read_state(run))}
    while not run.done:
        run.step()
        state = read_state(run)
        scene.note(state)
        if run.k in steps_wanted:
            frames[run.k] = scene.draw(state)
    return frames


@pytest.mark.parametrize("name, overrides", [
    ("thesis/robotics_to_illinois", {"steps": 12, "robots.count": 20}),
    ("assembly_hexagon", {"steps": 6}),
])
def test_frame_loop_steps_the_run_and_draws_each_state(name, overrides):
    run = Run(load(name, overrides))
    loop = ViewLoop(run, _figure(), size=SIZE, speed=2)
    frames = {0: loop.frame}
    while loop.tick():
        frames[run.k] = loop.frame
    frames[run.k] = loop.frame
    assert run.done and sorted(frames) == list(range(0, overrides["steps"] + 1, 2))
    assert loop.frames == overrides["steps"] // 2
    # each frame is the state of that step: an independent run draws the same pixels
    reference = _reference_frames(name, overrides, set(frames))
    for k, frame in frames.items():
        np.testing.assert_array_equal(frame, reference[k], err_msg=f"step {k}")
    assert not np.array_equal(frames[0], frames[max(frames)])
    # what the window shows is the frame
    np.testing.assert_array_equal(np.asarray(loop.image.get_array()), frames[max(frames)])


def test_keys_pause_single_step_and_change_speed():
    run = Run(load("thesis/robotics_to_illinois", {"steps": 40, "robots.count": 10}))
    loop = ViewLoop(run, _figure(), size=SIZE, speed=5)
    loop.tick()
    assert run.k == 5
    loop.on_key(" ")  # pause: ticks draw nothing new
    before = loop.frame.copy()
    for _ in range(3):
        loop.tick()
    assert run.k == 5 and loop.frames == 1
    np.testing.assert_array_equal(loop.frame, before)
    assert "paused" in loop.status.get_text()
    loop.on_key("n")
    loop.tick()
    assert run.k == 6 and loop.frames == 2
    loop.on_key("right")
    loop.on_key("right")
    loop.tick()
    assert run.k == 8
    loop.on_key(" ")  # resume at 5 steps a frame, then faster and slower
    loop.on_key("+")
    assert loop.speed == 10
    loop.tick()
    assert run.k == 18
    loop.on_key("-")
    loop.on_key("-")
    assert loop.speed == 2
    for _ in range(3):
        loop.on_key("-")
    assert loop.speed == SPEEDS[0] == 1
    while loop.tick():
        pass
    assert run.k == 40 and "done" in loop.status.get_text()


def test_show_wires_keys_and_timer_to_the_loop(monkeypatch):
    """show() with the window faked: its timer drives tick, its key events drive on_key."""
    import matplotlib.pyplot as plt
    from matplotlib.backend_bases import KeyEvent

    monkeypatch.setattr(view_module, "_interactive", lambda backend: True)
    seen = {}

    def fake_show():
        fig = plt.gcf()
        timer = seen["timer"]
        KeyEvent("key_press_event", fig.canvas, key=" ")._process()
        for _ in range(2):
            for callback, args, kwargs in timer.callbacks:
                callback(*args, **kwargs)
        seen["paused_at"] = seen["loop"].run.k
        KeyEvent("key_press_event", fig.canvas, key=" ")._process()
        for _ in range(10):
            for callback, args, kwargs in timer.callbacks:
                callback(*args, **kwargs)
        plt.close(fig)

    real_loop = view_module.ViewLoop

    def spy_loop(*args, **kwargs):
        seen["loop"] = loop = real_loop(*args, **kwargs)
        fig = args[1]
        real_timer = fig.canvas.new_timer

        def new_timer(*a, **k):
            seen["timer"] = timer = real_timer(*a, **k)
            return timer

        fig.canvas.new_timer = new_timer
        return loop

    monkeypatch.setattr(view_module, "ViewLoop", spy_loop)
    monkeypatch.setattr(plt, "show", fake_show)
    run = Run(load("thesis/robotics_to_illinois", {"steps": 6, "robots.count": 5}))
    loop = view_module.show(run, size=(160, 160), speed=1)
    assert seen["paused_at"] == 0  # paused before the first tick
    assert run.k == 6 and loop.frames == 6


def test_view_without_a_display_is_one_line_exit_2(tmp_path):
    proc = subprocess.run(
        [sys.executable, "-m", "assembly_sim", "view", "thesis/robotics_to_illinois"],
        capture_output=True, text=True, env={"MPLBACKEND": "Agg", "PATH": "/usr/bin"},
        cwd=tmp_path, timeout=120)
    assert proc.returncode == 2
    assert proc.stderr.count("\n") == 1 and "view needs a window" in proc.stderr


@pytest.mark.parametrize("args, message", [
    (["thesis/point_to_point"], "view does not apply to the continuous engine"),
    (["assembly_hexagon", "--trails", "0"], "--trails does not apply to the physics engine"),
    (["thesis/robotics_to_illinois", "--speed", "0"], "--speed 0"),
])
def test_view_refuses_what_does_not_apply(args, message, capsys):
    from assembly_sim.cli import main

    assert main(["view", *args]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1
