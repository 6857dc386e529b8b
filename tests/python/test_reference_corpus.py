"""impulse.reference_corpus: the reference's Newton iterations from network states."""
import os

from impulse import reference_corpus

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))


def test_it_solves_the_reference_from_each_network_state_and_totals(capsys):
    scene = os.path.join(ROOT, "scenes", "examples", "spinning_cube.json")
    assert reference_corpus.main(["--scene", scene, "--networks", "momentum-gnn", "--steps", "2", "--every", "1"]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert [l.split()[:3] for l in lines[:2]] == [["momentum-gnn", "after", "1"], ["momentum-gnn", "after", "2"]]
    counts = [int(l.split()[3]) for l in lines[:2]]
    assert all(c > 0 for c in counts)
    assert lines[-1] == f"total {sum(counts)} iterations, 0 not converged"
