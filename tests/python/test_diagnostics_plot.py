"""impulse.diagnostics_plot reads a column of diagnostics.csv per run and draws them."""
import os

from impulse import diagnostics_plot


def write_run(directory, heights):
    os.makedirs(directory)
    with open(os.path.join(directory, "diagnostics.csv"), "w") as f:
        f.write("step,t,com_y,kinetic\n")
        for k, y in enumerate(heights):
            f.write(f"{k},{0.01 * k},{y},0\n")
    return str(directory)


def test_it_reads_the_column_and_writes_a_figure(tmp_path, capsys):
    a = write_run(tmp_path / "a", [1.0, 0.9, 0.95])
    b = write_run(tmp_path / "b", [1.0, 0.8])
    assert diagnostics_plot.read_column(a, "com_y") == ([0.0, 0.01, 0.02], [1.0, 0.9, 0.95])
    out = str(tmp_path / "h.png")
    assert diagnostics_plot.main([a, b, "--labels", "one,two", "--out", out]) == 0
    assert os.path.getsize(out) > 1000


def test_bad_input_names_the_file(tmp_path, capsys):
    a = write_run(tmp_path / "a", [1.0])
    assert diagnostics_plot.main([a, "--column", "height", "--out", str(tmp_path / "h.png")]) == 2
    err = capsys.readouterr().err
    assert "diagnostics.csv: no column 'height'" in err and "com_y" in err
    assert diagnostics_plot.main([str(tmp_path / "missing"), "--out", str(tmp_path / "h.png")]) == 2
    assert "missing" in capsys.readouterr().err
