"""Each paper scene over its whole duration, through `ie` and momentum-gnn (or
other steppers), the way a user runs it: `impulse run SCENE --stepper S`.

A 60-step median says little about a scene whose hard part comes later (the
tennis ball lands at step 30 and rests from step 60 on: with the 6 coupled
contact passes it ran until 2026-12-24, every resting step took all 6). This reports, per scene and stepper, the
median and the mean ms per step over all of the scene's steps (the first, with
its set-up, included) and their sum, and per scene the ratio of the first
stepper's to each other's, by median and by mean (the mean is the ratio of the
whole runs' step times). The per-step times are the `ms` column of
`diagnostics.csv` (docs/file-formats.md). The last columns give each whole
process's system CPU time as a share of its wall time (all threads, from the
start of the program to its exit: getrusage's RUSAGE_CHILDREN around each run).
With --repeats R the steppers run in turn R times and each figure is the median
over the R runs.

    PYTHONPATH=python /usr/bin/python3 benchmarks/whole_scenes.py \
        [--scenes tennis_ball,basket] [--steppers ie,momentum-gnn] [--steps N] [--repeats R]
        [--network 128:20] [--bf16]

--steps N caps each scene at N steps (for a quick look; the default is the
scene's duration / dt). --network LATENT:LAYERS runs the network steppers with
random weights of that size instead of the shipped ones (`impulse weights
init ... --seed 1 --scale 1e-3`, as benchmarks/neural_steppers does: a speed
measurement only, the paper's size is 128:20), and --bf16 sets their `bf16`
option; both go through a copy of the scene beside it (so that its relative
paths hold), removed afterwards. Output: a markdown table on stdout, progress on stderr.
Exit 0, 2 on bad arguments, 1 if a run failed (its error is printed).
"""
import argparse
import csv
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
IMPULSE = ROOT / "build" / "bin" / "impulse"
PAPER = ROOT / "scenes" / "paper"
NETWORK_MODELS = {"momentum-gnn": "momentum-gnn", "mgn": "mgn", "mgn-vp": "mgn"}


def parse_args(argv):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--scenes", default=",".join(sorted(s.stem for s in PAPER.glob("*.json") if not s.name.startswith("."))),
                   help="comma-separated scene names in scenes/paper/ (default: all)")
    p.add_argument("--steppers", default="ie,momentum-gnn",
                   help="comma-separated steppers; ratios are the first's time over each other's")
    p.add_argument("--steps", type=int, default=0, help="cap on the steps per scene (default: its duration)")
    p.add_argument("--repeats", type=int, default=1, help="runs per scene and stepper, in turn (default 1)")
    p.add_argument("--impulse", default=str(IMPULSE), help="the impulse program (default build/bin/impulse)")
    p.add_argument("--network", default="", help="LATENT:LAYERS: the network steppers with random weights of that size")
    p.add_argument("--bf16", action="store_true", help="the network steppers' products in bf16")
    a = p.parse_args(argv)
    if a.network:
        try:
            a.network = tuple(int(v) for v in a.network.split(":"))
            assert len(a.network) == 2 and min(a.network) >= 1
        except (ValueError, AssertionError):
            p.error(f"--network: expected LATENT:LAYERS, two positive integers, got {a.network!r}")
    if a.repeats < 1 or a.steps < 0:
        p.error("--repeats must be >= 1 and --steps >= 0")
    a.scenes = a.scenes.split(",")
    a.steppers = a.steppers.split(",")
    for name in a.scenes:
        if not (PAPER / f"{name}.json").is_file():
            p.error(f"--scenes: no scene {PAPER / name}.json")
    if len(a.steppers) < 2:
        p.error("--steppers: name at least two, the first is the baseline")
    return a


def step_times(impulse, scene, stepper, steps, out):
    """(ms of every step of one run, the process's system time / its wall time).
    diagnostics.csv's row 0 is the initial state; the runs are one at a time, so
    the children's CPU time before and after is this run's."""
    cmd = [impulse, "run", str(scene), "--stepper", stepper, "--out", str(out), "--force"]
    if steps:
        cmd += ["--steps", str(steps)]
    before, start = resource.getrusage(resource.RUSAGE_CHILDREN), time.perf_counter()
    run = subprocess.run(cmd, capture_output=True, text=True)
    wall, after = time.perf_counter() - start, resource.getrusage(resource.RUSAGE_CHILDREN)
    if run.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} exited {run.returncode}:\n{run.stderr.strip()}")
    with open(out / "diagnostics.csv", newline="") as f:
        ms = [float(row["ms"]) for row in csv.DictReader(f) if int(row["step"]) > 0]
    return ms, (after.ru_stime - before.ru_stime) / wall


