"""Benchmark the renderer against the naive way, on the same frames, in one process.

    .venv/bin/python tools/bench_render.py [--frames 300] [--size 640x640] [--run DIR]

Run data: the bundled hexagon assembly run (``scenarios/assembly_hexagon.toml`` run
through the library with poses recorded at the video stride) when that scenario and the
physics engine exist; otherwise a synthetic physics history of the same size (6 robots,
3 parts, 2601 pose samples). The output says which one it used.

Both ways draw the same pose samples with the same artists at the same size and end in
the same H.264 MP4 settings:

- naive: per frame a new ``Figure`` (Agg), a full draw and ``savefig`` to a PNG; then
  the bundled ffmpeg encodes the PNG sequence. (Its artists are already collections, so
  this naive path is faster than a patch-per-robot one: the ratio is conservative.)
- real: ``assembly_sim.render.render_video``: one figure, a cached background, the
  animated collections updated in place and blitted, RGBA piped to ffmpeg as it goes.

Times are wall-clock and include figure set-up and encoding.
"""

from __future__ import annotations

import argparse
import math
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
HEXAGON = ROOT / "scenarios" / "assembly_hexagon.toml"


def hexagon_or_synthetic(frames: int):
    """``(summary, history, stride, source)`` for about ``frames`` frames."""
    from assembly_sim import load, run
    from assembly_sim.config.schema import ScenarioError

    why = f"{HEXAGON.relative_to(ROOT)} does not exist"
    if HEXAGON.exists():
        try:
            scenario = load(HEXAGON)
            stride = max(1, math.ceil(scenario.steps / frames))
            from dataclasses import replace

            scenario = replace(scenario, record=replace(scenario.record, poses_every=stride))
            began = time.perf_counter()
            result = run(scenario)
            source = (f"hexagon run {HEXAGON.relative_to(ROOT)} ({scenario.steps} control "
                      f"steps, simulated in {time.perf_counter() - began:.1f} s)")
            return result.summary, result.history, stride, source
        except (ScenarioError, KeyError, NotImplementedError) as err:
            why = f"{HEXAGON.relative_to(ROOT)} could not be run ({err})"
    from assembly_sim.render.synthetic import synthetic_physics_run

    summary, history = synthetic_physics_run(samples=2601)
    stride = max(1, math.ceil(2600 / frames))
    source = (f"FALLBACK: synthetic physics history (6 robots, 3 parts, 2601 samples), "
              f"because {why}")
    return summary, history, stride, source


def naive(summary, history, stride: int, size: tuple[int, int], fps: float, out: Path) -> int:
    """New figure + savefig per frame, then encode the PNGs; returns the frame count."""
    import imageio_ffmpeg

    from assembly_sim.render.frames import RunView, select_frames
    from assembly_sim.render.scene import Scene

    view = RunView.from_run(summary, history)
    frames = select_frames(view, stride)
    with tempfile.TemporaryDirectory() as tmp:
        for n, i in enumerate(frames):
            scene = Scene(view, size, animated=False)
            scene.update(int(i))
            scene.fig.savefig(f"{tmp}/frame_{n:06d}.png", format="png")
        subprocess.run(
            [imageio_ffmpeg.get_ffmpeg_exe(), "-hide_banner", "-loglevel", "error", "-y",
             "-r", f"{fps:g}", "-i", f"{tmp}/frame_%06d.png", "-c:v", "libx264",
             "-pix_fmt", "yuv420p", "-preset", "veryfast", "-crf", "23", str(out)],
            check=True,
        )
    return len(frames)


def main(argv: list[str] | None = None) -> int:
    from assembly_sim.render import parse_size, render_video

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=300, help="about this many frames (300)")
    ap.add_argument("--size", default="640x640", help="frame size (640x640)")
    ap.add_argument("--fps", type=float, default=30.0)
    ap.add_argument("--run", metavar="DIR", help="use this saved run instead (e.g. a hexagon "
                    "run written by `assembly-sim run ... --out DIR`)")
    args = ap.parse_args(argv)
    size = parse_size(args.size)
    if args.run:
        from assembly_sim.render.frames import RunView
        from assembly_sim.storage import read_history, read_summary

        summary, history = read_summary(args.run), read_history(args.run)
        view = RunView.from_run(summary, history)
        every = max(view.recorded_every(), 1)
        stride = every * max(1, math.ceil(view.samples / args.frames))
        source = f"saved run {args.run} ({summary.get('scenario')}, {view.samples} samples)"
    else:
        summary, history, stride, source = hexagon_or_synthetic(args.frames)
    print(f"data: {source}")
    with tempfile.TemporaryDirectory() as tmp:
        began = time.perf_counter()
        n = naive(summary, history, stride, size, args.fps, Path(tmp) / "naive.mp4")
        t_naive = time.perf_counter() - began
        began = time.perf_counter()
        render_video(summary, history, Path(tmp) / "real.mp4", fps=args.fps, stride=stride,
                     size=size)
        t_real = time.perf_counter() - began
    fps_naive, fps_real = n / t_naive, n / t_real
    print(f"frames: {n} at {size[0]}x{size[1]}, H.264 yuv420p (libx264 veryfast, crf 23)")
    print(f"naive (new figure + savefig per frame, then encode): {fps_naive:7.1f} frames/s")
    print(f"real  (blitted collections piped to ffmpeg):         {fps_real:7.1f} frames/s")
    print(f"ratio: {fps_real / fps_naive:.1f}x (target >= 10x)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
