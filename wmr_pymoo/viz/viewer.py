"""The interactive front viewer (``wmr-plan view``): one self-contained HTML page of a finished run.

The page shows the run's fronts (the final front and, for a refined run, the search's), the
compromise marked and each member's T and effort on hover.  Clicking a member shows its path on the
map, its speed, acceleration, torque and wheel-speed profiles with the limits, and a time slider and
a play button that move the robot's footprint (with its heading), every moving obstacle and the
moving goal.  The scene (workspace, obstacles and map, start and goal headings) is drawn to scale.

Written with Bokeh, its only import in the package: the page's interaction (the tap on a member, the
slider, the play button) is made of Bokeh models (``TapTool``, ``Slider``, ``Button``, ``CustomJS``)
inside the layout itself, so the layout ``view_figure`` returns behaves the same shown in a notebook
(``bokeh.io.show``) as written to a file; BokehJS is embedded once, inline (no network, no server).
All members' samples travel in one ``ColumnDataSource`` of float32 columns, which Bokeh encodes as
base64 binary (``benchmarks/bench_view_size.py`` measures the page).
"""
from __future__ import annotations

from pathlib import Path

from bokeh.embed import file_html
from bokeh.layouts import column, gridplot, row
from bokeh.models import (Arrow, Button, ColumnDataSource, CustomJS, Div, HoverTool, Label, Legend, LegendItem,
                          Range1d, Slider, Span, TapTool, VeeHead)
from bokeh.plotting import figure
from bokeh.resources import INLINE
import numpy as np

from wmr_pymoo.output.atomic import atomic_write_text, check_output_file
from wmr_pymoo.viz.view_data import COLUMNS, RunView, load_view

__all__ = ["LIMIT_SHOWN", "view_figure", "write_view"]

#: A limit line is drawn within a profile's axis when the data reach this fraction of the limit (the rule of
#: viz.figures.LIMIT_SHOWN, for the static profiles);
#: below it the axis is scaled to the data and the limit is given as text (a small robot's torques
#: are 1 % of their limit: at the limit's scale they would be a flat line).
LIMIT_SHOWN = 0.2

#: Frame of the map, px (the longer side of the workspace).
MAP_PX = 520

_KIND_STYLE = {"final": ("#1f77b4", "circle"), "search": ("#999999", "square"), "infeasible": ("#d62728", "x")}

