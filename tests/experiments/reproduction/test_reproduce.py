"""wmr-plan reproduce: a tiny reproduction writes the report, and its numbers match a recomputation."""
import json
import re

import numpy as np
import pytest

from wmr_pymoo.experiments.reproduction import analysis, paper, report, reproduce, runs
from wmr_pymoo.cli import main
from wmr_pymoo.indicators.reference import REFERENCE, normalization

# Dask clusters (LocalCluster worker processes): one such module at a time, on one xdist worker
pytestmark = pytest.mark.xdist_group("dask")

SETTINGS = runs.Settings(apps=("app1",), seeds=2, pop_size=50, n_gen=50, t_run=0.5, workers=2)


@pytest.fixture(scope="module")
def repro(tmp_path_factory):
    out = tmp_path_factory.mktemp("repro")
    lines = []
    result = reproduce.reproduce(SETTINGS, out, progress=lines.append)
    return result, out, lines


def _mains(result, alg=None):
    return sorted((r for r in result["runs"] if r["kind"] == "main" and alg in (None, r["algorithm"])),
                  key=lambda r: (r["algorithm"], r["seed"]))


def _hand_nondominated(F):
    keep = [i for i, a in enumerate(F)
            if not any(np.all(b <= a) and np.any(b < a) for j, b in enumerate(F) if j != i)]
    return F[keep]


@pytest.mark.slow  # reads the tiny reproduction's planning runs
def test_report_headings_figures_and_progress(repro):
    result, out, lines = repro
    text = (out / "REPORT.md").read_text()
    for heading in ("## Tables IV–VIII", "### Table IV: app1", "## Table IX", "## Table X",
                    "## Tables I and II", "## Figures 7–11", "## Figures 12–16", "## Discussion"):
        assert heading in text, heading
    for name in ("fig07_app1_paths.png", "fig12_app1_fronts.png"):
        assert (out / name).stat().st_size > 10_000 and f"]({name})" in text
    assert not list(out.glob(".*"))  # no temporary files left behind
    assert len(lines) == 8 and all(re.match(r"\[\d/8\] app1 ", s) for s in lines)


@pytest.mark.slow  # reads the tiny reproduction's planning runs
def test_afmf_table_equals_hand_recomputation(repro):
    result, out, _ = repro
    a = result["analyses"][0]
    mu_by_alg = {"nsga2": [], "hmode": []}
    F1_by_alg = {"nsga2": [], "hmode": []}
    for seed in (1, 2):
        fronts = {r["algorithm"]: r["front_F"] for r in _mains(result) if r["seed"] == seed}
        assert all(len(F) for F in fronts.values())  # this budget is feasible on app1 for seeds 1, 2
        U = _hand_nondominated(np.vstack(list(fronts.values())))
        lo, hi = U.min(axis=0), U.max(axis=0)
        for alg, F in fronts.items():
            mu = (np.clip((hi[0] - F[:, 0]) / (hi[0] - lo[0]), 0, 1) + np.clip((hi[1] - F[:, 1]) / (hi[1] - lo[1]), 0, 1)) / 2
            mu_by_alg[alg].append(mu.max())
            F1_by_alg[alg].append(F[np.argmax(mu), 0])
    rows = analysis.afmf_rows(a)
    text = (out / "REPORT.md").read_text()
    for alg in ("nsga2", "hmode"):
        assert rows[alg][2]["median"] == pytest.approx(np.median(mu_by_alg[alg]), abs=1e-12)
        assert rows[alg][0]["median"] == pytest.approx(np.median(F1_by_alg[alg]), abs=1e-12)
        line = next(s for s in text.splitlines() if s.startswith(f"| {runs.LABEL[alg]} | "))
        assert report._cell(rows[alg][2]) in line and report._cell(rows[alg][0]) in line


@pytest.mark.slow  # reads the tiny reproduction's planning runs
def test_ix_metrics_equal_hand_recomputation(repro):
    result, _, _ = repro
    a = result["analyses"][0]
    R = _hand_nondominated(np.unique(np.vstack([r["front_F"] for r in _mains(result)]), axis=0))
    R = R[np.argsort(R[:, 0])]
    np.testing.assert_array_equal(R, a["reference_front"])
    norm = normalization("app1")
    for alg in ("nsga2", "hmode"):
        for r, m in zip(_mains(result, alg), a["metrics"][alg]):
            F = r["front_F"][np.lexsort((r["front_F"][:, 1], r["front_F"][:, 0]))]
            d = np.linalg.norm(np.diff(F, axis=0), axis=1)
            d_f, d_l = np.linalg.norm(R[0] - F[0]), np.linalg.norm(R[-1] - F[-1])
            ssm = (d_f + d_l + np.abs(d - d.mean()).sum()) / (d_f + d_l + len(d) * d.mean())
            assert m["ssm"] == pytest.approx(ssm, rel=1e-12)
            Fn, Rn = norm.forward(F), norm.forward(R)
            igd = np.mean([np.min(np.linalg.norm(np.maximum(Fn - z, 0), axis=1)) for z in Rn])
            assert m["igd_plus"] == pytest.approx(igd, rel=1e-12)
            assert m["n_front"] == len(F) and 0 < m["rni"] <= 1
        s = analysis.ix_stats(a, alg)
        assert s["SSM"]["median"] == pytest.approx(np.median([m["ssm"] for m in a["metrics"][alg]]))


