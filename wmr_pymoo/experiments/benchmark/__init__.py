"""The benchmark suite: HMODE against pymoo's built-in algorithms on equal evaluation budgets.

* ``suite``    -- problems, which (algorithm, problem) pairs apply (and why not), the run grid;
* ``runner``   -- one run (``run_one``), the resumable grid on the executor (``run_grid``);
* ``analysis`` -- from the result files to metrics, reference fronts, statistics and curves;
* ``report``   -- figures, ``REPORT.md``, ``analysis.json``, ``runs_summary.csv``;
* ``command``  -- ``wmr-plan benchmark`` (``python -m wmr_pymoo.experiments.benchmark``).

The algorithms come from ``wmr_pymoo.algorithms.registry``.
"""
