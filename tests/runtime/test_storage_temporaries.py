"""storage's temporaries: made beside their target, named after it, renamed onto it."""

from __future__ import annotations

import pytest

from assembly_sim import storage
from assembly_sim.core.errors import RunError


def test_atomic_path_renames_onto_the_target_and_leaves_nothing_else(tmp_path):
    target = tmp_path / "summary.json"
    with storage.atomic_path(target, ".json") as tmp:
        assert tmp.parent == tmp_path and tmp.name.startswith(".summary.json.")
        assert tmp.name.endswith(".json.part")  # not a file a reader would take
        tmp.write_text("{}")
    assert [p.name for p in tmp_path.iterdir()] == ["summary.json"]
    assert target.read_text() == "{}"


def test_an_output_file_ends_in_its_own_suffix(tmp_path):
    with storage.Outputs() as outputs:
        tmp = outputs.file(tmp_path / "run.mp4", ".mp4")
        assert tmp.name.startswith(".run.mp4.") and tmp.name.endswith(".part.mp4")
        tmp.write_bytes(b"x")
    assert [p.name for p in tmp_path.iterdir()] == ["run.mp4"]


def test_output_folders_and_scratch_are_beside_their_target(tmp_path):
    with storage.Outputs() as outputs:
        frames = outputs.folder(tmp_path / "frames")
        scratch = outputs.scratch(tmp_path / "work")
        for tmp, name in ((frames, "frames"), (scratch, "work")):
            assert tmp.is_dir() and tmp.parent == tmp_path
            assert tmp.name.startswith(f".{name}.") and tmp.name.endswith(".part")
        (frames / "0.png").write_bytes(b"x")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["frames"]  # scratch removed
    assert (tmp_path / "frames" / "0.png").exists()


@pytest.mark.parametrize("make", ["atomic", "file", "folder", "scratch"])
def test_a_temporary_that_cannot_be_made_is_a_run_error_naming_the_target(tmp_path, make):
    (tmp_path / "file").write_text("")
    target = tmp_path / "file" / "out.json"  # its "folder" is a file, even root cannot
    with pytest.raises(RunError, match=f"{target}: cannot write it"):
        if make == "atomic":
            with storage.atomic_path(target):
                pass
        else:
            with storage.Outputs() as outputs:
                getattr(outputs, make)(target)
    assert [p.name for p in tmp_path.iterdir()] == ["file"]