#: The page's behaviour.  ``select(m)`` shows member m; ``at_time(t)`` moves everything to time t.
_JS = r"""
const S = store.data;
function member_data(m) {
  const a = offsets[m], b = offsets[m + 1], d = {};
  for (const k of cols) d[k] = Array.from(S[k].slice(a, b));
  return d;
}
function interp(ts, ys, t) {
  const n = ts.length;
  if (t <= ts[0]) return ys[0];
  if (t >= ts[n - 1]) return ys[n - 1];
  let lo = 0, hi = n - 1;
  while (hi - lo > 1) { const mid = (lo + hi) >> 1; if (ts[mid] <= t) lo = mid; else hi = mid; }
  const w = (t - ts[lo]) / (ts[hi] - ts[lo]);
  return ys[lo] + w * (ys[hi] - ys[lo]);
}
function fmt(x, unit) { return (Math.abs(x) >= 100 ? x.toFixed(1) : x.toPrecision(3)) + " " + unit; }
function yrange(plot, label, arrays, lim, symmetric, unit, name) {
  let lo = Infinity, hi = -Infinity;
  for (const a of arrays) for (const v of a) { if (v < lo) lo = v; if (v > hi) hi = v; }
  const peak = Math.max(Math.abs(lo), Math.abs(hi));
  let text = "";
  if (lim !== null) {
    if (peak >= limit_shown * lim) { hi = Math.max(hi, lim); if (symmetric) lo = Math.min(lo, -lim); }
    else text = name + " limit " + (symmetric ? "\u00b1" : "") + fmt(lim, unit) + " off scale: peak " +
                (100 * peak / lim).toFixed(1) + " % of it";
  }
  if (!symmetric) lo = Math.min(lo, 0);
  const pad = 0.08 * Math.max(hi - lo, 1e-12);
  plot.y_range.start = lo - pad; plot.y_range.end = hi + pad;
  label.text = text;
  return peak;
}
function at_time(t) {
  const d = member_data(state.data.member[0]);
  const x = interp(d.t, d.x, t), y = interp(d.t, d.y, t), th = interp(d.t, d.theta, t);
  robot.data = {x: [x], y: [y], hx: [x + radius * Math.cos(th)], hy: [y + radius * Math.sin(th)]};
  if (footprint.length) {  // the oriented footprint, turned by the heading about the robot's origin
    const c = Math.cos(th), s = Math.sin(th);
    robot_fp.data = {x: footprint.map(p => x + c * p[0] - s * p[1]), y: footprint.map(p => y + s * p[0] + c * p[1])};
  }
  const xs = [], ys = [];
  for (const o of moving) {  // displaced by t v, or by its track's samples (held at the ends) ...
    const dx = o.track ? interp(o.track.t, o.track.dx, t) : o.v[0] * t;
    const dy = o.track ? interp(o.track.t, o.track.dy, t) : o.v[1] * t;
    if (o.track && o.track.th) {  // ... and turned about its pivot if its track turns
      const a = interp(o.track.t, o.track.th, t), c = Math.cos(a), s = Math.sin(a), px = o.pivot[0], py = o.pivot[1];
      xs.push([o.rx.map((r, k) => r.map((v, i) => px + dx + c * (v - px) - s * (o.ry[k][i] - py)))]);
      ys.push([o.ry.map((r, k) => r.map((v, i) => py + dy + s * (o.rx[k][i] - px) + c * (v - py)))]);
      continue;
    }
    xs.push([o.rx.map(r => r.map(v => v + dx))]);
    ys.push([o.ry.map(r => r.map(v => v + dy))]);
  }
  if (moving.length) moving_src.data = {xs: xs, ys: ys, name: moving_src.data.name};
  const gx = goal.x + goal.v[0] * t, gy = goal.y + goal.v[1] * t;
  const gd = {x: [gx], y: [gy]};
  if (goal.heading !== null) { gd.hx = [gx + 2 * radius * Math.cos(goal.heading)]; gd.hy = [gy + 2 * radius * Math.sin(goal.heading)]; }
  goal_src.data = gd;
  for (const s of spans) s.location = t;
  clock.text = "t = " + t.toFixed(2) + " s: x = " + x.toFixed(3) + " m, y = " + y.toFixed(3) + " m, heading " +
               (th * 180 / Math.PI).toFixed(1) + "\u00b0";
  state.data.t[0] = t;
}
function select(m) {
  const d = member_data(m), info = members[m];
  state.data = {member: [m], t: [state.data.t[0]]};
  path.data = {x: d.x, y: d.y};
  profile.data = {t: d.t, v: d.v, acc: d.acc, tau_r: d.tau_r, tau_l: d.tau_l, w_r: d.w_r, w_l: d.w_l};
  const T = d.t[d.t.length - 1];
  plots[0].x_range.start = 0; plots[0].x_range.end = T;
  const pv = yrange(plots[0], labels[0], [d.v], limits.v_max, false, "m/s", "speed");
  const pa = yrange(plots[1], labels[1], [d.acc], limits.a_max, false, "m/s\u00b2", "acceleration");
  const pt = yrange(plots[2], labels[2], [d.tau_r, d.tau_l], limits.tau_max, true, "N\u00b7m", "torque");
  const pw = yrange(plots[3], labels[3], [d.w_r, d.w_l], limits.w_ref, true, "rad/s", "v_max/r");
  selected.text = "<b>" + info.label + "</b>: <span id='wmr-T'>T = " + info.T.toFixed(3) + " s</span>, effort = " +
    info.effort.toPrecision(4) + " s" + (m === best && feasible ? " (the compromise)" : "") +
    "<br>peaks: speed " + fmt(pv, "m/s") + " (limit " + fmt(limits.v_max, "m/s") + "), acceleration " +
    fmt(pa, "m/s\u00b2") + " (limit " + fmt(limits.a_max, "m/s\u00b2") + "), torque " + fmt(pt, "N\u00b7m") +
    " (limit " + fmt(limits.tau_max, "N\u00b7m") + "), wheel speed " + fmt(pw, "rad/s");
  const t = Math.min(slider.value, T);
  slider.end = T; slider.step = T / 1000;
  if (slider.value !== t) slider.value = t; else at_time(t);
}
"""

