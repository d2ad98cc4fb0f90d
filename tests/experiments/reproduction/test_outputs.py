"""Where ``wmr-plan reproduce`` and ``wmr-plan benchmark`` write, checked before any run (issue 13, items 4 and 7)."""
import pytest

from wmr_pymoo.cli import main
from wmr_pymoo.experiments.reproduction import reproduce
from wmr_pymoo.output.rundir import REPRODUCTION_OWNS, RunFolder, run_folder

# Dask clusters (LocalCluster worker processes): one such module at a time, on one xdist worker
pytestmark = pytest.mark.xdist_group("dask")


@pytest.fixture
def no_runs(monkeypatch):
    """Fail the test if any run starts: the options must be refused first."""
    def fail(*a, **k):
        raise AssertionError("runs started before the options were checked")
    monkeypatch.setattr(reproduce, "execute", fail)


def _tree(root):
    return sorted(str(p.relative_to(root)) for p in root.rglob("*"))


@pytest.mark.parametrize("report", ["elsewhere/REPORT.md", "out/sub/REPORT.md"])
def test_a_report_that_cannot_link_the_figures_is_refused_before_the_runs(tmp_path, no_runs, capsys, report):
    # the report's image links are relative: it must lie in --out or a folder above it
    code = main(["reproduce", "--apps", "app1", "--seeds", "1", "--workers", "1", "--out", str(tmp_path / "out"),
                 "--report", str(tmp_path / report)])
    err = capsys.readouterr().err
    assert code == 2 and "--report" in err and "must lie in the folder --out" in err
    assert len(err.strip().splitlines()) == 1 and _tree(tmp_path) == []


def test_the_report_may_lie_in_out_or_above():
    assert reproduce.report_location("a/b", "a/b/R.md")[1].name == "R.md"  # written with the set
    assert reproduce.report_location("a/b", "a/R.md")[1] is None  # written after the swap
    assert reproduce.report_location("a/b", None)[0].as_posix() == "a/b/REPORT.md"


def test_a_folder_of_someone_elses_files_is_refused_before_the_runs(tmp_path, no_runs, capsys):
    (tmp_path / "thesis.tex").write_text("x")
    assert main(["reproduce", "--apps", "app1", "--out", str(tmp_path)]) == 2
    assert "not empty" in capsys.readouterr().err and _tree(tmp_path) == ["thesis.tex"]


def test_a_reproduction_folder_keeps_no_figures_of_an_earlier_one(tmp_path):
    # an earlier reproduction of all five applications, then one of app1 only: the app5 figures go
    out = tmp_path / "r"
    with run_folder(out, owns=REPRODUCTION_OWNS, marker="results.json") as f, f.transaction() as staging:
        for name in ("fig07_app1_paths.png", "fig16_app5_fronts.png", "REPORT.md"):
            (staging / name).write_text("old")
    with run_folder(out, owns=REPRODUCTION_OWNS, marker="results.json") as f, f.transaction() as staging:
        (staging / "fig07_app1_paths.png").write_text("new")
    assert _tree(out) == ["fig07_app1_paths.png"] and (out / "fig07_app1_paths.png").read_text() == "new"


def test_a_busy_reproduction_folder_exits_4(tmp_path, no_runs, capsys):
    holder = RunFolder(tmp_path / "r", owns=REPRODUCTION_OWNS, marker="results.json").lock()
    try:
        assert main(["reproduce", "--apps", "app1", "--out", str(tmp_path / "r")]) == 4
    finally:
        holder.unlock()
    assert "being written by another run" in capsys.readouterr().err


def test_benchmark_checks_its_folders_before_the_runs(tmp_path, monkeypatch, capsys):
    import wmr_pymoo.experiments.benchmark.runner as runner

    def fail(*a, **k):
        raise AssertionError("runs started before the options were checked")
    monkeypatch.setattr(runner, "run_grid", fail)
    (tmp_path / "file").write_text("x")
    base = ["benchmark", "--problems", "zdt1", "--algorithms", "hmode", "--seeds", "1", "--budget", "200",
            "--workers", "0", "--quiet"]
    assert main(base + ["--out", str(tmp_path / "file")]) == 2
    assert "--out" in capsys.readouterr().err
    assert main(base + ["--out", str(tmp_path / "b"), "--runs", str(tmp_path / "file")]) == 2
    assert "--runs" in capsys.readouterr().err
    holder = RunFolder(tmp_path / "b", owns=("*",)).lock()
    try:
        assert main(base + ["--out", str(tmp_path / "b")]) == 4
    finally:
        holder.unlock()
