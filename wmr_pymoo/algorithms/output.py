"""Progress the pymoo way: pymoo's ``Output`` columns plus the best feasible value of a named objective.

``PlanningOutput`` is pymoo's ``MultiObjectiveOutput`` (``n_gen``, ``n_eval``, ``n_nds``, ``cv_min``,
``cv_avg``, and ``eps``/``indicator`` or ``igd``/``gd``/``hv``) with one more column when the
problem names its objectives (``problem.objective_names``, e.g. ``WMRProblem``'s ``("T",
"effort")``): ``min T``, the smallest travel time among the feasible non-dominated solutions (``-``
while none is feasible).  ``HMODE`` and ``nsga2_paper`` display it with ``verbose=True``::

    minimize(WMRProblem("app1"), HMODE(), ("n_gen", 100), seed=1, verbose=True)

``ProgressLines`` prints the same header and rows every k-th generation only (``wmr-plan run``'s
progress).
"""
from __future__ import annotations

import numpy as np
from pymoo.core.callback import Callback
from pymoo.util.display.column import Column
from pymoo.util.display.multi import MultiObjectiveOutput

__all__ = ["BestFeasible", "PlanningOutput", "ProgressLines"]


class BestFeasible(Column):
    """Column: the smallest value of objective ``k`` among the feasible solutions of ``algorithm.opt``.

    Parameters
    ----------
    k : int
        Objective index.
    name : str
        Header (e.g. ``"min T"``).
    decimals : int
        Digits after the point (fixed-point, unlike pymoo's columns, which switch to an exponent from 10 on).
    """

    def __init__(self, k: int, name: str, decimals: int = 3, width: int = 10):
        super().__init__(name, width=max(width, len(name)))
        self.k = k
        self.decimals = decimals

    def update(self, algorithm):
        F, feas = algorithm.opt.get("F", "feas")
        self.value = float(F[feas, self.k].min()) if np.any(feas) else None

    def text(self):
        text = "-" if self.value is None else f"{self.value:.{self.decimals}f}"
        return text.rjust(self.width)


class PlanningOutput(MultiObjectiveOutput):
    """pymoo's ``MultiObjectiveOutput`` and, if the problem names its objectives, ``min <first name>``."""

    def initialize(self, algorithm):
        super().initialize(algorithm)
        names = getattr(algorithm.problem, "objective_names", None)
        if names:
            self.columns.append(BestFeasible(0, f"min {names[0]}"))


class ProgressLines(Callback):
    """A pymoo callback that prints an ``Output``'s header once and its row every ``every``-th generation.

    The output is updated every generation (its ``eps`` indicator compares consecutive
    generations), and a row is printed at generation 1, every ``every``-th one and at ``n_gen``.

    Parameters
    ----------
    n_gen : int
        The run's number of generations (the last row).
    every : int, optional
        Default ``n_gen // 10`` (about ten rows), at least 1.
    output : pymoo Output, optional
        Default ``PlanningOutput()``.
    write : callable
        Called with each line (default ``print``).
    """

    def __init__(self, n_gen: int, every: int | None = None, output=None, write=print):
        super().__init__()
        self.n_gen = int(n_gen)
        self.every = max(1, self.n_gen // 10 if every is None else int(every))
        self.output = PlanningOutput() if output is None else output
        self.write = write
        self._header = False

    def notify(self, algorithm):
        self.output(algorithm)
        g = algorithm.n_gen
        if g == 1 or g % self.every == 0 or g == self.n_gen:
            if not self._header:
                self.write(self.output.header(border=True))
                self._header = True
            self.write(self.output.text())