# A tap may hit members of both fronts at once (a search member under a refined one): once every
# source has taken the tap's selection, the first front in ``fronts`` (the final one) wins.
_ON_TAP = _JS + r"""
if (!source.selected.indices.length || window.wmr_tap_pending) return;
window.wmr_tap_pending = true;
setTimeout(function () {
  window.wmr_tap_pending = false;
  const chosen = fronts.find(s => s.selected.indices.length);
  if (!chosen) return;
  for (const other of fronts) if (other !== chosen && other.selected.indices.length) other.selected.indices = [];
  select(chosen.data.member[chosen.selected.indices[0]]);
}, 0);
"""

_ON_TIME = _JS + "at_time(slider.value);"

_ON_PLAY = r"""
const key = "wmr_play_" + button.id;
if (window[key]) { clearInterval(window[key]); window[key] = null; button.label = "\u25b6 play"; return; }
if (slider.value >= slider.end) slider.value = 0;
button.label = "\u275a\u275a pause";
window[key] = setInterval(function () {
  const v = Math.min(slider.value + slider.end / 200, slider.end);
  slider.value = v;
  if (v >= slider.end) { clearInterval(window[key]); window[key] = null; button.label = "\u25b6 play"; }
}, 50);
"""


def _rings(ob, n_circle: int = 64) -> list:
    """The outline and holes of an obstacle at t = 0 as closed rings, each (n, 2) (a disc as a polygon)."""
    if ob.kind == "circle":
        a = np.linspace(0.0, 2 * np.pi, n_circle, endpoint=False)
        return [ob.at(0.0) + ob.radius * np.column_stack([np.cos(a), np.sin(a)])]
    return [np.asarray(ob.vertices, float), *[np.asarray(h, float) for h in getattr(ob, "holes", ())]]


def _moving_data(ob) -> dict:
    """What the page needs to move an obstacle: its rings at t = 0 and its velocity, or its track's
    displacements at the track's sample times (``at_time`` interpolates them as ``ObstacleTrack``)."""
    out = {"rx": [r[:, 0].tolist() for r in _rings(ob)], "ry": [r[:, 1].tolist() for r in _rings(ob)],
           "v": [float(v) for v in ob.velocity]}
    if ob.track is not None:
        d = ob.track.displacement(ob.track.t)
        out["track"] = {"t": ob.track.t.tolist(), "dx": d[:, 0].tolist(), "dy": d[:, 1].tolist()}
        if ob.turning:  # the turn since t = 0 at the samples, about the track's point at t = 0
            out["track"]["th"] = ob.track.rotation(ob.track.t).tolist()
            out["pivot"] = [float(v) for v in ob.track.origin]
    return out


def _polygons(obstacles) -> dict:
    return {"xs": [[[r[:, 0].tolist() for r in _rings(o)]] for o in obstacles],
            "ys": [[[r[:, 1].tolist() for r in _rings(o)]] for o in obstacles],
            "name": [o.name for o in obstacles]}


