"""Figures, animation and file writers of plans and experiments: the only matplotlib imports.

* ``scene``     -- ``draw_scene`` into an Axes, ``plot_scene``;
* ``figures``   -- ``plot_path``, ``plot_fronts``, ``plot_profiles``, ``plot_front_to_paths``,
  ``plot_convergence``, ``plot_compromise_paths``, ``plot_fronts_comparison``: each returns its
  Figure and takes ``ax=``;
* ``files``     -- those figures written to PNG files atomically (``wmr-plan run``, ``show``, the
  reproduction report);
* ``animation`` -- ``animate(scene, samples, "out.gif")``, ``animation_frames``;
* ``benchmark`` -- the panels of the benchmark report.

Importing it leaves matplotlib's backend alone: in Jupyter the figures show inline, in a script
``plt.show()`` opens them.  ``wmr-plan`` only writes files and chooses the non-interactive Agg
backend itself (``wmr_pymoo.cli``).  The figure functions are re-exported here:
``from wmr_pymoo import viz; viz.plot_path(scene, samples)``.
"""
from wmr_pymoo.viz.animation import animate, animation_frames
from wmr_pymoo.viz.figures import (plot_compromise_paths, plot_convergence, plot_front_to_paths, plot_fronts,
                                   plot_fronts_comparison, plot_path, plot_profiles)
from wmr_pymoo.viz.scene import MAX_DRAWN_ONE_BY_ONE, draw_scene, plot_scene

__all__ = ["MAX_DRAWN_ONE_BY_ONE", "animate", "animation_frames", "draw_scene", "plot_compromise_paths",
           "plot_convergence", "plot_front_to_paths", "plot_fronts", "plot_fronts_comparison", "plot_path",
           "plot_profiles", "plot_scene"]
