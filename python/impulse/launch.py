"""Data-parallel launcher: starts N copies of the trainer with the environment
torchrun sets (RANK, LOCAL_RANK, WORLD_SIZE, MASTER_ADDR, MASTER_PORT), so
impulse.train joins a gloo process group. Debian's torchrun (PyTorch 1.13) fails
at start-up here (AttributeError in torch.distributed.elastic's redirects), so
this is the supported way on Debian; with a working torchrun,
`torchrun --nproc_per_node=2 -m impulse.train ...` is equivalent, except that
this launcher also preloads tcmalloc into its trainers and gives each one
OpenBLAS thread (impulse.threads; docs/training.md).

    python3 -m impulse.launch --nproc_per_node=2 --config CONFIG [trainer options]
"""
import argparse
import os
import socket
import subprocess
import sys

from . import threads


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def main(argv=None):
    p = argparse.ArgumentParser(prog="python3 -m impulse.launch", description=__doc__.split("\n\n")[0])
    p.add_argument("--nproc_per_node", type=int, default=2)
    a, rest = p.parse_known_args(argv)
    port = str(free_port())
    procs = []
    for rank in range(a.nproc_per_node):
        env = dict(threads.trainer_environment(os.environ), RANK=str(rank), LOCAL_RANK=str(rank), WORLD_SIZE=str(a.nproc_per_node),
                   MASTER_ADDR="127.0.0.1", MASTER_PORT=port)
        procs.append(subprocess.Popen([sys.executable, "-m", "impulse.train", *rest], env=env))
    codes = [q.wait() for q in procs]
    return max(codes)


if __name__ == "__main__":
    sys.exit(main())