def _map_figure(view: RunView):
    scene = view.scene
    x0, x1, y0, y1 = scene.workspace
    pad = scene.robot.radius
    dx, dy = x1 - x0 + 2 * pad, y1 - y0 + 2 * pad
    w, h = (MAP_PX, max(120, int(round(MAP_PX * dy / dx)))) if dx >= dy else (max(120, int(round(MAP_PX * dx / dy))), MAP_PX)
    # equal scales: the ranges are widened to the frame's aspect after rounding it to whole pixels
    sx = max(dx / w, dy / h)
    cx, cy = 0.5 * (x0 + x1), 0.5 * (y0 + y1)
    p = figure(frame_width=w, frame_height=h, x_range=Range1d(cx - 0.5 * sx * w, cx + 0.5 * sx * w),
               y_range=Range1d(cy - 0.5 * sx * h, cy + 0.5 * sx * h), tools="pan,wheel_zoom,reset,save",
               x_axis_label="x (m)", y_axis_label="y (m)", title="map (to scale)", name="map")
    items = []
    ws = p.line([x0, x1, x1, x0, x0], [y0, y0, y1, y1, y0], line_dash="dashed", color="#888888")
    items.append(LegendItem(label="workspace", renderers=[ws]))
    fixed = [o for o in scene.obstacles if not o.moving]
    moving = [o for o in scene.obstacles if o.moving]
    hover_r = []
    if fixed:
        r = p.multi_polygons("xs", "ys", source=ColumnDataSource(_polygons(fixed)), fill_color="#595959",
                             fill_alpha=0.85, line_color="black", line_width=0.5)
        items.append(LegendItem(label="obstacle (fixed)", renderers=[r]))
        hover_r.append(r)
    moving_src = ColumnDataSource(_polygons(moving), name="moving")
    if moving:
        r = p.multi_polygons("xs", "ys", source=moving_src, fill_color="#2ca02c", fill_alpha=0.6,
                             line_color="black", line_width=0.5)
        items.append(LegendItem(label="obstacle (moving, at t)", renderers=[r]))
        hover_r.append(r)
    if hover_r:
        p.add_tools(HoverTool(renderers=hover_r, tooltips=[("obstacle", "@name")]))
    path = ColumnDataSource({"x": [], "y": []}, name="path")
    r = p.line("x", "y", source=path, line_width=2.5, color="#1f77b4")
    items.append(LegendItem(label="selected path", renderers=[r]))
    start = p.scatter([scene.start[0]], [scene.start[1]], marker="circle", size=10, color="#2ca02c")
    items.append(LegendItem(label="start", renderers=[start]))
    for which, point in (("start", scene.start), ("goal", scene.goal)):
        heading = getattr(scene, f"{which}_heading")
        if heading is not None and which == "start":
            L = 2 * scene.robot.radius
            p.add_layout(Arrow(end=VeeHead(size=10), x_start=point[0], y_start=point[1],
                               x_end=point[0] + L * np.cos(heading), y_end=point[1] + L * np.sin(heading),
                               line_color="#2ca02c", line_width=2))
    moving_goal = bool(np.any(scene.goal_velocity))
    goal_src = ColumnDataSource({"x": [scene.goal[0]], "y": [scene.goal[1]]}, name="goal")
    g = p.scatter("x", "y", source=goal_src, marker="star", size=16, color="#d62728")
    items.append(LegendItem(label="goal (moving, at t)" if moving_goal else "goal", renderers=[g]))
    if scene.goal_heading is not None:
        L = 2 * scene.robot.radius
        goal_src.data.update(hx=[scene.goal[0] + L * np.cos(scene.goal_heading)],
                             hy=[scene.goal[1] + L * np.sin(scene.goal_heading)])
        gh = p.segment("x", "y", "hx", "hy", source=goal_src, color="#d62728", line_width=2)
        items.append(LegendItem(label="goal heading", renderers=[gh]))
    if scene.start_heading is not None:
        items.append(LegendItem(label="start heading (arrow)", renderers=[start]))
    robot = ColumnDataSource({"x": [scene.start[0]], "y": [scene.start[1]], "hx": [scene.start[0]],
                              "hy": [scene.start[1]]}, name="robot")
    fp = getattr(scene.robot, "footprint", None)
    robot_fp = ColumnDataSource({"x": [], "y": []}, name="robot_footprint")
    if fp is None:
        rc = p.circle("x", "y", radius=scene.robot.radius, source=robot, fill_color="#1f77b4", fill_alpha=0.3,
                      line_color="#1f77b4", line_width=1.5)
        shape = f"footprint r = {scene.robot.radius:g} m"
    else:  # the oriented polygon, placed by the page's at_time
        rc = p.patch("x", "y", source=robot_fp, fill_color="#1f77b4", fill_alpha=0.3, line_color="#1f77b4",
                     line_width=1.5)
        shape = "oriented footprint"
    rh = p.segment("x", "y", "hx", "hy", source=robot, color="black", line_width=2)
    items.append(LegendItem(label=f"robot at t ({shape}, heading)", renderers=[rc, rh]))
    p.add_layout(Legend(items=items, location="top_left", label_text_font_size="8pt"), "right")
    return p, {"path": path, "robot": robot, "robot_fp": robot_fp, "moving_src": moving_src, "goal_src": goal_src,
               "moving": [_moving_data(o) for o in moving],
               "goal": {"x": float(scene.goal[0]), "y": float(scene.goal[1]),
                        "v": [float(v) for v in scene.goal_velocity],
                        "heading": None if scene.goal_heading is None else float(scene.goal_heading)}}


