"""Regenerate the binary hostile inputs under ``cases/`` (run by hand, not by pytest).

    python tests/hostile/make_cases.py RUN_DIR

``RUN_DIR`` is a run of ``cases/disc.toml`` with ``--set record.poses_every=1`` (10 robots,
20 steps); each file below is a deliberately broken ``history.npz`` derived from it. The
files are committed, so the corpus never depends on this script; it documents how each one
was made.
"""

from __future__ import annotations

import io
import struct
import sys
import zipfile
from pathlib import Path

import numpy as np

CASES = Path(__file__).resolve().parent / "cases"


def _npy_header(shape: tuple[int, ...], descr: str = "<f8") -> bytes:
    """A version 1.0 .npy header that claims ``shape`` (the data after it may be missing)."""
    text = f"{{'descr': '{descr}', 'fortran_order': False, 'shape': {shape}, }}"
    pad = 64 - (10 + len(text) + 1) % 64
    text = text + " " * pad + "\n"
    return b"\x93NUMPY\x01\x00" + struct.pack("<H", len(text)) + text.encode("latin1")


def _save(name: str, arrays: dict[str, np.ndarray], allow_pickle: bool = False) -> None:
    buf = io.BytesIO()
    if allow_pickle:
        np.savez(buf, **arrays)  # object arrays are pickled by np.save
    else:
        np.savez_compressed(buf, **arrays)
    (CASES / name).write_bytes(buf.getvalue())


def main(run_dir: str) -> None:
    with np.load(Path(run_dir) / "history.npz") as data:
        good = {k: data[k] for k in data.files}
    nan = dict(good, x=np.full_like(good["x"], np.nan))
    _save("history_nan.npz", nan)
    _save("history_inf.npz", dict(good, mean_distance=np.full_like(good["mean_distance"],
                                                                   np.inf)))
    _save("history_object.npz", dict(good, x=np.array([object()] * 3, dtype=object)),
          allow_pickle=True)
    _save("history_junk_keys.npz", {"junk": np.zeros(3)})
    _save("history_shapes.npz", dict(good, y=good["y"][:3, :4]))
    _save("history_1d.npz", dict(good, x=good["x"][:, 0]))
    _save("history_strings.npz", dict(good, x=np.array(["a", "b"])))
    _save("history_empty.npz", {})
    _save("history_pose_step_float.npz", dict(good, pose_step=np.full(21, 1e300)))
    # A member whose header claims 10^12 float64 (8 TB) but holds no data.
    with zipfile.ZipFile(CASES / "history_huge_header.npz", "w") as z:
        for key, value in good.items():
            if key != "x":
                buf = io.BytesIO()
                np.save(buf, value)
                z.writestr(f"{key}.npy", buf.getvalue())
        z.writestr("x.npy", _npy_header((10**12,)))


if __name__ == "__main__":
    main(sys.argv[1])
