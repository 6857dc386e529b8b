"""Output faults (docs/robustness.md, "Output faults"): a file-size limit, a
full disk, the output directory removed and a SIGKILL stop `impulse` with exit
code 4 (or leave a killed run's file) and one line on stderr, while everything
written before the fault stays readable, by impulse and, after `impulse
recover`, by ordinary HDF5 readers (plain h5py) and through the XDMF sidecar.

The size limit is RLIMIT_FSIZE with SIGXFSZ ignored (as `(trap '' XFSZ; ulimit
-f K; ...)`), so writes past it fail with EFBIG; it needs no root."""
import json
import os
import re
import resource
import shutil
import signal
import subprocess
import sys
import time
import xml.etree.ElementTree as ET

import h5py
import numpy as np
import pytest

import _impulse

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
IMPULSE = os.path.join(ROOT, "build", "bin", "impulse")
CUBE = os.path.join(ROOT, "scenes", "examples", "bouncing_cube.json")
OUTPUT_FAILED = 4


def size_limit(kib):
    """preexec_fn: writes past `kib` KiB fail with EFBIG (SIGXFSZ ignored)."""
    def apply():
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, (kib * 1024, kib * 1024))
    return apply


def impulse(*args, limit_kib=None, timeout=600):
    return subprocess.run([IMPULSE, *map(str, args)], capture_output=True, text=True, timeout=timeout,
                          preexec_fn=size_limit(limit_kib) if limit_kib else None)


def assert_one_clean_line(p, code=OUTPUT_FAILED):
    assert p.returncode == code, (p.returncode, p.stderr[-3000:])
    lines = p.stderr.strip().splitlines()
    assert 1 <= len(lines) <= 2, p.stderr
    assert "HDF5-DIAG" not in p.stderr and "infinite loop" not in p.stderr


def info(path):
    """`impulse info`'s frame count, diagnostics rows and its full text."""
    p = impulse("info", path)
    assert p.returncode == 0, p.stderr
    frames = int(re.search(r"^frames\s+(\d+)", p.stdout, re.M).group(1))
    rows = int(re.search(r"^steps\s+(\d+) diagnostics rows", p.stdout, re.M).group(1))
    assert "finite     yes" in p.stdout
    return frames, rows, p.stdout


def xdmf_times(path):
    """The <Time> values of the XDMF sidecar; also checks that every hyperslab
    selects a frame inside the rows its HDF item declares."""
    root = ET.parse(path).getroot()
    for slab in root.iter("DataItem"):
        if slab.get("ItemType") == "HyperSlab":
            selection, heavy = list(slab)
            frame = int(selection.text.split()[0])
            assert frame < int(heavy.get("Dimensions").split()[0])
    return [float(t.get("Value")) for t in root.iter("Time")]


def csv_steps(path):
    with open(path) as f:
        return [int(float(line.split(",")[0])) for line in f.readlines()[1:]]


def plain_h5py_frames(path):
    with h5py.File(path, "r") as f:  # no swmr=True: what ParaView's and h5dump's HDF5 do
        return f["frames/time"][:], f["frames/positions"].shape[0]


def assert_kept_frames_agree(out, frames):
    """trajectory.h5 (plain h5py), trajectory.xdmf and diagnostics.csv describe the same frames."""
    times, rows = plain_h5py_frames(out / "trajectory.h5")
    assert len(times) == rows == frames
    assert np.allclose(xdmf_times(out / "trajectory.xdmf"), times)
    steps = csv_steps(out / "diagnostics.csv")
    assert steps == list(range(frames))  # every step records a frame in this scene


