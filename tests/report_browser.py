#!/usr/bin/python3
"""report_browser.py -- load mmd's report.html files in headless Chromium
(Debian's chromium, chromium-driver, python3-selenium; python3-pil for the
screenshots) and check them as a user would see them.

usage: report_browser.py [--shots DIR] KIND=FOLDER[,FIRST]...
  KIND: diagram, compare, maneuver or study; FIRST: a comparison's first
  diagram's folder.

For every report: it draws (body[data-ready]) with no SEVERE console message
and loads nothing besides itself; its screenshot is not blank.  Then, by
kind, with the expected values read here from the folder's own CSV files
(never from the report):
  diagram, compare: hovering over a converged point of mmd.csv shows that
    point's delta, beta, AY, CN and status; as many points can be hovered
    as mmd.csv has converged ones (a failed point is not drawn); a
    diagram's beta-lines switch off and on, zoom (button, wheel) and reset
    view change the plotted range;
  maneuver: the time slider at a sample shows that row of trajectory.csv;
  study: a click on a column header sorts the cases by it.
--shots DIR keeps each screenshot as DIR/report-KIND.png.
Exit status 0 when every check passed; each failure is one line on stderr.
"""
import csv
import math
import os
import sys
import tempfile

from PIL import Image, ImageChops
from selenium import webdriver
from selenium.webdriver.chrome.options import Options
from selenium.webdriver.chrome.service import Service
from selenium.webdriver.common.action_chains import ActionChains
from selenium.webdriver.common.actions.wheel_input import ScrollOrigin
from selenium.webdriver.common.by import By
from selenium.webdriver.support.ui import WebDriverWait

failures = []


def fail(kind, what):
    failures.append("%s: %s" % (kind, what))


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def num(s):
    try:
        v = float(s)
    except (TypeError, ValueError):
        return None
    return v if math.isfinite(v) else None


def close(shown, want, digits=4):
    """shown (4 significant digits) is want rounded."""
    if shown is None or want is None:
        return False
    return abs(shown - want) <= 0.6 * 10 ** (-digits + 1) * max(abs(want), 1e-300) + 1e-12