def _front_figure(view: RunView):
    p = figure(width=470, height=380, title=f"{view.title}: fronts (click a member)", name="front",
               x_axis_label="travel time T (s)", y_axis_label="effort (s): integral of (tau/tau_max)^2",
               tools="tap,pan,wheel_zoom,box_zoom,reset,save")
    sources, items = [], []
    labels = {"final": "final front" if view.refine_mode == "none" else f"refined front ({view.refine_mode})",
              "search": "search front", "infeasible": "least-violating (INFEASIBLE)"}
    renderers = []
    for kind in ("final", "search", "infeasible"):
        ks = [k for k, m in enumerate(view.members) if m.kind == kind]
        if not ks:
            continue
        src = ColumnDataSource({"T": [view.members[k].T for k in ks], "effort": [view.members[k].effort for k in ks],
                                "member": ks, "label": [f"{labels[kind]} #{view.members[k].row}" for k in ks]},
                               name=f"front_{kind}")
        color, marker = _KIND_STYLE[kind]
        r = p.scatter("T", "effort", source=src, marker=marker, size=8, color=color, alpha=0.85,
                      selection_color="#ff7f0e", nonselection_alpha=0.5, selection_line_color="black")
        if kind in ("final", "search"):
            o = np.argsort(src.data["T"])
            p.line(list(np.asarray(src.data["T"])[o]), list(np.asarray(src.data["effort"])[o]), color=color,
                   line_width=0.8, alpha=0.6)
        items.append(LegendItem(label=f"{labels[kind]} ({len(ks)})", renderers=[r]))
        sources.append(src)
        renderers.append(r)
    b = view.members[view.best]
    star = p.scatter([b.T], [b.effort], marker="star", size=18, color="#ff7f0e", line_color="black")
    items.append(LegendItem(label="compromise" if view.feasible else "exported (least-violating)", renderers=[star]))
    p.add_tools(HoverTool(renderers=renderers, tooltips=[("", "@label"), ("T", "@T{0.000} s"),
                                                         ("effort", "@effort{%0.4g} s")],
                          formatters={"@effort": "printf"}))
    p.select_one(TapTool).renderers = renderers
    p.add_layout(Legend(items=items, label_text_font_size="8pt"), "below")
    for src in sources:  # the compromise selected when the page opens
        if view.best in src.data["member"]:
            src.selected.indices = [src.data["member"].index(view.best)]
    return p, sources


def _profile_figures(view: RunView, x_range):
    robot, limits = view.scene.robot, view.scene.limits
    profile = ColumnDataSource({k: [] for k in ("t", "v", "acc", "tau_r", "tau_l", "w_r", "w_l")}, name="profile")
    specs = [("speed", "speed v (m/s)", [("v", "v", "#1f77b4")], limits.v_max, False),
             ("acceleration", "acceleration |p''| (m/s²)", [("acc", "|p''|", "#1f77b4")], limits.a_max, False),
             ("torque", "wheel torque (N·m)", [("tau_r", "right", "#1f77b4"), ("tau_l", "left", "#ff7f0e")],
              robot.tau_max, True),
             ("wheel speed", "wheel speed (rad/s)", [("w_r", "right", "#1f77b4"), ("w_l", "left", "#ff7f0e")],
              limits.v_max / robot.wheel_radius, True)]
    plots, labels, spans = [], [], []
    for name, ylabel, lines, lim, symmetric in specs:
        p = figure(width=470, height=210, x_range=x_range, y_range=Range1d(0, 1), x_axis_label="t (s)",
                   y_axis_label=ylabel, tools="pan,wheel_zoom,reset,save", name=f"profile_{name}",
                   title=name + (" (dashed: ±v_max / r, driving straight at v_max)"
                                 if name == "wheel speed" else " (dashed: the limit)"))
        items = [LegendItem(label=label, renderers=[p.line("t", col, source=profile, color=color, line_width=1.5)])
                 for col, label, color in lines]
        for sign in ((1, -1) if symmetric else (1,)):
            p.add_layout(Span(location=sign * lim, dimension="width", line_color="red", line_dash="dashed"))
        span = Span(location=0, dimension="height", line_color="black", line_alpha=0.5)
        p.add_layout(span)
        spans.append(span)
        label = Label(x=5, y=5, x_units="screen", y_units="screen", text="", text_font_size="8pt",
                      text_color="red")
        p.add_layout(label)
        p.title.text_font_size = "9pt"
        if len(items) > 1:
            p.add_layout(Legend(items=items, label_text_font_size="8pt", orientation="vertical"), "right")
        plots.append(p)
        labels.append(label)
    w_ref = limits.v_max / robot.wheel_radius
    return plots, labels, spans, profile, {"v_max": limits.v_max, "a_max": limits.a_max, "tau_max": robot.tau_max,
                                           "w_ref": w_ref}


