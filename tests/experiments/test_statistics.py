"""Statistics over seeds: Holm's correction, verdicts against the reference algorithm, ranks, summaries."""
import math

import pytest

from wmr_pymoo.experiments.statistics import (average_ranks, compare_to_reference, holm, median_iqr, min_holm_p,
                                              ranksum, summary)


def test_holm_and_verdicts():
    adj = holm([0.01, 0.04, 0.03, None])
    assert adj[:3] == pytest.approx([0.03, 0.06, 0.06]) and adj[3] is None
    v = {"hmode": [5, 6, 7, 8, 9, 10], "better": [11, 12, 13, 14, 15, 16], "same": [5, 6, 7, 8, 9, 10.5],
         "worse": [0, 1, 2, 3, 4, 4.5]}
    c = compare_to_reference(v, "hmode", higher_is_better=True)
    assert c["better"]["verdict"] == "loss" and c["worse"]["verdict"] == "win" and c["same"]["verdict"] == "tie"
    assert c["better"]["p_holm"] >= c["better"]["p"]
    ci = compare_to_reference({"hmode": [0.1] * 6, "x": [float("inf")] * 6}, "hmode", higher_is_better=False)
    assert ci["x"]["verdict"] == "win"  # an algorithm that never finds a feasible point loses on IGD+
    r = average_ranks({"p1": {"a": 1.0, "b": 2.0}, "p2": {"a": 3.0, "b": 3.0, "c": 4.0}}, True)
    assert r["b"]["mean_rank"] == pytest.approx((1 + 2.5) / 2) and r["c"]["n_problems"] == 1
    assert median_iqr([1, 2, 3, 4, 5]) == (3.0, 2.0, 4.0)


def test_summary_and_smallest_p():
    assert summary([3.0, None, 1.0, float("nan"), 2.0]) == {"median": 2.0, "min": 1.0, "max": 3.0, "n": 3}
    assert summary([None])["n"] == 0 and math.isnan(summary([])["median"])
    # complete separation of 5 against 5: z = (40 - 27.5) / sqrt(5 * 5 * 11 / 12) = 2.611, p = 0.00902
    assert ranksum([0, 1, 2, 3, 4], [5, 6, 7, 8, 9])[1] == pytest.approx(0.009023, abs=1e-6)
    assert min_holm_p(5, 1) == pytest.approx(0.009023, abs=1e-6) and min_holm_p(5, 13) == pytest.approx(0.1173, abs=1e-4)
    assert min_holm_p(3, 200) == 1.0 and min_holm_p(5, 0) == 1.0
    assert ranksum([1.0, 1.0], [1.0, 1.0]) == (0.0, 1.0)