def test_a_size_limit_stops_a_run_with_exit_4_keeping_every_frame_before_it(tmp_path):
    out = tmp_path / "run"
    p = impulse("run", CUBE, "--out", out, "--quiet", "--steps", 200, limit_kib=600)
    assert_one_clean_line(p)
    assert "trajectory.h5: writing frame" in p.stderr and "File too large" in p.stderr
    frames, _, text = info(out / "trajectory.h5")
    assert 20 < frames < 200
    # The size limit also stops the in-run recovery (it must extend the file), so it is named:
    assert "impulse recover" in p.stderr and "impulse recover" in text
    with pytest.raises(OSError):
        plain_h5py_frames(out / "trajectory.h5")
    r = impulse("recover", out / "trajectory.h5")
    assert r.returncode == 0 and "recovered" in r.stdout
    assert info(out / "trajectory.h5")[0] == frames
    assert_kept_frames_agree(out, frames)
    assert f"kept: {frames} frames" in p.stderr


def test_a_full_disk_stops_a_run_with_exit_4_and_the_run_recovers_its_own_file(tmp_path):
    mount = tmp_path / "small"
    mount.mkdir()
    if os.geteuid() != 0 or subprocess.run(["mount", "-t", "tmpfs", "-o", "size=300k", "tmpfs", str(mount)],
                                           capture_output=True).returncode != 0:
        pytest.skip("needs root to mount a small tmpfs")
    try:
        out = mount / "run"
        p = impulse("run", CUBE, "--out", out, "--quiet", "--steps", 200)
        assert_one_clean_line(p)
        assert "No space left on device" in p.stderr and "impulse recover" not in p.stderr
        frames = info(out / "trajectory.h5")[0]
        assert frames > 5
        assert_kept_frames_agree(out, frames)
    finally:
        subprocess.run(["umount", str(mount)])


def wait_for_frames(path, n, proc, deadline_s=120):
    start = time.time()
    while time.time() - start < deadline_s:
        assert proc.poll() is None, proc.stderr.read()
        if os.path.exists(path):
            p = impulse("info", path)
            m = re.search(r"^frames\s+(\d+)", p.stdout, re.M)
            if m and int(m.group(1)) >= n:
                return int(m.group(1))
        time.sleep(0.2)
    raise AssertionError(f"no {n} frames in {path} after {deadline_s} s")


def test_removing_the_output_directory_mid_run_stops_it_with_exit_4(tmp_path):
    out = tmp_path / "run"
    proc = subprocess.Popen([IMPULSE, "run", CUBE, "--out", out, "--quiet", "--steps", "4000"],
                            stderr=subprocess.PIPE, text=True)
    wait_for_frames(out / "trajectory.h5", 5, proc)
    shutil.rmtree(out)
    _, err = proc.communicate(timeout=120)
    p = subprocess.CompletedProcess(proc.args, proc.returncode, "", err)
    assert_one_clean_line(p)
    assert "was removed during the run" in err and "nothing is kept" in err


def test_a_killed_run_opens_in_plain_h5py_after_impulse_recover(tmp_path):
    out = tmp_path / "run"
    proc = subprocess.Popen([IMPULSE, "run", CUBE, "--out", out, "--quiet", "--steps", "4000"],
                            stderr=subprocess.PIPE, text=True)
    seen = wait_for_frames(out / "trajectory.h5", 10, proc)
    assert "being written by a running process" in info(out / "trajectory.h5")[2]
    refused = impulse("recover", out / "trajectory.h5")  # never while the writer lives
    assert refused.returncode == 2 and "a running process is writing it" in refused.stderr
    proc.kill()
    proc.wait()
    frames, _, text = info(out / "trajectory.h5")
    assert frames >= seen and "impulse recover" in text
    with pytest.raises(OSError):
        plain_h5py_frames(out / "trajectory.h5")
    r = impulse("recover", out / "trajectory.h5")
    assert r.returncode == 0, r.stderr
    times, rows = plain_h5py_frames(out / "trajectory.h5")
    assert rows == frames and np.all(np.diff(times) > 0)
    assert len(xdmf_times(out / "trajectory.xdmf")) in (frames - 1, frames)  # killed between the two
    assert "left open" not in info(out / "trajectory.h5")[2]
    again = impulse("recover", out / "trajectory.h5")
    assert again.returncode == 0 and "nothing to do" in again.stdout