def view_figure(run):
    """The viewer of a finished run as a Bokeh layout: in a notebook, ``bokeh.io.output_notebook()``
    then ``bokeh.io.show(view_figure("out/app1-nsga2"))``; ``write_view`` writes it to a page.

    Parameters
    ----------
    run : str, Path or RunView
        A folder written by ``wmr-plan run`` (``load_view`` reads it), or what ``load_view`` returned.
    """
    view = run if isinstance(run, RunView) else load_view(run)
    members = view.members
    n = [len(m.data["t"]) for m in members]
    offsets = np.concatenate([[0], np.cumsum(n)]).astype(int).tolist()
    store = ColumnDataSource({k: np.concatenate([m.data[k] for m in members]).astype(np.float32) for k in COLUMNS},
                             name="store")
    front, fronts = _front_figure(view)
    mp, m = _map_figure(view)
    x_range = Range1d(0.0, members[view.best].T)
    plots, labels, spans, profile, limits = _profile_figures(view, x_range)
    selected = Div(text="", name="selected", width=960)
    clock = Div(text="", name="clock", width=600)
    best = members[view.best]
    slider = Slider(start=0.0, end=best.T, value=0.0, step=best.T / 1000, title="t (s)", width=700, name="time")
    button = Button(label="\u25b6 play", width=90, name="play")
    state = ColumnDataSource({"member": [view.best], "t": [0.0]}, name="state")
    info = [{"label": f"{_kind_label(view, mb)} #{mb.row}", "T": mb.T,
             "effort": mb.effort if np.isfinite(mb.effort) else float("nan")} for mb in members]
    args = dict(store=store, offsets=offsets, cols=list(COLUMNS), members=info, best=view.best,
                state=state, path=m["path"], profile=profile, robot=m["robot"], moving_src=m["moving_src"],
                moving=m["moving"], goal=m["goal"], goal_src=m["goal_src"], spans=spans, clock=clock,
                selected=selected, slider=slider, plots=plots, labels=labels, limits=limits,
                limit_shown=LIMIT_SHOWN, radius=float(view.scene.robot.radius), fronts=fronts,
                robot_fp=m["robot_fp"], footprint=[list(map(float, v)) for v in (view.scene.robot.footprint or ())],
                feasible=view.feasible)
    for src in fronts:
        src.selected.js_on_change("indices", CustomJS(args={**args, "source": src}, code=_ON_TAP))
    slider.js_on_change("value", CustomJS(args=args, code=_ON_TIME))
    button.js_on_event("button_click", CustomJS(args={"button": button, "slider": slider}, code=_ON_PLAY))
    # the compromise shown when the page opens, as the page's select() would show it
    _initial(view, best, m, profile, plots, labels, selected, clock, limits)
    status = "" if view.feasible else " <b style='color:#d62728'>INFEASIBLE run: its least-violating solution</b>"
    head = Div(text=f"<h3 style='margin:4px 0'>{view.title}</h3>{len(members)} trajectories: click one in the "
                    f"front; the slider and play move the robot, the moving obstacles and the goal.{status}",
               width=960)
    grid = gridplot([plots[:2], plots[2:]], toolbar_location="right", merge_tools=True)
    return column(head, row(front, mp), selected, row(button, slider), clock, grid, name="wmr_view")


def _kind_label(view, member) -> str:
    return {"final": "final front" if view.refine_mode == "none" else "refined front",
            "search": "search front", "infeasible": "least-violating (INFEASIBLE)"}[member.kind]


