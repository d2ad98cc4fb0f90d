"""The smooth nonlinear program of one path structure, in CasADi, solved by IPOPT (the only home of casadi).

A trajectory is a cubic NURBS with S uniform spans and fixed weights, traversed under a
``PiecewiseLaw``: span s in the duration h_s, with the local parameter a polynomial of degree d in
the local time, written in the Bernstein basis, xi_s(x) = sum_k b_sk B_k,d(x), b_s0 = 0, b_sd = 1.
The variables are the free control points V_1 ... V_{S+1} (unless the geometry is fixed), the
durations h and the inner Bernstein coefficients but the four that rest at the ends fixes (constants:
b_01 = b_02 = 0, b_{S,d-2} = b_{S,d-1} = 1).  Every span is sampled at m fixed local times
(both ends included, so both sides of every knot are checked), and at each sample

* the speed, |p''|, |p'''| and both wheel torques stay within their limits reduced by relative
  margins (parameters, raised by the caller when a dense re-check finds a violation between samples);
  so do the optional limits the scene gives (``optional_rows``: both wheels' angular speeds, the turn
  rate, the DC motor's two lines per wheel), each with the margin of the speed or of the torque
  (``OPTIONAL_MARGIN``);
* the footprint keeps its radius, plus the distance it can cover within dt/2 of the sample
  (dt/2 times a smooth upper bound of the largest speed at the sample and its neighbours
  + a_max dt^2/8 + dt/2 |v_obs|),
  plus an extra margin, from every obstacle at the sample's time (obstacles move at constant
  velocity; the caller's dense re-check raises the margin where this bound fell short);
* where asked (``walls``: a scene whose workspace edge is a wall, once a result came too near it),
  the footprint keeps the same distance (without an obstacle's speed) from each of the workspace's
  four walls: x - x_min, x_max - x, y - y_min, y_max - y (linear rows); a map
  (``fields``) keeps it in its distance field's lower bound, one row per sample whatever the map's
  detail, through the field's second-order Taylor model at the sample (``NLPFormulation.field_values``);

with b_s,k+1 >= b_sk (so xi is increasing: the robot never reverses), u' and u'' continuous at the
junctions and u' = u'' = 0 at both ends (rest, zero torque; by those constants).  A scene's start and goal headings
are linear constraints on the free control points: V_1 - V_0 and V_{S+2} - V_{S+1} parallel to the
heading, with a length of at least ``HEADING_MIN_DISTANCE`` robot radii; a straight stretch
(``goal_approach``, ``start_departure``) puts the control points of the search's end segment's spans
on the heading ray, in order, the spans' far end at least the stretch's length away (linear rows).  The objective is the travel time
(``min_time``) or the effort at a given travel time (``min_effort``, the epsilon-constraint form),
the effort by Simpson's rule on each span's samples.  The goal may move: the last control point is
goal + v_goal T.  See docs/formulation.md ("Refinement").

The package, by job (``TrajectoryNLP`` is the one class the rest of wmr_pymoo uses; each module's
class builds on the one before):

* ``backend`` -- ``CASADI``: the CasADi namespace of ``model.physics`` (the physics the search's
  NumPy model evaluates, written once), its square roots smoothed so that derivatives stay finite;
* ``formulation`` -- ``NLPFormulation``: the variables, the time law in Bernstein form, the rows and
  the objective as CasADi expressions built from ``model.physics``; ``pack``, ``unpack``, ``problem``;
  the scene's start, goal and headings are parameters (``scene_parameters``), so the generated code
  is the same for every start and goal of one structure (compiled once);
* ``derivatives`` -- ``NLPDerivatives``: the Hessian, the Jacobian and the gradient assembled block
  by block, their C code and its compilation (``refine.native``);
* ``solver`` -- ``TrajectoryNLP``: IPOPT's options and linear solver (``refine.kkt``), the warm start
  and scaling (``pose``), the iteration callback (the stop rules, the best feasible iterate kept),
  ``solve`` and its ``Solution``.

Importing it has no side effect: CasADi's OpenBLAS is set to one thread when the first solver is
built.

Why IPOPT on this form: the torques are affine in (u'', u'^2) along a fixed path, but the jerk
limit, the zero-torque ends, the moving obstacles and (in ``full`` mode) the free geometry make the
problem non-convex anyway; an interior-point NLP solver with exact second derivatives handles all
of them at once, and each result is re-checked densely by the NumPy model before it is kept.
"""
from wmr_pymoo.model.timelaw import bernstein_to_power
from wmr_pymoo.refine.nlp.backend import CASADI
from wmr_pymoo.refine.nlp.formulation import OPTIONAL_MARGIN, WALLS, NLPFormulation, optional_rows
from wmr_pymoo.refine.nlp.derivatives import NLPDerivatives
from wmr_pymoo.refine.nlp.solver import (BEST_ITERATE_GAP, CASADI_BLAS, DEFAULT_MARGINS, FEASIBLE_TOL, IPOPT_OPTIONS,
                                         STALL_PROGRESS, STALL_VIOLATION, STALL_WINDOW, WARM_OPTIONS, Solution,
                                         TrajectoryNLP, stalled)
