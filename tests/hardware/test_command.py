"""``assembly-sim hw run|calibrate|manual|emulate`` on the emulated fleet, ptys and UDP."""

import dataclasses
import io
import json
import os
import socket
import subprocess
import sys
import time
import tomllib

import numpy as np
import pytest

from assembly_sim import load
from assembly_sim.cli import main
from assembly_sim.hardware import EmulatedFleet, HardwareError, ManualClock, MemoryMocap
from assembly_sim.hardware.links import open_link
from assembly_sim.hardware.plant import SegbotPlant
from assembly_sim.hardware.pty import PtyRadio
from assembly_sim.hardware.runlog import read_log
from assembly_sim.hw_command import manual_mode
from assembly_sim.runtime.loop import build

EPS = np.array([102.0, 108.0, 127.0, 152.0]) / 101.6
SCRIPT = "# a little dance\nturn 90deg\ndrive 1ft\n\nturn -0.5\n"


def log_of(folder):
    return list(read_log(folder / "log.jsonl"))


def test_calibrate_writes_a_fragment_a_later_run_takes(tmp_path, capsys):
    assert main(["hw", "calibrate", "segbot_box", "--out", str(tmp_path / "cal")]) == 0
    fragment = (tmp_path / "cal" / "calibration.toml").read_text()
    eps = np.array(tomllib.loads(fragment)["calibration"]["initial"])
    assert np.all(np.abs(eps / eps.mean() / (EPS / EPS.mean()) - 1) < 0.05)
    log = log_of(tmp_path / "cal")
    assert [r["type"] for r in log].count("command") == 10 and log[-1]["status"] == "ok"
    assert "eps estimates [0.92" in capsys.readouterr().out
    values = "[" + ", ".join(map(str, eps)) + "]"
    s = load("segbot_box", [f"calibration.initial={values}", "calibration.enabled=false"])
    assert s.calibration.initial == pytest.approx(tuple(eps))
    assert main(["hw", "run", "segbot_box", "--set", f"calibration.initial={values}",
                 "--set", "steps=20", "--out", str(tmp_path / "run"), "--quiet"]) == 0
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert summary["calibration"]["initial_estimate"] == pytest.approx(eps.tolist())


def test_calibrate_with_full_waits_is_within_5_percent(tmp_path):
    assert main(["hw", "calibrate", "segbot_box", "--wait", "full", "--quiet",
                 "--out", str(tmp_path)]) == 0
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert np.all(np.abs(np.array(summary["eps"]) / EPS - 1) < 0.05)
    assert summary["true_eps"] == pytest.approx(EPS.tolist()) and summary["wait"] is None


def test_hw_run_leaves_a_run_folder_and_a_complete_log(tmp_path):
    assert main(["hw", "run", "segbot_box", "--set", "steps=10", "--quiet",
                 "--out", str(tmp_path)]) == 0
    assert {p.name for p in tmp_path.iterdir()} == {"summary.json", "history.npz",
                                                    "log.jsonl"}
    log = log_of(tmp_path)
    commands = [r for r in log if r["type"] == "command"]
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert len(commands) == summary["hardware"]["packets_sent"] == 20
    history = np.load(tmp_path / "history.npz")
    sent = [(c["command"], c["value"]) for c in commands]
    assert [k for k, _ in sent] == ["turn", "translate"] * 10
    assert [v for k, v in sent if k == "translate"] == pytest.approx(
        history["command_value"][history["command_kind"] == 1], abs=0.0016)  # 0.005 ft steps
    assert log[0]["mode"] == "automatic" and log[-1]["status"] == "ok"


def test_manual_mode_from_a_file_and_from_stdin(tmp_path, capsys, monkeypatch):
    script = tmp_path / "moves.txt"
    script.write_text(SCRIPT)
    assert main(["hw", "manual", "segbot_box", "--script", str(script),
                 "--out", str(tmp_path / "a")]) == 0
    out = capsys.readouterr().out
    assert "1: turn 1.571" in out and "2: drive 0.3048" in out and "sent 3 packets" in out
    log = log_of(tmp_path / "a")
    assert [bytes.fromhex(r["bytes"])[1:2] for r in log if r["type"] == "command"] == [
        b"L", b"F", b"R"]
    summary = json.loads((tmp_path / "a" / "summary.json").read_text())
    poses = np.array(summary["poses"]).reshape(4, 4, 3)
    assert np.all(np.diff(poses[:, :, 2], axis=0)[0] > 1.3)  # the quarter turn, per robot
    monkeypatch.setattr(sys, "stdin", io.StringIO(SCRIPT))
    assert main(["hw", "manual", "segbot_box", "--script", "-", "--quiet",
                 "--out", str(tmp_path / "b")]) == 0
    again = json.loads((tmp_path / "b" / "summary.json").read_text())
    assert again["poses"] == summary["poses"]  # the emulator is deterministic