def _initial(view, best, m, profile, plots, labels, selected, clock, limits) -> None:
    """The page as it opens: the compromise selected at t = 0 (what ``select`` and ``at_time`` of the
    page's code compute for it, done here so the page is complete before any interaction)."""
    d = best.data
    m["path"].data = {"x": d["x"].tolist(), "y": d["y"].tolist()}
    profile.data = {k: d[k].tolist() for k in profile.data}
    r = view.scene.robot.radius
    m["robot"].data = {"x": [float(d["x"][0])], "y": [float(d["y"][0])], "hx": [float(d["x"][0] + r * np.cos(d["theta"][0]))],
                       "hy": [float(d["y"][0] + r * np.sin(d["theta"][0]))]}
    if view.scene.robot.footprint is not None:
        from wmr_pymoo.model.footprint import place
        W = place(view.scene.robot.footprint, np.array([d["x"][0], d["y"][0]], float), np.asarray(d["theta"][0], float))
        m["robot_fp"].data = {"x": W[:, 0].tolist(), "y": W[:, 1].tolist()}
    specs = [(plots[0], labels[0], [d["v"]], limits["v_max"], False, "m/s", "speed"),
             (plots[1], labels[1], [d["acc"]], limits["a_max"], False, "m/s²", "acceleration"),
             (plots[2], labels[2], [d["tau_r"], d["tau_l"]], limits["tau_max"], True, "N·m", "torque"),
             (plots[3], labels[3], [d["w_r"], d["w_l"]], limits["w_ref"], True, "rad/s", "v_max/r")]
    peaks = [_yrange(*s) for s in specs]
    selected.text = (f"<b>{_kind_label(view, best)} #{best.row}</b>: <span id='wmr-T'>T = {best.T:.3f} s</span>, "
                     f"effort = {best.effort:.4g} s{' (the compromise)' if view.feasible else ''}<br>peaks: speed {peaks[0]:.3g} m/s "
                     f"(limit {limits['v_max']:.3g} m/s), acceleration {peaks[1]:.3g} m/s² (limit {limits['a_max']:.3g} "
                     f"m/s²), torque {peaks[2]:.3g} N·m (limit {limits['tau_max']:.3g} N·m), wheel speed "
                     f"{peaks[3]:.3g} rad/s")
    clock.text = (f"t = 0.00 s: x = {d['x'][0]:.3f} m, y = {d['y'][0]:.3f} m, heading "
                  f"{np.degrees(d['theta'][0]):.1f}°")


def _yrange(plot, label, arrays, lim, symmetric, unit, name) -> float:
    """The y axis of a profile: the data, and the limit when the data reach ``LIMIT_SHOWN`` of it
    (else the label says where the limit is); returns the peak |value| (the page's ``yrange``)."""
    values = np.concatenate([np.asarray(a, float) for a in arrays])
    lo, hi = float(values.min()), float(values.max())
    peak = max(abs(lo), abs(hi))
    label.text = ""
    if peak >= LIMIT_SHOWN * lim:
        hi = max(hi, lim)
        lo = min(lo, -lim) if symmetric else lo
    else:
        label.text = (f"{name} limit {'±' if symmetric else ''}{lim:.3g} {unit} off scale: peak "
                      f"{100 * peak / lim:.1f} % of it")
    lo = lo if symmetric else min(lo, 0.0)
    pad = 0.08 * max(hi - lo, 1e-12)
    plot.y_range.start, plot.y_range.end = lo - pad, hi + pad
    return peak


def write_view(run, output=None) -> Path:
    """Write the viewer of a finished run to one self-contained HTML file (default ``RUN/view.html``),
    atomically; BokehJS is embedded once, inline, so the page opens with no server and no network."""
    out = Path(run) if not isinstance(run, RunView) else None
    if out is not None and not out.is_dir():
        raise ValueError(f"{out}: not a folder (expected one written by 'wmr-plan run')")
    if output is None:
        if out is None:
            raise ValueError("output: give a file name when viewing a RunView")
        output = out / "view.html"
    output = check_output_file(output, "--output")
    if output.suffix.lower() not in (".html", ".htm"):
        raise ValueError(f"--output: expected an .html file name, got {str(output)!r}")
    view = run if isinstance(run, RunView) else load_view(run)
    html = file_html(view_figure(view), resources=INLINE, title=f"{view.title}: wmr_pymoo viewer")
    return atomic_write_text(output, html)
