"""A large run's history.npz: written without numpy's copies, byte for byte np.savez's."""

from __future__ import annotations

import io
import zipfile

import numpy as np

from assembly_sim.storage import write_npz_stored


def _members(data: bytes) -> dict[str, bytes]:
    with zipfile.ZipFile(io.BytesIO(data)) as zf:
        return {info.filename: zf.read(info) for info in zf.infolist()}


def test_write_npz_stored_writes_the_bytes_of_savez() -> None:
    rng = np.random.default_rng(3)
    goal = rng.random((7, 2))
    arrays = {
        "x": rng.random((3, 7)),                       # C-contiguous 2-D
        "goal_x": np.broadcast_to(goal[:, 0].copy(), (3, 7)),  # one row broadcast
        "final_goal_x": goal[:, 0],                    # strided 1-D view
        "command_kind": np.array([0, 1, 0], dtype=np.int8),
        "flags": np.array([True, False]),
        "empty": np.zeros((0, 4)),
        "scalar": np.float64(2.5),
        "fortran": np.asfortranarray(rng.random((4, 5))),  # numpy's own writer
        "steps": np.arange(5),
    }
    ours, theirs = io.BytesIO(), io.BytesIO()
    write_npz_stored(ours, arrays)
    np.savez(theirs, **arrays)
    assert _members(ours.getvalue()) == _members(theirs.getvalue())
    with np.load(io.BytesIO(ours.getvalue())) as back:
        assert list(back.files) == list(arrays)
        for key, value in arrays.items():
            np.testing.assert_array_equal(back[key], value)


def test_the_kernel_loads_without_scipy_linalg_and_numba_keeps_blas() -> None:
    """numba's BLAS probe (scipy.linalg, ~0.1 s of every fast run's process) is skipped,
    and np.dot in numba still compiles against BLAS afterwards."""
    import subprocess
    import sys

    code = (
        "import sys, numpy as np\n"
        "from assembly_sim.kinematic.fast import run_steps\n"
        "x = np.zeros(8)\n"
        "run_steps(x, x.copy(), x.copy(), x + 1, x + 1, x + 1, x + 1, 2)\n"
        "print('scipy.linalg' in sys.modules)\n"
        "import numba\n"
        "dot = numba.njit(lambda a, b: np.dot(a, b))\n"
        "print(dot(np.ones((3, 3)), np.ones(3))[0])\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, timeout=120).stdout.split()
    assert out == ["False", "3.0"]