def pick_point(rows):
    """A converged point away from the kite's crowded corners: the middle
    delta-line, the beta a quarter of the way into the grid."""
    deltas = sorted({float(r["delta_deg"]) for r in rows})
    betas = sorted({float(r["beta_deg"]) for r in rows})
    d = deltas[len(deltas) // 2]
    for b in betas[len(betas) // 4:] + betas[: len(betas) // 4]:
        for r in rows:
            if float(r["delta_deg"]) == d and float(r["beta_deg"]) == b and num(r["ay_g"]) is not None:
                return r
    return None


def hover_check(drv, kind, folder, plot_index=0, name=None):
    rows = read_csv(os.path.join(folder, "mmd.csv"))
    converged = [r for r in rows if num(r["ay_g"]) is not None and num(r["cn"]) is not None]
    n = drv.execute_script("return mmdReport.plots[%d].hoverCount;" % plot_index)
    if name is None and n != len(converged):
        fail(kind, "%s hover points, mmd.csv has %d converged" % (n, len(converged)))
    r = pick_point(rows)
    if r is None:
        fail(kind, "no converged point to hover in %s" % folder)
        return
    ay, cn = float(r["ay_g"]), float(r["cn"])
    svg = drv.execute_script(
        "var s = mmdReport.plots[%d].svg; s.scrollIntoView({block: 'center'}); return s;" % plot_index)
    pos = drv.execute_script(
        "var p = mmdReport.plots[%d].toClient(%r, %r), b = arguments[0].getBoundingClientRect();"
        "return [p.x - (b.left + b.width / 2), p.y - (b.top + b.height / 2)];" % (plot_index, ay, cn), svg)
    ActionChains(drv).move_to_element_with_offset(svg, int(round(pos[0])), int(round(pos[1]))).perform()
    tip = svg.find_element(By.XPATH, "../div[contains(@class, 'tip')]")
    if not tip.is_displayed():
        fail(kind, "no tooltip over the point (delta %s, beta %s)" % (r["delta_deg"], r["beta_deg"]))
        return
    got = {}
    for key in ("delta", "beta", "ay", "cn", "status"):
        els = tip.find_elements(By.CSS_SELECTOR, "[data-v=%s]" % key)
        got[key] = els[0].text if els else None
    want = {"delta": float(r["delta_deg"]), "beta": float(r["beta_deg"]), "ay": ay, "cn": cn}
    for key, v in want.items():
        if not close(num(got[key]), v):
            fail(kind, "tooltip %s = %s, mmd.csv says %r (delta %s, beta %s)"
                 % (key, got[key], v, r["delta_deg"], r["beta_deg"]))
    if got["status"] != r["status"]:
        fail(kind, "tooltip status %r, mmd.csv says %r" % (got["status"], r["status"]))
    if name and name not in tip.text:
        fail(kind, "tooltip does not name the diagram %r: %r" % (name, tip.text))


def controls_check(drv, kind):
    """The beta-lines switch hides and shows them; the zoom button, the
    wheel and reset view change the plotted range."""
    svg = drv.execute_script("return mmdReport.plots[0].svg;")
    box = svg.find_element(By.XPATH, "..")
    cb = box.find_element(By.CSS_SELECTOR, "input[data-layer=beta]")
    drawn = lambda: len(svg.find_elements(By.CSS_SELECTOR, "g[data-layer=beta] path"))
    if drawn() == 0:
        fail(kind, "no beta-lines drawn")
    cb.click()
    if drawn() != 0:
        fail(kind, "beta-lines still drawn after their switch was turned off")
    cb.click()
    if drawn() == 0:
        fail(kind, "beta-lines not drawn again after their switch was turned on")
    span = lambda: drv.execute_script("var v = mmdReport.plots[0].view; return v.x1 - v.x0;")
    home = span()
    box.find_element(By.CSS_SELECTOR, "button.zoom").click()
    if not abs(span() - home / 1.5) < 1e-9 * home:
        fail(kind, "zoom in: range %r, not %r" % (span(), home / 1.5))
    ActionChains(drv).scroll_from_origin(ScrollOrigin.from_element(svg), 0, -120).perform()
    if not span() < home / 1.5 * 0.99:
        fail(kind, "the wheel did not zoom in (range %r)" % span())
    box.find_element(By.CSS_SELECTOR, "button.reset").click()
    if abs(span() - home) > 1e-9 * home:
        fail(kind, "reset view: range %r, not %r" % (span(), home))


def maneuver_check(drv, folder):
    rows = read_csv(os.path.join(folder, "trajectory.csv"))
    k = len(rows) // 2
    slider = drv.find_element(By.ID, "time")
    drv.execute_script("arguments[0].value = %d; arguments[0].dispatchEvent(new Event('input'));" % k, slider)
    for c in ("ay_g", "cn", "beta_deg", "delta_deg", "x_m"):
        el = drv.find_elements(By.CSS_SELECTOR, ".readout [data-col=%s]" % c)
        shown = num(el[0].text) if el else None
        want = num(rows[k][c])
        if not close(shown, want, 5) and not (want == 0 and shown == 0):
            fail("maneuver", "at sample %d %s shows %r, trajectory.csv says %r" % (k, c, shown, rows[k][c]))


def study_check(drv, folder):
    rows = read_csv(os.path.join(folder, "study.csv"))
    col = "max_ay_g"
    heads = drv.find_elements(By.CSS_SELECTOR, "table.sortable th")
    th = [h for h in heads if h.text.strip() == col]
    if not th:
        fail("study", "no sortable column %s" % col)
        return
    th[0].click()
    lo = min(rows, key=lambda r: float(r[col]))["id"]
    first = drv.execute_script("return arguments[0].closest('table').tBodies[0].rows[0].cells[0].textContent;", th[0])
    if first != lo:
        fail("study", "sorted by %s, first row %s, study.csv's smallest is %s" % (col, first, lo))
    th[0].click()
    hi = max(rows, key=lambda r: float(r[col]))["id"]
    first = drv.execute_script("return arguments[0].closest('table').tBodies[0].rows[0].cells[0].textContent;", th[0])
    if first != hi:
        fail("study", "sorted down by %s, first row %s, study.csv's largest is %s" % (col, first, hi))


def not_blank(kind, png):
    img = Image.open(png).convert("RGB")
    total = img.width * img.height
    ink = sum(img.convert("L").histogram()[:235])
    # the delta-lines' (or a study series') blue of picture/style.h: the
    # pixels whose every channel is within 40 of it
    r, g, b = ImageChops.difference(img, Image.new("RGB", img.size, (0, 114, 178))).split()
    blue = sum(ImageChops.lighter(ImageChops.lighter(r, g), b).histogram()[:40])
    if ink < 0.02 * total:
        fail(kind, "screenshot nearly blank: %d of %d pixels not white" % (ink, total))
    if blue < 300:
        fail(kind, "screenshot has no drawn lines (%d pixels of the delta-line blue)" % blue)


def main(argv):
    shots = None
    if len(argv) > 1 and argv[0] == "--shots":
        shots, argv = argv[1], argv[2:]
    jobs = [a.split("=", 1) for a in argv]
    opts = Options()
    for a in ("--headless=new", "--no-sandbox", "--disable-gpu", "--window-size=1400,1000",
              "--hide-scrollbars", "--disable-dev-shm-usage"):
        opts.add_argument(a)
    opts.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    drv = webdriver.Chrome(service=Service("/usr/bin/chromedriver"), options=opts)
    tmpdir = tempfile.TemporaryDirectory(prefix="mmd-report-")
    tmp = tmpdir.name
    try:
        for kind, spec in jobs:
            folder, _, first = spec.partition(",")
            folder = os.path.abspath(folder)
            if shots:
                drv.set_window_size(1400, 1000)
            drv.get("file://" + os.path.join(folder, "report.html"))
            drew = True
            try:
                WebDriverWait(drv, 10, poll_frequency=0.05).until(
                    lambda d: d.execute_script("return document.body.getAttribute('data-ready')") == "1")
            except Exception:
                fail(kind, "the page did not draw")
                drew = False
            for e in drv.get_log("browser"):
                if e.get("level") == "SEVERE":
                    fail(kind, "console: %s" % e.get("message"))
            if not drew:
                continue
            loaded = drv.execute_script("return performance.getEntriesByType('resource').map(e => e.name);")
            if loaded:
                fail(kind, "loaded more than itself: %s" % loaded)
            if drv.execute_script("return mmdReport.kind;") != kind:
                fail(kind, "the report is not of kind %s" % kind)
            if kind == "diagram":
                controls_check(drv, kind)
            if kind in ("diagram", "maneuver"):
                hover_check(drv, kind, folder if kind == "diagram" else os.path.join(folder, "mmd"))
            elif kind == "compare":
                # the first diagram's folder: its name is its last component
                hover_check(drv, kind, first, 0, os.path.basename(first.rstrip("/")))
            if kind == "maneuver":
                maneuver_check(drv, folder)
            if kind == "study":
                study_check(drv, folder)
            drv.execute_script("window.scrollTo(0, 0);"
                               "document.querySelectorAll('.table-wrap').forEach(e => e.scrollLeft = 0);")
            if shots:
                # the whole page (up to 2400 px) for the docs
                h = drv.execute_script("return document.documentElement.scrollHeight;")
                drv.set_window_size(1400, max(1000, min(h, 2400)))
            png = os.path.join(shots if shots else tmp, "report-%s.png" % kind)
            drv.save_screenshot(png)
            not_blank(kind, png)
            for e in drv.get_log("browser"):
                if e.get("level") == "SEVERE":
                    fail(kind, "console after the checks: %s" % e.get("message"))
    finally:
        drv.quit()
        tmpdir.cleanup()
    for f in failures:
        print("report_browser: " + f, file=sys.stderr)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
