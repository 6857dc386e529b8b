"""benchmarks/whole_scenes.py: each stepper's step times from diagnostics.csv,
one table row per scene with the first stepper's time over the others' and
each process's system time, random
weights of a given size through a scene copy that does not outlive the run,
and bad arguments or a failing run refused with the documented exit codes."""
import os
import subprocess
import sys

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
SCRIPT = os.path.join(ROOT, "benchmarks", "whole_scenes.py")


def run(*args):
    return subprocess.run([sys.executable, SCRIPT, *args], capture_output=True, text=True, timeout=300)


def test_a_short_run_gives_one_row_per_scene_with_positive_times_and_their_ratio():
    r = run("--scenes", "cloth_release,tennis_ball", "--steppers", "ie,momentum-gnn", "--steps", "3")
    assert r.returncode == 0, r.stderr
    rows = [line for line in r.stdout.splitlines() if line.startswith("| cloth_release") or line.startswith("| tennis_ball")]
    assert len(rows) == 2, r.stdout
    for row in rows:
        cells = [c.strip() for c in row.strip("|").split("|")]
        assert cells[1] == "3", row  # the cap on steps
        for times in cells[2:4]:
            median, mean = (float(v) for v in times.split(" / "))
            assert median > 0 and mean > 0, row
        ie_median = float(cells[2].split(" / ")[0])
        gnn_median = float(cells[3].split(" / ")[0])
        ratio = float(cells[4].split(" / ")[0].rstrip("x"))
        assert abs(ratio - ie_median / gnn_median) <= 0.02 * ratio + 0.01, row
        for system in cells[5:7]:  # each whole process's system time, % of its wall time
            assert 0 <= float(system) < 100, row
        assert float(cells[5]) + float(cells[6]) > 0, "a process starts in the kernel: " + row
    assert "run 1/1" in r.stderr  # progress


def test_random_weights_of_a_given_size_run_through_a_scene_copy_that_is_removed_afterwards():
    r = run("--scenes", "tennis_ball", "--steppers", "ie,momentum-gnn", "--steps", "2", "--network", "16:2")
    assert r.returncode == 0, r.stderr
    row = [line for line in r.stdout.splitlines() if line.startswith("| tennis_ball")]
    assert len(row) == 1, r.stdout
    gnn_median = float(row[0].strip("|").split("|")[3].split(" / ")[0])
    assert gnn_median > 0, row
    assert "tennis_ball: momentum-gnn with random weights, latent 16, 2 layers" in r.stderr, r.stderr
    paper = os.path.join(ROOT, "scenes", "paper")
    assert not [f for f in os.listdir(paper) if f.startswith(".whole_scenes_")], "the scene copy was removed"


def test_bad_arguments_exit_2_naming_the_problem():
    r = run("--scenes", "no_such_scene")
    assert r.returncode == 2 and "no_such_scene" in r.stderr
    r = run("--steppers", "ie")
    assert r.returncode == 2 and "at least two" in r.stderr
    r = run("--network", "128")
    assert r.returncode == 2 and "LATENT:LAYERS" in r.stderr


def test_a_failing_run_exits_1_with_its_error():
    r = run("--scenes", "cloth_release", "--steppers", "ie,no-such-stepper", "--steps", "1")
    assert r.returncode == 1
    assert "no-such-stepper" in r.stderr
