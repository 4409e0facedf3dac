"""log.jsonl: one strict-JSON line per record, flushed as written, closed on error."""

import json
import math

import numpy as np
import pytest

from assembly_sim import Translate, Turn
from assembly_sim.hardware import ManualClock
from assembly_sim.hardware.mocap import Body, MocapFrame
from assembly_sim.hardware.packets import encode
from assembly_sim.hardware.runlog import RunLog, read_log

FRAME = MocapFrame(7, (Body(1, (0.5, 0.1, -0.2), (0.0, 0.0, 0.0, 1.0)),
                       Body(3, (1.0, 0.1, 0.4), (0.0, 0.6, 0.0, 0.8))))


def lines(path):
    return [json.loads(line) for line in path.read_text().splitlines()]


def test_records_commands_and_frames_with_times(tmp_path):
    clock = ManualClock(2.0)
    path = tmp_path / "log.jsonl"
    with RunLog(path, {"scenario": "box", "links": ["loop://"]}, clock=clock) as log:
        log.command(encode(Turn(math.pi / 2)), Turn(math.pi / 2), links=4)
        clock.sleep(1.5)
        log.frame(FRAME, np.array([[0.5, 0.2, 1.57], [1.0, -0.4, 0.3]]))
        log.command(encode(Translate(0.3048)), Translate(0.3048), t=9.0)
    start, turn, frame, drive, end = lines(path)
    assert start == {"type": "start", "t": 2.0, "version": 1, "scenario": "box",
                     "links": ["loop://"]}
    assert turn == {"type": "command", "t": 2.0, "bytes": "fd4c9d9dff", "command": "turn",
                    "value": math.pi / 2, "links": 4}
    assert frame["t"] == 3.5 and frame["frame"] == 7 and frame["ids"] == [1, 3]
    assert frame["positions"][1] == [1.0, 0.1, 0.4]
    assert frame["quaternions"][1] == [0.0, 0.6, 0.0, 0.8]
    assert frame["poses"] == [[0.5, 0.2, 1.57], [1.0, -0.4, 0.3]]
    assert drive["t"] == 9.0 and bytes.fromhex(drive["bytes"]) == encode(Translate(0.3048))
    assert end == {"type": "end", "t": 3.5, "status": "ok", "commands": 2, "frames": 1,
                   "events": 0}
    assert list(read_log(path)) == [start, turn, frame, drive, end]


def test_every_line_is_on_disk_before_the_next_is_written(tmp_path):
    path = tmp_path / "log.jsonl"
    log = RunLog(path)
    for k in range(3):
        log.command(encode(Translate(0.1)))
        # another reader (or what is left after a crash) sees the line already
        assert len(path.read_text().splitlines()) == k + 2
    log.close()
    assert log.closed


def test_non_finite_numbers_are_null_and_the_json_strict(tmp_path):
    path = tmp_path / "log.jsonl"
    with RunLog(path) as log:
        log.frame(MocapFrame(1, (Body(1, (math.nan, 0.0, math.inf), (0, 0, 0, 1)),)),
                  np.array([[np.nan, 1.0, -np.inf]]))
    text = path.read_text()
    assert "NaN" not in text and "Infinity" not in text
    frame = lines(path)[1]
    assert frame["positions"] == [[None, 0.0, None]] and frame["poses"] == [[None, 1.0, None]]


def test_an_error_is_recorded_and_the_file_closed(tmp_path):
    path = tmp_path / "log.jsonl"
    with pytest.raises(OSError), RunLog(path) as log:
        log.command(encode(Turn(1.0)))
        raise OSError("write timeout on /dev/ttyUSB0\nsecond line")
    end = lines(path)[-1]
    assert end["status"] == "error" and end["error"] == "OSError"
    assert end["message"] == "write timeout on /dev/ttyUSB0" and end["commands"] == 1
    assert log.closed
    log.close()  # a second close does nothing
    with pytest.raises(ValueError, match="closed"):
        log.event("pause", "after close")


def test_events_and_an_existing_file_is_never_overwritten(tmp_path):
    path = tmp_path / "log.jsonl"
    with RunLog(path) as log:
        log.event("pause", "robot 2 (body 3) not seen for 0.6 s", t=4.0, robot=2)
    assert lines(path)[1] == {"type": "event", "t": 4.0, "kind": "pause",
                              "message": "robot 2 (body 3) not seen for 0.6 s", "robot": 2}
    with pytest.raises(FileExistsError):
        RunLog(path)
    assert lines(path)[-1]["events"] == 1


def test_read_log_skips_a_torn_last_line_only(tmp_path):
    path = tmp_path / "log.jsonl"
    with RunLog(path) as log:
        log.command(encode(Turn(1.0)))
    good = path.read_text()
    path.write_text(good + '{"type": "comm')
    assert [r["type"] for r in read_log(path)] == ["start", "command", "end"]
    path.write_text('{"type": "comm\n' + good)
    with pytest.raises(ValueError, match="line 1 is not JSON"):
        list(read_log(path))
