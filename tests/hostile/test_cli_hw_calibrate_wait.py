"""``hw calibrate --wait``: out-of-range waits are refused before anything is sent, and an
unusable calibration is one short line."""

from __future__ import annotations

import pytest

from assembly_sim.cli import main


@pytest.mark.parametrize("wait", ["0", "-1", "61", "nan", "inf"])
def test_a_wait_out_of_range_is_refused_up_front(wait, tmp_path, capsys):
    with pytest.raises(SystemExit) as exit_:
        main(["hw", "calibrate", "segbot_box", "--wait", wait, "--out", str(tmp_path / "c")])
    assert exit_.value.code == 2
    err = capsys.readouterr().err
    assert "--wait" in err and "out of range" in err
    assert err.count("\n") == 1
    assert not (tmp_path / "c").exists()  # nothing sent, nothing written


def test_an_unusable_calibration_is_one_short_line(tmp_path, capsys):
    code = main(["hw", "calibrate", "segbot_box", "--wait", "0.05", "--quiet",
                 "--out", str(tmp_path / "c")])
    assert code == 3
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and len(err) < 250, err
    assert err.startswith("assembly-sim: error: calibration unusable: 4 of 4 robots did not "
                          "move (robot 0"), err
    assert "longer --wait" in err and '"' not in err
