"""Writing output files so that a fault (a full disk, the file-size limit, an I/O
error) never leaves a truncated file where a complete one is expected: each file
is written to PATH.tmp and renamed over PATH, so PATH is the old file or the
whole new one (docs/robustness.md, the fault table). A failure raises
OutputFailed, which the command-line entry points turn into one line on stderr
and exit code 4, as the C++ commands do (docs/cli.md)."""
import os
import sys

OUTPUT_FAILED = 4  # exit code, docs/cli.md


class OutputFailed(Exception):
    def __init__(self, path, reason):
        super().__init__(f"{path}: {reason}")
        self.path, self.reason = path, reason


def _reason(e):
    if isinstance(e, OSError) and e.errno is not None:
        return os.strerror(e.errno)
    text = str(e)  # torch.save's RuntimeError carries the stream error in its text
    return text.splitlines()[0] if text else type(e).__name__


def replace_atomically(path, write):
    """Calls write(tmp_path), then renames tmp_path to `path`. OSError or a
    writer's RuntimeError (torch.save) become OutputFailed; tmp_path is removed."""
    path = os.fspath(path)
    tmp = path + ".tmp"
    try:
        write(tmp)
        os.replace(tmp, path)
    except (OSError, RuntimeError) as e:
        try:
            os.remove(tmp)
        except OSError:
            pass
        raise OutputFailed(path, _reason(e)) from e


def save_figure(fig, path, **kwargs):
    """fig.savefig through replace_atomically (the format from path's suffix)."""
    fmt = os.path.splitext(os.fspath(path))[1].lstrip(".") or "png"
    replace_atomically(path, lambda tmp: fig.savefig(tmp, format=fmt, **kwargs))


def write_text(path, text):
    def write(tmp):
        with open(tmp, "w") as f:
            f.write(text)
    replace_atomically(path, write)


def exit_on_output_failure(program, main):
    """Runs main(); an OutputFailed becomes 'PROGRAM: output failed: PATH: REASON'
    on stderr and exit code 4."""
    try:
        return main()
    except OutputFailed as e:
        print(f"{program}: output failed: {e}", file=sys.stderr)
        return OUTPUT_FAILED