@pytest.mark.slow  # reads the tiny reproduction's planning runs
def test_oo_from_measured_times(repro):
    for r in _mains(repro[0]):
        assert 0 < r["t_pfp"] <= r["t_total"]
        assert r["oo"] == (r["t_total"] - r["t_pfp"]) / r["t_pfp"]
        assert r["n_eval"] == r["n_eval_timed"] >= SETTINGS.pop_size * SETTINGS.n_gen * 0.9


@pytest.mark.slow  # reads the tiny reproduction's planning runs
def test_effort_runs_respect_t_run_over_first_generation(repro):
    efforts = [r for r in repro[0]["runs"] if r["kind"] == "effort"]
    assert len(efforts) == 4
    for e in efforts:
        assert e["t_run_exceeds_first_gen"] and e["t_run"] > e["t_first_gen"] == max(e["t_gen"])
        assert e["t_gen"][0] < e["t_gen"][1] < e["elapsed"] and e["elapsed"] >= e["t_run"]
        assert e["ae"] == e["t_run"] / e["n_eval"] and e["n_gen"] >= 2


@pytest.mark.slow  # reads the tiny reproduction's planning runs
def test_results_json_full_precision(repro):
    result, out, _ = repro
    data = json.loads((out / "results.json").read_text())
    for saved, run in zip(data["runs"], result["runs"]):
        if run["kind"] == "main":
            np.testing.assert_array_equal(np.array(saved["front_F"]).reshape(-1, 2), run["front_F"])
            assert saved["t_total"] == run["t_total"]


def test_param_study_algorithms_and_tables():
    nsga = runs.build_algorithm("nsga2", 20, {"cp": 0.5, "mp": 0.1})
    assert nsga.mating.crossover.prob.value == 0.5 and nsga.mating.mutation.prob_var.value == 0.1
    assert runs.build_algorithm("hmode", 20, {"CR": 0.3}).CR == 0.3
    jobs = runs.make_jobs(runs.Settings(apps=("app1",), seeds=1, param_study=True, param_seeds=2))
    assert sum(k == "param" for k, _ in runs.param_jobs(runs.Settings(apps=("app1",), seeds=1, param_study=True, param_seeds=2))) == 2 * (50 + 18)
    cells = {("nsga2", ("cp", 0.7), ("mp", 0.01)): [{"seed": 1, "min_F1": 30.5, "F1_compromise": 33.0}],
             ("hmode", ("CR", 0.95)): [{"seed": 1, "min_F1": 31.25, "F1_compromise": 34.0}]}
    assert "30.5 / 22.4" in "\n".join(report.table_i(cells))
    assert "| 0.95 | 31.25 | 34 | 21.2 |" in "\n".join(report.table_ii(cells))


def test_claim_check_counts_apps_and_pairs():
    def app(h, n):
        return {"metrics": {"hmode": [{"seed": k, "rni": v} for k, v in enumerate(h, 1)],
                            "nsga2": [{"seed": k, "rni": v} for k, v in enumerate(n, 1)]}}
    c = analysis.claim_check([app([0.3, 0.6], [0.2, 0.5]), app([0.1, 0.1], [0.2, 0.2])], "rni", True)
    assert (c["apps_better"], c["n_apps"], c["pairs_better"], c["pairs"], c["verdict"]) == (1, 2, 2, 4, "mixed")


def test_paper_eq23_check_and_reference_bounds():
    assert paper.eq23(paper.PAPER_AFMF["app1"], "nsga2") == pytest.approx(0.4875, abs=1e-4)
    assert paper.eq23(paper.PAPER_AFMF["app2"], "hmode") == pytest.approx(0.77225, abs=2e-4)
    assert set(REFERENCE) == set(runs.APPS)


def test_cli_rejects_unknown_app(tmp_path, capsys):
    assert main(["reproduce", "--apps", "app9", "--out", str(tmp_path)]) == 2
    assert "apps" in capsys.readouterr().err


def test_param_run_is_kept_apart_from_main_runs():
    kwargs = dict(app="app1", algorithm="hmode", seed=1, pop_size=10, n_gen=2, params={"CR": 0.5})
    r = runs._run_job(("param", kwargs))
    assert r["kind"] == "param" and r["params"] == {"CR": 0.5}
    assert analysis.analyse_params([r])[("hmode", ("CR", 0.5))][0]["seed"] == 1
