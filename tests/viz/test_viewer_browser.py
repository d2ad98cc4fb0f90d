"""The viewer in a real browser: headless Chromium (Debian's ``chromium``, driven by Playwright) opens
the page with the network cut, clicks a front member, moves the time slider, and the page must show
that member's T and draw the robot where the plan's CSV puts it at the slider's time."""
import csv
import importlib.util
import os
import re
import time
from pathlib import Path
import shutil

import numpy as np
import pytest

# .ci/run installs chromium while the suite runs and names here the file it writes when it is done
INSTALL_DONE = os.environ.get("WMR_PYMOO_CHROMIUM_INSTALL")
pytestmark = [
    pytest.mark.slow,  # a planning run (moving_run) and a browser
    pytest.mark.skipif(importlib.util.find_spec("playwright") is None,
                       reason="Playwright is not installed (the test extra)"),
]


def find_chromium(done_file=INSTALL_DONE, timeout: float = 600.0) -> str | None:
    """The path of Debian's chromium, or None; while ``done_file`` (an install under way) is named and
    absent, it waits for it (up to ``timeout`` s)."""
    t0 = time.monotonic()
    while done_file and not Path(done_file).exists() and time.monotonic() - t0 < timeout:
        time.sleep(1.0)
    return next((p for p in (shutil.which("chromium"), "/usr/bin/chromium") if p and Path(p).is_file()), None)


FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync"]


@pytest.fixture(scope="session")
def chromium():
    """The browser's path; the test is skipped, before the shared planned run (a session fixture
    requested after this one), when there is none."""
    path = find_chromium()
    if path is None:
        pytest.skip("no browser: install Debian's chromium package to run the viewer's browser test")
    return path


@pytest.fixture(scope="module")
def browser_page(chromium, tmp_path_factory):
    """A Playwright page of headless Chromium with a fresh profile; every request but file:// is
    refused and recorded (the page must need none)."""
    from playwright import sync_api
    profile = tmp_path_factory.mktemp("chromium-profile")
    with sync_api.sync_playwright() as p:
        context = p.chromium.launch_persistent_context(str(profile), executable_path=chromium, headless=True,
                                                       args=FLAGS, viewport={"width": 1300, "height": 1500})
        refused = []

        def route(r):
            if r.request.url.startswith("file://"):
                r.continue_()
            else:
                refused.append(r.request.url)
                r.abort()

        context.route("**/*", route)
        page = context.new_page()
        errors = []
        page.on("pageerror", lambda e: errors.append(str(e)))
        yield page, refused, errors
        context.close()


# The page's models and views, found by name (BokehJS's document and view index).
_VIEW_OF = """(name) => {
  const model = Bokeh.documents[0].get_model_by_name(name);
  let found = null;
  const walk = (v) => { if (v.model === model) found = v; for (const c of (v.child_views || [])) walk(c); };
  for (const root of Object.values(Bokeh.index)) walk(root);
  return found;
}"""

_SCREEN_OF = f"""([name, x, y]) => {{
  const view = ({_VIEW_OF})(name), box = view.el.getBoundingClientRect();
  return [box.left + view.frame.x_scale.compute(x), box.top + view.frame.y_scale.compute(y)];
}}"""


def _table(path):
    rows = list(csv.reader(open(path)))
    return rows[0], np.array(rows[1:], dtype=float)


