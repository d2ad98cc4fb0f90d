"""A narrow passage planned end to end (slow): the bent corridor of ``benchmarks/scenes/corridor_bend.toml``
leaves 2 cm per side for the 0.16 m footprint.  Its reference front (``corridor_bend.csv`` beside it) is
an independent optimal-control computation (``benchmarks/ocp_reference.py``: direct multiple
shooting, no code of ``wmr_pymoo.refine``), so the planner's efforts are judged against numbers it did
not make."""
from pathlib import Path

import numpy as np
import pytest

from wmr_pymoo.indicators import hypervolume
from wmr_pymoo.planner import plan, verify
from wmr_pymoo.refine import RefineOptions
from wmr_pymoo.refine.policies import reach_fraction
from wmr_pymoo.world.scenario import load_scenario

SCENES = Path(__file__).resolve().parents[2] / "benchmarks" / "scenes"


@pytest.mark.slow
def test_a_bent_corridor_two_cm_wider_per_side_is_planned_near_its_reference(compiled):
    scene = load_scenario(SCENES / "corridor_bend.toml")
    ref = np.loadtxt(SCENES / "corridor_bend.csv", delimiter=",", skiprows=1, ndmin=2)
    # light search, the default refined structure (12 spans, 13 samples: the reach fraction of a run)
    result = plan(scene, pop_size=40, n_gen=20, seed=1, refine="full", refine_options=RefineOptions(starts=1, points=5))
    F = result.F[np.argsort(result.F[:, 0])]
    assert len(F) >= 5
    # every member is collision-free in continuous time by the exact dense check, although the NLP's rows
    # kept only a fraction of the between-samples reach: the corridor leaves 2 cm per side, at least
    # twice the full reach (about s/2 = 1.5 cm), so 1/8 + s/(4R) = 0.17, s = 4.29 m / 144
    chord = float(np.linalg.norm(scene.goal - scene.start))
    assert reach_fraction(chord / 144, 0.16, 8, 0.02) == pytest.approx(0.1716, abs=1e-4)
    assert all(verify(t)["feasible"] for t in result.trajectories)
    # the passage only admits centre paths 4 cm wide.  These light settings gave, on main (the rows kept
    # the full reach) and with the reach fraction: least T 1.141 -> 1.066 x the reference's, HV ratio
    # 0.942 -> 0.985, effort at equal T (the least effort of members no slower, median over the
    # reference's points the front reaches) 2.10 -> 1.50 x; main fails each bound below
    assert F[0, 0] <= 1.10 * ref[:, 0].min()
    ratios = [F[F[:, 0] <= T, 1].min() / E for T, E in ref if T >= F[0, 0]]
    assert len(ratios) >= 10
    assert np.median(ratios) <= 1.6
    ideal, nadir = ref.min(axis=0), ref.max(axis=0)  # normalized by the reference's box, reference point 1.1
    assert hypervolume(F, ideal, nadir) / hypervolume(ref, ideal, nadir) >= 0.97
