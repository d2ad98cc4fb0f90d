"""Optimization algorithms that plug into pymoo.

``HMODE`` is the heterogeneous multi-objective differential evolution of the paper
(Section 3.2 and Appendix); :func:`hmode_paper` returns it with the paper's settings.
"""

from wmr_pymoo.algorithms.hmode import DEFAULT_VARIANTS, HMODE, VARIANTS

#: Number of generations the paper runs HMODE for (Section 3.2.1: "the CC of 0.95,
#: number of population (NP) of 100 and the maximum generations of 100").
PAPER_N_GEN = 100


def hmode_paper(**kwargs):
    """HMODE with the paper's settings: ``HMODE(pop_size=100, CR=0.95)``.

    The paper's budget is 100 generations (NP = 100, i.e. 10,000 trial evaluations
    plus the initial 100); the termination is not part of the algorithm object, pass
    it to ``minimize``::

        minimize(problem, hmode_paper(), ("n_gen", PAPER_N_GEN), seed=1)

    Parameters
    ----------
    **kwargs
        Further :class:`HMODE` arguments (e.g. ``node_assignment``); ``pop_size`` and
        ``CR`` may be overridden too.

    Returns
    -------
    HMODE
    """
    params = dict(pop_size=100, CR=0.95)
    params.update(kwargs)
    return HMODE(**params)


__all__ = ["HMODE", "VARIANTS", "DEFAULT_VARIANTS", "PAPER_N_GEN", "hmode_paper"]