def test_click_a_member_and_move_the_slider(chromium, moving_run, browser_page, tmp_path):
    from wmr_pymoo.viz.view_data import VIEW_SAMPLES
    from wmr_pymoo.viz.viewer import write_view

    out, result = moving_run
    page, refused, errors = browser_page
    html = write_view(out, tmp_path / "view.html")
    page.goto(html.resolve().as_uri())
    page.wait_for_function("() => window.Bokeh && Bokeh.documents.length && Object.keys(Bokeh.index).length "
                           "&& Bokeh.documents[0].get_model_by_name('front') !== null")
    page.wait_for_timeout(300)  # the first layout

    _, front = _table(out / "front.csv")
    best = result.best
    # the member other than the compromise farthest on the screen from every other member of the
    # final front (the search's front lies under it here), so that the click can hit only it
    screen = np.array([page.evaluate(_SCREEN_OF, ["front", T, effort]) for T, effort in front[:, :2]])
    gaps = np.array([np.delete(np.linalg.norm(screen - p, axis=1), j).min() for j, p in enumerate(screen)])
    k = max((j for j in range(len(front)) if j != best), key=lambda j: gaps[j])
    assert gaps[k] > 8  # px: two markers' radii (size 8)
    assert np.min(np.abs(np.delete(front[:, 0], k) - front[k, 0])) > 1e-3  # its T alone at 3 decimals
    x, y = screen[k]
    page.mouse.move(x, y)  # hover first: the tooltip gives its T
    page.wait_for_timeout(200)
    assert page.get_by_text(f"{front[k, 0]:.3f} s", exact=True).count() >= 1
    page.mouse.click(x, y)
    page.wait_for_timeout(200)
    shown = page.locator("#wmr-T").inner_text()
    assert shown == f"T = {front[k, 0]:.3f} s"  # the selected member's T, as front.csv has it
    # of the final front, which wins over the search member under it
    assert page.get_by_text(re.compile(rf"^refined front #{k}: T = ")).count() == 1

    # the slider: a click on its track at 60 % of its width
    track = page.locator(".noUi-base").first.bounding_box()
    page.mouse.click(track["x"] + 0.6 * track["width"], track["y"] + 0.5 * track["height"])
    page.wait_for_timeout(200)
    t = page.evaluate("() => Bokeh.documents[0].get_model_by_name('time').value")
    T = front[k, 0]
    assert page.evaluate("() => Bokeh.documents[0].get_model_by_name('time').end") == pytest.approx(T, rel=1e-6)
    assert 0.5 * T < t < 0.7 * T  # where the click put it (the handle's width aside)

    header, samples = _table(out / "front_samples" / f"{k}.csv")
    ix, iy = header.index("x"), header.index("y")
    expected = np.array([np.interp(t, samples[:, 0], samples[:, ix]), np.interp(t, samples[:, 0], samples[:, iy])])
    drawn = np.array(page.evaluate("() => { const d = Bokeh.documents[0].get_model_by_name('robot').data; "
                                   "return [d.x[0], d.y[0]]; }"))
    # both are linear interpolations of the same path, off it by at most a_max dt^2 / 8 each (dt: the
    # page's and the CSV's sample spacing), plus the page's float32 (2^-24 of the coordinate)
    a_max = result.problem.scene.limits.a_max
    tol = a_max * ((T / (VIEW_SAMPLES - 1)) ** 2 + (T / (len(samples) - 1)) ** 2) / 8 + 1e-6
    assert np.linalg.norm(drawn - expected) <= tol
    clock = page.get_by_text(re.compile(r"^t = [0-9.]+ s: ")).inner_text()
    assert f"x = {expected[0]:.3f} m" in clock and f"y = {expected[1]:.3f} m" in clock

    # the moving obstacle and the moving goal at the same time, from the scene
    scene = result.problem.scene
    walker = scene.obstacles[1]
    xs = page.evaluate("() => Bokeh.documents[0].get_model_by_name('moving').data.xs[0][0][0]")
    ys = page.evaluate("() => Bokeh.documents[0].get_model_by_name('moving').data.ys[0][0][0]")
    centre = np.array([np.mean(xs), np.mean(ys)])  # the disc's 64 vertices, evenly spaced
    np.testing.assert_allclose(centre, walker.center + t * walker.velocity, atol=1e-9)
    goal = page.evaluate("() => { const d = Bokeh.documents[0].get_model_by_name('goal').data; return [d.x[0], d.y[0]]; }")
    np.testing.assert_allclose(goal, scene.goal + t * scene.goal_velocity, atol=1e-12)

    # and on the screen: the footprint's fill half a radius beside the path, white 1.5 radii away
    shot = tmp_path / "viewer.png"
    page.screenshot(path=str(shot), full_page=True)
    from PIL import Image
    image = np.asarray(Image.open(shot).convert("RGB"), dtype=float)
    theta = np.interp(t, samples[:, 0], samples[:, header.index("theta")])
    side = np.array([-np.sin(theta), np.cos(theta)])
    r = scene.robot.radius
    inside = page.evaluate(_SCREEN_OF, ["map", *(expected + 0.5 * r * side)])
    outside = page.evaluate(_SCREEN_OF, ["map", *(expected + 1.5 * r * side)])
    fill = 0.3 * np.array([31, 119, 180]) + 0.7 * 255  # the footprint: #1f77b4 at alpha 0.3 on white
    pixel = lambda p: image[int(round(p[1])), int(round(p[0]))]
    assert np.abs(pixel(inside) - fill).max() < 25, pixel(inside)
    assert np.abs(pixel(outside) - fill).max() > 25, pixel(outside)
    assert shot.stat().st_size > 0

    # play moves the time on from where the slider is (T / 200 every 50 ms), pause stops it
    value = "() => Bokeh.documents[0].get_model_by_name('time').value"
    page.get_by_role("button", name="play").click()
    page.wait_for_timeout(400)
    page.get_by_role("button", name="pause").click()
    stopped = page.evaluate(value)
    assert t < stopped <= T
    page.wait_for_timeout(200)
    assert page.evaluate(value) == stopped
    assert refused == [] and errors == []


def test_find_chromium_waits_for_the_install_under_way(tmp_path, monkeypatch):
    # .ci/run's install writes its file when it ends: until then the lookup waits, then looks
    done = tmp_path / "installed"
    monkeypatch.setattr(shutil, "which", lambda name: str(tmp_path / "chromium"))
    (tmp_path / "chromium").write_text("")
    sleeps = []

    def sleep(s):
        sleeps.append(s)
        if len(sleeps) == 3:
            done.write_text("")

    monkeypatch.setattr(time, "sleep", sleep)
    assert find_chromium(str(done)) == str(tmp_path / "chromium") and len(sleeps) == 3
    # no install under way (nothing named): no wait; a browser that is not there: None
    sleeps.clear()
    (tmp_path / "chromium").unlink()
    monkeypatch.setattr(shutil, "which", lambda name: None)
    assert find_chromium(None) in (None, "/usr/bin/chromium") and sleeps == []
