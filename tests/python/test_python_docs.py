"""Every `impulse.NAME` that docs/python.md writes in its code examples exists:
the package exports it, or it names a module of the package (or a name in one)."""
import importlib
import pathlib
import re

import impulse

DOC = pathlib.Path(__file__).resolve().parents[2] / "docs" / "python.md"


def _code_blocks(text):
    return re.findall(r"```python\n(.*?)```", text, flags=re.S)


def _resolve(dotted):
    """impulse.a.b.c: attributes of the package, importing submodules as needed."""
    obj, path = impulse, "impulse"
    for part in dotted.split("."):
        path += "." + part
        if hasattr(obj, part):
            obj = getattr(obj, part)
            continue
        obj = importlib.import_module(path)
    return obj


def test_every_name_the_python_docs_use_exists():
    names = set()
    for block in _code_blocks(DOC.read_text()):
        names.update(re.findall(r"\bimpulse\.([A-Za-z_][\w]*(?:\.[A-Za-z_][\w]*)*)", block))
    assert "write_dataset" in names and "read_trajectory" in names, "the doc's file examples were found"
    missing = []
    for name in sorted(names):
        try:
            _resolve(name)
        except (ImportError, AttributeError):
            missing.append(name)
    assert not missing, f"docs/python.md uses names the package does not have: {missing}"