@pytest.mark.parametrize("argv, message", [
    (["manual", "segbot_box", "--script", "SCRIPT"], "line 2: 'trun 1': unknown command"),
    (["manual", "segbot_box", "--script", "missing.txt"], "--script missing.txt: cannot read"),
    (["run", "thesis/least_squares"], "the hw commands drive engine 'segbot' scenarios"),
    (["calibrate", "segbot_box", "--set", "hardware.workspace_ft=[1.0]"], "workspace_ft has 1"),
])
def test_bad_input_is_exit_2_before_anything_is_sent(tmp_path, capsys, argv, message):
    script = tmp_path / "bad.txt"
    script.write_text("drive 0.1\ntrun 1\n")
    argv = [str(script) if a == "SCRIPT" else a for a in argv]
    if argv[-1] == "missing.txt":
        argv[-1] = str(tmp_path / "missing.txt")
        message = f"--script {tmp_path / 'missing.txt'}: cannot read"
    assert main(["hw", *argv, "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1
    assert not (tmp_path / "out" / "log.jsonl").exists()


def test_a_log_is_never_overwritten(tmp_path, capsys):
    assert main(["hw", "run", "segbot_box", "--set", "steps=2", "--quiet",
                 "--out", str(tmp_path)]) == 0
    before = (tmp_path / "log.jsonl").read_bytes()
    assert main(["hw", "run", "segbot_box", "--set", "steps=2", "--out", str(tmp_path)]) == 2
    assert "already holds a log.jsonl" in capsys.readouterr().err
    assert (tmp_path / "log.jsonl").read_bytes() == before


def test_a_run_failing_while_running_is_exit_3_with_the_log_closed(tmp_path, capsys):
    # every robot stands outside a 0.1 ft workspace: the mocap filter drops them all
    assert main(["hw", "run", "segbot_box", "--set", "hardware.workspace_ft=[0.1, 0.1]",
                 "--set", "hardware.on_stale=stop", "--out", str(tmp_path)]) == 3
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "outside hardware.workspace_ft: 1, 2, 3, 4" in err
    log = log_of(tmp_path)
    assert log[-1]["status"] == "error" and log[-1]["error"] == "HardwareError"
    assert log[-1]["commands"] == 0 and log[-2]["kind"] == "stop"
    assert not (tmp_path / "summary.json").exists()


def own_fds_on(path):
    fds = []
    for fd in os.listdir("/proc/self/fd"):
        try:
            if os.readlink(f"/proc/self/fd/{fd}") == path:
                fds.append(fd)
        except OSError:
            pass
    return fds


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="needs Linux ptys")
@pytest.mark.timeout(30)
def test_a_vanished_port_ends_the_run_with_the_log_flushed_and_ports_closed(tmp_path):
    pytest.importorskip("serial")
    scenario = load("segbot_box")
    radio = PtyRadio(wait=2.0)
    link = open_link(radio.path)
    clock, mocap = ManualClock(), MemoryMocap()
    start = np.column_stack([np.linspace(-0.75, 1.05, 4), np.full(4, -1.2), np.full(4, 1.57)])
    fleet = EmulatedFleet(EPS * 101.6, start, [radio], mocap).attach(clock)
    polls = {"n": 0}
    original = fleet.poll

    def poll():
        original()
        polls["n"] += 1
        if polls["n"] == 2:
            radio.close()  # the USB radio is pulled out after the second command

    fleet.poll = poll
    plant = SegbotPlant([link], mocap, [1, 2, 3, 4], clock)
    setup = build(scenario, np.random.default_rng(0))
    setup.plant.close()
    setup = dataclasses.replace(setup, plant=plant)
    with pytest.raises(HardwareError, match="link 0: write failed"):
        manual_mode(scenario, SCRIPT + "drive 0.1\n", tmp_path, setup=setup, quiet=True)
    log = log_of(tmp_path)
    assert [r["type"] for r in log].count("command") == 2
    assert log[-2]["kind"] == "error" and log[-1]["status"] == "error"
    assert "write failed" in log[-1]["message"]
    assert not link.is_open and not own_fds_on(radio.path)


def free_udp_port():
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="needs Linux ptys")
@pytest.mark.timeout(60)
def test_hw_emulate_is_driven_over_its_ptys_and_udp_by_another_process(tmp_path):
    pytest.importorskip("serial")
    port = free_udp_port()
    emulator = subprocess.Popen(
        [sys.executable, "-m", "assembly_sim", "hw", "emulate", "segbot_box", "--seconds", "15",
         "--set", f"hardware.mocap_port={port}"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        lines = []
        while not lines or not lines[-1].startswith("stopping after"):
            line = emulator.stdout.readline()
            assert line, emulator.stderr.read()
            lines.append(line.strip())
        drive = next(line for line in lines if line.startswith("drive it with: "))
        overrides = [part.strip(" '") for part in drive.split("--set ")[1:]]
        script = tmp_path / "moves.txt"
        script.write_text("turn 0.3\n")
        began = time.monotonic()
        argv = ["hw", "manual", "segbot_box", "--script", str(script), "--quiet",
                "--out", str(tmp_path / "bench"), "--set", f"hardware.mocap_port={port}"]
        for item in overrides:
            argv += ["--set", item]
        assert main(argv) == 0
        assert time.monotonic() - began < 10  # the wall clock paced it
    finally:
        emulator.terminate()
        emulator.wait(timeout=10)
    log = log_of(tmp_path / "bench")
    frames = [r for r in log if r["type"] == "frame"]
    assert log[0]["emulated"] is False and len(log[0]["links"]) == 4
    assert [r["type"] for r in log].count("command") == 1
    assert all(f["ids"] == [1, 2, 3, 4] for f in frames)
    turned = np.array([p[2] for p in frames[-1]["poses"]]) - [p[2] for p in frames[0]["poses"]]
    assert np.all((turned > 0.2) & (turned < 0.3 * EPS + 0.05))
