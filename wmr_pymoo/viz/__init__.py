"""Figures, animation and file writers of plans and experiments: the only matplotlib imports.

* ``scene``     -- ``draw_scene`` into an Axes, ``plot_scene``;
* ``figures``   -- ``plot_path``, ``plot_fronts``, ``plot_profiles``, ``plot_front_to_paths``,
  ``plot_convergence``, ``plot_compromise_paths``, ``plot_fronts_comparison``: each returns its
  Figure and takes ``ax=``;
* ``files``     -- those figures written to PNG files atomically (``wmr-plan run``, ``show``, the
  reproduction report);
* ``animation`` -- ``animate(scene, samples, "out.gif")``, ``animation_frames``;
* ``benchmark`` -- the panels of the benchmark report.

Importing it selects matplotlib's non-interactive Agg backend.  The figure functions are
re-exported here: ``from wmr_pymoo import viz; viz.plot_path(scene, samples)``.
"""
import matplotlib

matplotlib.use("Agg")

from wmr_pymoo.viz.animation import animate, animation_frames  # noqa: E402
from wmr_pymoo.viz.figures import (plot_compromise_paths, plot_convergence, plot_front_to_paths,  # noqa: E402
                                   plot_fronts, plot_fronts_comparison, plot_path, plot_profiles)
from wmr_pymoo.viz.scene import MAX_DRAWN_ONE_BY_ONE, draw_scene, plot_scene  # noqa: E402

__all__ = ["MAX_DRAWN_ONE_BY_ONE", "animate", "animation_frames", "draw_scene", "plot_compromise_paths",
           "plot_convergence", "plot_front_to_paths", "plot_fronts", "plot_fronts_comparison", "plot_path",
           "plot_profiles", "plot_scene"]
