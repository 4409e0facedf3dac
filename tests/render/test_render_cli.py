"""The render commands end to end, their input errors, and import hygiene."""

from __future__ import annotations

import subprocess
import sys

import imageio_ffmpeg
import numpy as np
import pytest

from assembly_sim.cli import main
from assembly_sim.render.synthetic import synthetic_physics_run
from assembly_sim.runtime.loop import Result
from assembly_sim.storage import write_result

from .test_render import TINY


@pytest.fixture
def scenario(tmp_path):
    path = tmp_path / "tiny.toml"
    path.write_text(TINY.replace("[record]\nposes_every = 1\n", ""), encoding="utf-8")
    return path


@pytest.fixture
def saved_physics(tmp_path):
    summary, history = synthetic_physics_run(samples=10)
    return write_result(Result(summary, history), tmp_path / "phys")


def test_run_with_video_records_the_stride_and_renders(scenario, tmp_path, capsys):
    out = tmp_path / "run"
    video = tmp_path / "v.mp4"
    assert main(["run", str(scenario), "--out", str(out), "--video", str(video),
                 "--stride", "3", "--fps", "12"]) == 0
    assert imageio_ffmpeg.count_frames_and_secs(str(video))[0] == 5  # steps 0, 3, ..., 12
    with np.load(out / "history.npz") as data:
        assert list(data["pose_step"]) == [0, 3, 6, 9, 12]
    assert f"wrote {video}" in capsys.readouterr().out


def test_render_saved_run_to_gif_and_still_and_plot(saved_physics, tmp_path):
    gif, still = tmp_path / "p.gif", tmp_path / "p.png"
    assert main(["render", str(saved_physics), "--video", str(gif), "--size", "200x200",
                 "--still", str(still), "--frame", "-1", "--quiet"]) == 0
    assert imageio_ffmpeg.count_frames_and_secs(str(gif))[0] == 10
    assert still.stat().st_size > 0
    assert main(["plot", str(saved_physics), "--quiet"]) == 0
    assert (saved_physics / "errors.png").stat().st_size > 0


@pytest.mark.parametrize(
    "args, message",
    [
        (["render", "{tmp}/nope", "--video", "{tmp}/a.mp4"], "no such run directory"),
        (["render", "{run}", "--video", "{tmp}/a.avi"], "unknown output type"),
        (["render", "{run}", "--video", "{tmp}/a.png"], "use --still"),
        (["render", "{run}", "--video", "{tmp}/a.mp4", "--fps", "0"], "--fps 0"),
        (["render", "{run}", "--video", "{tmp}/a.mp4", "--fps", "fast"], "--fps fast"),
        (["render", "{run}", "--video", "{tmp}/a.mp4", "--size", "641x480"], "--size"),
        (["render", "{run}", "--video", "{tmp}/a.mp4", "--stride", "0"], "--stride 0"),
        (["render", "{run}", "--video", "{tmp}/a.mp4", "--trails", "a"], "--trails"),
        (["render", "{run}"], "nothing to do"),
        (["render", "{run}", "--still", "{tmp}/s.jpg"], "a still is a PNG"),
        (["plot", "{tmp}/nope"], "no such run directory"),
        (["plot", "{run}", "--out", "{tmp}/e.svg"], "plots are PNG"),
        (["run", "{scenario}", "--out", "{tmp}/r", "--video", "{tmp}/x.webm"], "unknown"),
    ],
    ids=["missing-dir", "avi", "png-video", "fps-0", "fps-word", "odd-size", "stride-0",
         "trails", "no-output", "still-jpg", "plot-missing", "plot-svg", "run-webm"],
)
def test_bad_input_is_one_line_exit_2(args, message, saved_physics, scenario, tmp_path,
                                      capsys):
    subs = {"{tmp}": str(tmp_path), "{run}": str(saved_physics), "{scenario}": str(scenario)}
    argv = []
    for a in args:
        for key, value in subs.items():
            a = a.replace(key, value)
        argv.append(a)
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("assembly-sim: error:") and "\n" not in err and message in err
    assert not (tmp_path / "r").exists()  # a bad --video is caught before the run


def test_no_matplotlib_without_video(scenario, tmp_path):
    code = (
        "import sys\n"
        "import assembly_sim\n"
        "assert 'matplotlib' not in sys.modules, 'import assembly_sim'\n"
        "from assembly_sim.cli import main\n"
        f"assert main(['run', {str(scenario)!r}, '--out', {str(tmp_path / 'o')!r},"
        " '--quiet']) == 0\n"
        "bad = sorted(m for m in sys.modules if m.startswith('matplotlib'))\n"
        "assert not bad, bad[:5]\n"
    )
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=120)
    assert proc.returncode == 0, proc.stderr


def test_ctrl_c_mid_render_leaves_no_video(tmp_path):
    """A real SIGINT while frames are being encoded: exit 130 and nothing under the name."""
    import signal
    import time

    summary, history = synthetic_physics_run(samples=3000)
    run_dir = write_result(Result(summary, history), tmp_path / "big")
    video = tmp_path / "big.mp4"
    proc = subprocess.Popen(
        [sys.executable, "-m", "assembly_sim", "render", str(run_dir), "--video", str(video)],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )
    deadline = time.monotonic() + 60
    while not list(tmp_path.glob(".big.mp4.*")) and time.monotonic() < deadline:
        time.sleep(0.05)
    time.sleep(0.3)  # some frames into the file
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert "interrupted" in err
    assert not video.exists()
    assert not list(tmp_path.glob(".*big.mp4.*"))  # nor a temporary