def random_weights(args, model, body, out):
    """Random weights of --network's size for `model` on `body` ("solid", "shell"), written to out."""
    latent, layers = args.network
    cmd = [args.impulse, "weights", "init", "--model", model, "--body", body, "--latent", str(latent),
           "--layers", str(layers), "--seed", "1", "--scale", "1e-3", "--out", str(out), "--force"]
    run = subprocess.run(cmd, capture_output=True, text=True)
    if run.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} exited {run.returncode}:\n{run.stderr.strip()}")
    return out


def scene_with_network_options(args, scene, tmp):
    """The scene, or with --network / --bf16 a copy beside it (removed by the caller) whose
    network steppers get those weights and options."""
    if not args.network and not args.bf16:
        return scene
    spec = json.loads(scene.read_text())
    body = "shell" if any(b.get("type") == "shell" for b in spec.get("bodies", [])) else "solid"
    steppers = spec.setdefault("steppers", {})
    for stepper in args.steppers:
        if stepper not in NETWORK_MODELS:
            continue
        options = steppers.setdefault(stepper, {})
        said = []
        if args.network:
            options["weights"] = str(random_weights(args, NETWORK_MODELS[stepper], body,
                                                    Path(tmp) / f"{stepper}_{body}.h5"))
            said.append("random weights, latent {}, {} layers".format(*args.network))
        if args.bf16:
            options["bf16"] = True
            said.append("bf16")
        print(f"{scene.stem}: {stepper} with " + ", ".join(said), file=sys.stderr, flush=True)
    copy = scene.with_name(f".whole_scenes_{os.getpid()}_{scene.name}")
    copy.write_text(json.dumps(spec, indent=1))
    return copy


def measure(args):
    """{(scene, stepper): (steps, median ms, mean ms, system share)}, each the median over the repeats."""
    results = {}
    with tempfile.TemporaryDirectory(prefix="whole_scenes_") as tmp:
        for name in args.scenes:
            runs = {s: [] for s in args.steppers}
            original = PAPER / f"{name}.json"
            scene = scene_with_network_options(args, original, tmp)
            try:
                for r in range(args.repeats):
                    for stepper in args.steppers:
                        print(f"{name}: {stepper}, run {r + 1}/{args.repeats}", file=sys.stderr, flush=True)
                        ms, system = step_times(args.impulse, scene, stepper, args.steps, Path(tmp) / "run")
                        runs[stepper].append((statistics.median(ms), statistics.fmean(ms), len(ms), system))
            finally:
                if scene != original:
                    scene.unlink(missing_ok=True)
            for stepper, rs in runs.items():
                results[name, stepper] = (rs[0][2], statistics.median(r[0] for r in rs),
                                          statistics.median(r[1] for r in rs), statistics.median(r[3] for r in rs))
    return results


def table(args, results):
    base = args.steppers[0]
    head = ["scene", "steps"] + [f"{s} median / mean ms" for s in args.steppers]
    head += [f"{base} / {s}, median / mean" for s in args.steppers[1:]]
    head += [f"{s} system % of wall" for s in args.steppers]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for name in args.scenes:
        steps = results[name, base][0]
        cells = [name, str(steps)]
        cells += [f"{results[name, s][1]:.3g} / {results[name, s][2]:.3g}" for s in args.steppers]
        b = results[name, base]
        cells += [f"{b[1] / results[name, s][1]:.2f}x / {b[2] / results[name, s][2]:.2f}x" for s in args.steppers[1:]]
        cells += [f"{100 * results[name, s][3]:.1f}" for s in args.steppers]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def main(argv):
    args = parse_args(argv)
    try:
        results = measure(args)
    except RuntimeError as e:
        print(f"whole_scenes: {e}", file=sys.stderr)
        return 1
    print(table(args, results))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
