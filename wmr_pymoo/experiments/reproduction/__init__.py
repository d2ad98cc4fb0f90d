"""The reproduction of the paper's Tables I, II, IV-X and Figures 7-16 (``wmr-plan reproduce``).

* ``paper``     -- the paper's numbers, quoted;
* ``runs``      -- ``Settings``, the jobs, one main run and one effort run, their execution;
* ``analysis``  -- reference fronts, indicators, shared AFMF bounds, table statistics, claim checks;
* ``figures``   -- Figures 7-16;
* ``report``    -- the markdown tables, the discussion and ``REPORT.md``;
* ``reproduce`` -- ``reproduce(Settings(...), out_dir)``, the whole pipeline.
"""
