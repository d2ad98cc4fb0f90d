"""pymoo operators by role: the initial population, and the DE pieces HMODE is made of.

* ``sampling``  -- ``CorridorSampling`` (initial paths near the start-goal segment);
* ``routes``    -- ``RouteSampling`` (initial paths along the map's distinct routes);
* ``choice``    -- ``DefaultSampling`` (the sampling a problem names), ``make_sampling`` (from a name);
* ``selection`` -- which members a DE mutation combines: random indices, the best of the first front;
* ``mutation``  -- the paper's five DE mutation variants, scaling factors, re-draws, bounce-back;
* ``crossover`` -- binomial crossover;
* ``adaptation``, ``sbx_island``, ``time_scaling`` -- the adaptive HMODE's learning and its sixth and
  seventh islands (NSGA-II's variation; time-scaled copies of paths on trajectory problems).

The DE kernels are plain NumPy functions that take an explicit ``random_state``.
"""