TINY_DATASET = {"kind": "solid", "trajectories": 4, "seed": 5, "dt": 0.02, "steps": 5, "record_every": 1,
                "size_x": [0.1, 0.2], "size_y": [0.1, 0.2], "size_z": [0.1, 0.2],
                "resolution": [0.06, 0.08], "ie_tolerance": 1e-8, "max_speed": 0.5, "max_spin": 2.0}


def test_a_dataset_stopped_by_a_size_limit_resumes_to_the_uninterrupted_dataset(tmp_path):
    config = tmp_path / "tiny.json"
    config.write_text(json.dumps(TINY_DATASET))
    assert impulse("dataset", config, "--out", tmp_path / "whole.h5", "--quiet").returncode == 0
    out = tmp_path / "cut.h5"
    p = impulse("dataset", config, "--out", out, "--quiet", limit_kib=40)
    assert_one_clean_line(p)
    assert "File too large" in p.stderr and "--resume" in p.stderr
    assert not out.exists()  # no dataset that looks complete
    parts = sorted(os.listdir(str(out) + ".parts"))
    assert parts and not any(name.endswith(".tmp") for name in parts) and len(parts) < 4
    r = impulse("dataset", config, "--out", out, "--quiet", "--resume")
    assert r.returncode == 0, r.stderr
    assert f"{len(parts)} kept from an interrupted run" in r.stdout
    whole, cut = _impulse.read_dataset(str(tmp_path / "whole.h5")), _impulse.read_dataset(str(out))
    assert len(cut["trajectories"]) == len(whole["trajectories"]) == 4
    for a, b in zip(whole["trajectories"], cut["trajectories"]):
        assert a["index"] == b["index"] and np.array_equal(a["times"], b["times"])
        for x, y in zip(a["x"], b["x"]):
            assert np.array_equal(x, y)


def test_a_compare_stopped_by_a_size_limit_keeps_its_summary_and_no_truncated_figure(tmp_path):
    scene = os.path.join(ROOT, "scenes", "examples", "spinning_cube.json")
    out = tmp_path / "cmp"
    p = impulse("compare", scene, "--steppers", "ie", "--steps", 4, "--gap-samples", 2, "--no-speed-sweep",
                "--out", out, limit_kib=24)
    assert p.returncode == OUTPUT_FAILED, p.stderr
    faults = [line for line in p.stderr.splitlines() if "output failed" in line]
    assert len(faults) == 1 and "File too large" in faults[0] and "HDF5-DIAG" not in p.stderr
    assert json.loads((out / "summary.json").read_text())["steppers"]["ie"]
    for name in os.listdir(out):
        assert not name.endswith(".tmp")
        if name.endswith(".png"):  # a figure that is there is whole
            assert (out / name).read_bytes()[-8:-4] == b"IEND"


def test_weights_init_under_a_size_limit_writes_nothing(tmp_path):
    out = tmp_path / "w.h5"
    p = impulse("weights", "init", "--model", "momentum-gnn", "--body", "solid", "--latent", 64, "--layers", 6,
                "--out", out, limit_kib=16)
    assert_one_clean_line(p)
    assert "File too large" in p.stderr and not out.exists() and not os.listdir(tmp_path)


def test_a_checkpoint_that_cannot_be_written_leaves_the_previous_one(tmp_path):
    path = tmp_path / "checkpoint.pt"
    script = f"""
import sys, torch
from impulse import train
from impulse.output_files import OutputFailed
train.save_atomic({{"iteration": 1, "w": torch.zeros(10)}}, {str(path)!r})
import resource, signal
signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
resource.setrlimit(resource.RLIMIT_FSIZE, (64 * 1024, 64 * 1024))
try:
    train.save_atomic({{"iteration": 2, "w": torch.zeros(100000)}}, {str(path)!r})
except OutputFailed as e:
    print(e)
    sys.exit(4)
"""
    p = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=120)
    assert p.returncode == OUTPUT_FAILED, p.stderr
    assert "checkpoint.pt" in p.stdout
    import torch
    assert torch.load(str(path))["iteration"] == 1
    assert os.listdir(tmp_path) == ["checkpoint.pt"]
