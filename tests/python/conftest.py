import json
import os
import subprocess
import sys

import pytest

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
sys.path.insert(0, os.path.join(ROOT, "python"))
sys.path.insert(0, os.path.join(ROOT, "build", "python"))


@pytest.fixture(scope="module")
def make_dataset(tmp_path_factory):
    """make_dataset(name, config) -> path of the .h5 that `impulse dataset`
    writes for that dataset config (in a fresh temporary folder)."""
    def make(name, config):
        d = tmp_path_factory.mktemp(name)
        (d / f"{name}.json").write_text(json.dumps(config))
        subprocess.run([os.path.join(ROOT, "build", "bin", "impulse"), "dataset", str(d / f"{name}.json"),
                        "--out", str(d / f"{name}.h5"), "--quiet"], check=True)
        return str(d / f"{name}.h5")
    return make
