"""Rendering: files decode with the right frame count and size, pixels show the run."""

from __future__ import annotations

import imageio_ffmpeg
import numpy as np
import pytest

from assembly_sim import loads, run
from assembly_sim.config.schema import ScenarioError
from assembly_sim.render import output_kind, render_still, render_video, select_frames
from assembly_sim.render.frames import RunView
from assembly_sim.render.scene import Scene
from assembly_sim.render.synthetic import synthetic_physics_run

TINY = """
name = "tiny"
engine = "discrete"
seed = 3
steps = 12
[robots]
count = 8
delta = 0.3
[start]
shape = "circle"
center = [0.0, 0.0]
radius = 20.0
headings = "random"
[goal]
shape = "point"
center = [0.0, 0.0]
[record]
poses_every = 1
"""


@pytest.fixture(scope="module")
def physics():
    return synthetic_physics_run(samples=12)


@pytest.fixture(scope="module")
def kinematic():
    result = run(loads(TINY))
    return result.summary, result.history


def decoded(path):
    """(frames as (n, h, w, 3) uint8, (w, h)) read back with the bundled ffmpeg."""
    reader = imageio_ffmpeg.read_frames(str(path))
    meta = reader.__next__()
    w, h = meta["size"]
    frames = [np.frombuffer(f, np.uint8).reshape(h, w, 3) for f in reader]
    return np.array(frames), (w, h)


def is_red(rgb: np.ndarray) -> np.ndarray:
    rgb = rgb.astype(int)
    return (rgb[..., 0] > 150) & (rgb[..., 1] < 110) & (rgb[..., 2] < 110)


@pytest.mark.parametrize(
    "name, kind",
    [("a.mp4", "mp4"), ("b.GIF", "gif"), ("frames/", "png-dir")],
    ids=["mp4", "gif", "png-folder"],
)
def test_output_kind_by_name(name, kind):
    assert output_kind(name) == kind


@pytest.mark.parametrize("name", ["a.avi", "noext", "a.png"], ids=["avi", "none", "png"])
def test_other_names_are_errors_not_fallbacks(name):
    with pytest.raises(ScenarioError):
        output_kind(name)


def test_physics_mp4_decodes_and_shows_robots_where_the_run_says(physics, tmp_path):
    summary, history = physics
    path = render_video(summary, history, tmp_path / "run.mp4", fps=10)
    assert imageio_ffmpeg.count_frames_and_secs(str(path))[0] == 12
    frames, size = decoded(path)
    assert size == (640, 640) and frames.shape == (12, 640, 640, 3)
    scene = Scene(RunView.from_run(summary, history))
    r = summary["world"]["robot_radius"]
    for i in (0, 7, 11):
        # half a radius behind each centre: inside the disc, clear of the heading tick
        back = history["theta"][i] + np.pi
        x = history["x"][i] + 0.5 * r * np.cos(back)
        y = history["y"][i] + 0.5 * r * np.sin(back)
        col, row = scene.to_pixels(x, y)
        hits = is_red(frames[i][row.round().astype(int), col.round().astype(int)])
        assert hits.all(), f"frame {i}: robots not red at their positions"
    # the inside corner of the box holds no robot: not red
    col, row = scene.to_pixels(np.array([-39.0]), np.array([1.0]))
    assert not is_red(frames[5][int(row[0]), int(col[0])])


def test_gif_decodes_with_frame_count_and_size(physics, tmp_path):
    summary, history = physics
    path = render_video(summary, history, tmp_path / "run.gif", fps=10, size=(320, 240))
    frames, size = decoded(path)
    assert size == (320, 240) and len(frames) == 12


def test_png_folder_holds_one_png_per_frame(physics, tmp_path):
    summary, history = physics
    path = render_video(summary, history, f"{tmp_path}/frames/", stride=2, size=(128, 128))
    names = sorted(p.name for p in path.iterdir())
    assert names == [f"frame_{i:06d}.png" for i in range(7)]  # 0, 2, ..., 10 and the last, 11
    with pytest.raises(ScenarioError, match="not an empty folder"):
        render_video(summary, history, f"{tmp_path}/frames/", size=(128, 128))


def test_kinematic_mp4_and_pixels(kinematic, tmp_path):
    summary, history = kinematic
    path = render_video(summary, history, tmp_path / "k.mp4", trails=[0, 3])
    assert imageio_ffmpeg.count_frames_and_secs(str(path))[0] == 13
    view = RunView.from_run(summary, history)
    scene = Scene(view, glyph="point")
    pixels = np.asarray(scene.frame(6))[..., :3]
    col, row = scene.to_pixels(history["x"][6], history["y"][6])
    assert is_red(pixels[row.round().astype(int), col.round().astype(int)]).all()


def test_error_mid_render_leaves_no_file(physics, tmp_path, monkeypatch):
    summary, history = physics
    calls = {"n": 0}
    original = Scene.frame

    def failing(self, i):
        calls["n"] += 1
        if calls["n"] == 4:
            raise KeyboardInterrupt
        return original(self, i)

    monkeypatch.setattr(Scene, "frame", failing)
    for name in ("v.mp4", "v.gif", "pngs/"):
        calls["n"] = 0
        with pytest.raises(KeyboardInterrupt):
            render_video(summary, history, f"{tmp_path}/{name}", size=(128, 128))
    assert list(tmp_path.iterdir()) == []


def test_stride_must_fit_what_was_recorded(physics):
    summary, history = physics
    sparse = {**history, **{k: v[::3] for k, v in history.items()
                            if k in ("pose_step", "x", "y", "theta", "goal_x", "goal_y",
                                     "parts", "time", "phase")}}
    view = RunView.from_run(summary, sparse)
    assert list(view.pose_step[select_frames(view, 6)]) == [0, 6, 9]
    with pytest.raises(ScenarioError, match="multiple of 3"):
        select_frames(view, 2)


def test_start_and_end_only_is_a_clear_error(kinematic, tmp_path):
    summary, history = kinematic
    ends = {**history, **{k: history[k][[0, -1]]
                          for k in ("pose_step", "x", "y", "theta", "goal_x", "goal_y")}}
    with pytest.raises(ScenarioError, match="re-run it with --video"):
        render_video(summary, ends, tmp_path / "x.mp4")


def test_still_png_of_a_physics_frame(physics, tmp_path):
    import matplotlib.image

    summary, history = physics
    path = render_still(summary, history, tmp_path / "still.png", frame=-1, size=(400, 300))
    assert matplotlib.image.imread(path).shape[:2] == (300, 400)
    with pytest.raises(ScenarioError, match="--frame 99"):
        render_still(summary, history, tmp_path / "s.png", frame=99)


def test_obstacles_and_missing_world_block(kinematic, physics):
    summary, history = kinematic
    with_obstacles = {**summary, "obstacles": [{"x": 5.0, "y": 5.0, "radius": 2.0}, [1, 2, 3]]}
    assert RunView.from_run(with_obstacles, history).obstacles.shape == (2, 3)
    psummary, phistory = physics
    no_world = {k: v for k, v in psummary.items() if k != "world"}
    with pytest.raises(ScenarioError, match="no 'world' block"):
        RunView.from_run(no_world, phistory)
