/*
 * report.js -- draws report.html from the JSON document mmd embedded in
 * it (<script id="mmd-data">, made by host/report/report.c from the
 * folder's own files).  Plain JavaScript and inline SVG, nothing loaded.
 * Every number shown is one of the document's: nothing is computed here
 * but where to draw it.
 */
(function () {
  "use strict";

  var D = JSON.parse(document.getElementById("mmd-data").textContent);
  var W = D.words;
  var SVGNS = "http://www.w3.org/2000/svg";
  var app = document.getElementById("app");
  /* For the browser tests (tests/report_browser.py) and the console:
   * each plot's data -> client pixel mapping. */
  var api = { plots: [], kind: D.kind };
  window.mmdReport = api;

  /* ---- helpers -------------------------------------------------------- */

  function el(tag, attrs, parent, text) {
    var e = document.createElement(tag);
    for (var k in attrs || {}) e.setAttribute(k, attrs[k]);
    if (text !== undefined && text !== null) e.textContent = text;
    if (parent) parent.appendChild(e);
    return e;
  }

  function sv(tag, attrs, parent, text) {
    var e = document.createElementNS(SVGNS, tag);
    for (var k in attrs || {}) e.setAttribute(k, attrs[k]);
    if (text !== undefined && text !== null) e.textContent = text;
    if (parent) parent.appendChild(e);
    return e;
  }

  function isNum(v) {
    return typeof v === "number" && isFinite(v);
  }

  /* A value for people: 4 significant digits, "—" where there is none
   * (a failed value is never shown as 0). */
  function fmt(v, p) {
    if (!isNum(v)) return v === null || v === undefined ? "—" : String(v);
    return String(Number(v.toPrecision(p || 4)));
  }

  function col(csv, name) {
    return csv && csv.data && csv.data[name] ? csv.data[name] : [];
  }

  function section(title, parent) {
    var s = el("section", {}, parent || app);
    el("h2", {}, s, title);
    return s;
  }

  function runLine(run) {
    if (!run) return "";
    var parts = [];
    if (run.model) parts.push("model " + run.model.name + " " + (run.model.version || ""));
    if (run.vehicle) parts.push("vehicle " + run.vehicle);
    if (isNum(run.speed_kph)) parts.push(fmt(run.speed_kph, 4) + " km/h");
    if (run.method) parts.push(run.method);
    return parts.join(" · ");
  }

  /* ---- a zoomable x-y plot in SVG ------------------------------------ */

  var ML = 78, MR = 18, MT = 16, MB = 56;

  function niceStep(span, n) {
    var raw = span / n, p = Math.pow(10, Math.floor(Math.log10(raw)));
    var m = raw / p;
    return (m < 1.5 ? 1 : m < 3 ? 2 : m < 7 ? 5 : 10) * p;
  }

  /* layers: [{id, label, colour (CSS), width, dash, lines: [[[x, y]...]],
   * marks: [{x, y, shape}], on}], hover: [{x, y, html}] (nearest shown).
   * Returns {redraw, setMarker(x, y), toClient(x, y), view}. */
  function makePlot(parent, cfg) {
    var PW = cfg.w || 900, PH = cfg.h || 620;
    var box = el("div", { "class": "plot" }, parent);
    var controls = el("div", { "class": "controls" }, box);
    var svg = sv("svg", { viewBox: "0 0 " + PW + " " + PH, "class": "chart",
                          role: "img", "aria-label": cfg.title || "plot" }, box);
    var tip = el("div", { "class": "tip", role: "status" }, box);
    var clipId = "clip" + api.plots.length;
    var defs = sv("defs", {}, svg);
    var cp = sv("clipPath", { id: clipId }, defs);
    sv("rect", { x: ML, y: MT, width: PW - ML - MR, height: PH - MT - MB }, cp);
    var gAxes = sv("g", {}, svg);
    var gData = sv("g", { "clip-path": "url(#" + clipId + ")" }, svg);
    var gMark = sv("g", { "clip-path": "url(#" + clipId + ")" }, svg);
    var layers = cfg.layers, marker = null;
    var home = bounds();
    var view = { x0: home.x0, x1: home.x1, y0: home.y0, y1: home.y1 };

    function bounds() {
      var x0 = Infinity, x1 = -Infinity, y0 = Infinity, y1 = -Infinity;
      function take(x, y) {
        if (!isNum(x) || !isNum(y)) return;
        x0 = Math.min(x0, x); x1 = Math.max(x1, x);
        y0 = Math.min(y0, y); y1 = Math.max(y1, y);
      }
      layers.forEach(function (L) {
        if (L.noBounds) return;
        (L.lines || []).forEach(function (ln) { ln.forEach(function (p) { take(p[0], p[1]); }); });
        (L.marks || []).forEach(function (m) { take(m.x, m.y); });
      });
      if (!isFinite(x0)) { x0 = -1; x1 = 1; y0 = -1; y1 = 1; }
      if (cfg.equal) {
        /* same scale on both axes (a path on a course) */
        var sx = (x1 - x0) / (PW - ML - MR), sy = (y1 - y0) / (PH - MT - MB);
        var s = Math.max(sx, sy), cx = (x0 + x1) / 2, cy = (y0 + y1) / 2;
        x0 = cx - s * (PW - ML - MR) / 2; x1 = cx + s * (PW - ML - MR) / 2;
        y0 = cy - s * (PH - MT - MB) / 2; y1 = cy + s * (PH - MT - MB) / 2;
      }
      var dx = (x1 - x0) || Math.abs(x0) || 1, dy = (y1 - y0) || Math.abs(y0) || 1;
      if (cfg.minSpan && dy < cfg.minSpan) {
        var c = (y0 + y1) / 2; y0 = c - cfg.minSpan / 2; y1 = c + cfg.minSpan / 2; dy = cfg.minSpan;
      }
      return { x0: x0 - 0.04 * dx, x1: x1 + 0.04 * dx, y0: y0 - 0.05 * dy, y1: y1 + 0.05 * dy };
    }

    function X(x) { return ML + (x - view.x0) / (view.x1 - view.x0) * (PW - ML - MR); }
    function Y(y) { return PH - MB - (y - view.y0) / (view.y1 - view.y0) * (PH - MT - MB); }

    function axes() {
      while (gAxes.firstChild) gAxes.removeChild(gAxes.firstChild);
      sv("rect", { x: ML, y: MT, width: PW - ML - MR, height: PH - MT - MB, "class": "frame" }, gAxes);
      var sx = niceStep(view.x1 - view.x0, 8), sy = niceStep(view.y1 - view.y0, 8);
      for (var x = Math.ceil(view.x0 / sx) * sx; x <= view.x1; x += sx) {
        var px = X(x);
        sv("line", { x1: px, x2: px, y1: MT, y2: PH - MB, "class": Math.abs(x) < sx / 1e6 ? "zero" : "grid" }, gAxes);
        sv("text", { x: px, y: PH - MB + 18, "class": "tick", "text-anchor": "middle" }, gAxes, fmt(Math.abs(x) < sx / 1e6 ? 0 : x, 6));
      }
      for (var y = Math.ceil(view.y0 / sy) * sy; y <= view.y1; y += sy) {
        var py = Y(y);
        sv("line", { x1: ML, x2: PW - MR, y1: py, y2: py, "class": Math.abs(y) < sy / 1e6 ? "zero" : "grid" }, gAxes);
        sv("text", { x: ML - 6, y: py + 4, "class": "tick", "text-anchor": "end" }, gAxes, fmt(Math.abs(y) < sy / 1e6 ? 0 : y, 6));
      }
      sv("text", { x: (ML + PW - MR) / 2, y: PH - 12, "class": "axis-title", "text-anchor": "middle" }, gAxes, cfg.xlabel);
      sv("text", { x: 18, y: (MT + PH - MB) / 2, "class": "axis-title", "text-anchor": "middle",
                   transform: "rotate(-90 18 " + (MT + PH - MB) / 2 + ")" }, gAxes, cfg.ylabel);
    }

    function shape(m, L, parent) {
      var x = X(m.x), y = Y(m.y), r = m.r || 4.5, s = m.shape || "circle";
      var st = "stroke:" + L.colour + ";fill:" + (m.fill || L.fill || L.colour);
      if (s === "triangle")
        sv("path", { d: "M" + x + " " + (y - r) + "L" + (x + r) + " " + (y + r * 0.8) + "L" + (x - r) + " " + (y + r * 0.8) + "Z", style: st }, parent);
      else if (s === "square")
        sv("rect", { x: x - r * 0.8, y: y - r * 0.8, width: 1.6 * r, height: 1.6 * r, style: st }, parent);
      else if (s === "ring")
        sv("circle", { cx: x, cy: y, r: r, style: "fill:none;stroke-width:2.5;stroke:" + L.colour }, parent);
      else
        sv("circle", { cx: x, cy: y, r: r, style: st }, parent);
    }

    function draw() {
      axes();
      while (gData.firstChild) gData.removeChild(gData.firstChild);
      layers.forEach(function (L) {
        if (L.on === false) return;
        var g = sv("g", { "data-layer": L.id }, gData);
        (L.lines || []).forEach(function (ln) {
          if (ln.length < 2) return;
          var d = "";
          ln.forEach(function (p, i) { d += (i ? "L" : "M") + X(p[0]).toFixed(1) + " " + Y(p[1]).toFixed(1); });
          sv("path", { d: d, style: "fill:none;stroke:" + L.colour + ";stroke-width:" + (L.width || 1.2) +
                       (L.opacity ? ";stroke-opacity:" + L.opacity : "") +
                       (L.dash ? ";stroke-dasharray:" + L.dash : "") }, g);
        });
        (L.marks || []).forEach(function (m) { shape(m, L, g); });
      });
      drawMarker();
    }

    function drawMarker() {
      while (gMark.firstChild) gMark.removeChild(gMark.firstChild);
      if (marker && isNum(marker.x) && isNum(marker.y)) {
        sv("circle", { cx: X(marker.x), cy: Y(marker.y), r: 7, "class": marker.time ? "now time" : "now" }, gMark);
      }
    }

    /* The legend: one switch per layer (β-lines, δ-lines, ...). */
    layers.forEach(function (L) {
      if (!L.label) return;
      var lab = el("label", { "class": "switch" }, controls);
      var cb = el("input", { type: "checkbox", "data-layer": L.id }, lab);
      cb.checked = L.on !== false;
      var sw = sv("svg", { width: 28, height: 12, "class": "swatch" }, lab);
      if (L.lines && L.lines.length)
        sv("line", { x1: 1, x2: 27, y1: 6, y2: 6, style: "stroke:" + L.colour + ";stroke-width:" + Math.max(2, L.width || 1.2) +
                     (L.dash ? ";stroke-dasharray:" + L.dash : "") }, sw);
      else if (L.marks && L.marks.length && L.marks[0].shape === "ring")
        sv("circle", { cx: 14, cy: 6, r: 4.5, style: "fill:none;stroke-width:2;stroke:" + L.colour }, sw);
      else
        sv("circle", { cx: 14, cy: 6, r: 4.5, style: "fill:" + (L.fill || L.colour) + ";stroke:" + L.colour }, sw);
      el("span", {}, lab, L.label);
      cb.addEventListener("change", function () { L.on = cb.checked; draw(); });
    });
    function zoom(f, cx, cy) {
      view.x0 = cx + (view.x0 - cx) * f; view.x1 = cx + (view.x1 - cx) * f;
      view.y0 = cy + (view.y0 - cy) * f; view.y1 = cy + (view.y1 - cy) * f;
      draw();
    }
    [["+", 1 / 1.5, "zoom in"], ["−", 1.5, "zoom out"]].forEach(function (z) {
      var b = el("button", { type: "button", "class": "zoom", title: z[2], "aria-label": z[2] }, controls, z[0]);
      b.addEventListener("click", function () { zoom(z[1], (view.x0 + view.x1) / 2, (view.y0 + view.y1) / 2); });
    });
    var reset = el("button", { type: "button", "class": "reset" }, controls, "reset view");
    reset.addEventListener("click", function () {
      view.x0 = home.x0; view.x1 = home.x1; view.y0 = home.y0; view.y1 = home.y1; draw();
    });
    if (!cfg.w) el("span", { "class": "hint" }, controls, "wheel: zoom · drag: pan · double-click: reset · hover or tap: a point's values");

    function svgPoint(ev) {
      var pt = svg.createSVGPoint();
      pt.x = ev.clientX; pt.y = ev.clientY;
      return pt.matrixTransform(svg.getScreenCTM().inverse());
    }

    /* A mark's tip (boundary point, max AY) within 10 px, of the layers
     * shown: the grid crowds around them; else the nearest grid point
     * within 30 px. */
    function nearest(p) {
      function closest(list, r) {
        var best = null, bd = r * r;
        list.forEach(function (h) {
          var dx = X(h.x) - p.x, dy = Y(h.y) - p.y, d = dx * dx + dy * dy;
          if (d <= bd) { bd = d; best = h; }
        });
        return best;
      }
      var tips = [];
      layers.forEach(function (L) { if (L.on !== false) tips = tips.concat(L.tips || []); });
      return closest(tips, 10) || closest((cfg.hover || []).filter(function (h) {
        return !h.layer || layers.some(function (L) { return L.id === h.layer && L.on !== false; });
      }), 30);
    }

    function showTip(ev) {
      var p = svgPoint(ev), h = nearest(p);
      if (!h || p.x < ML || p.x > PW - MR || p.y < MT || p.y > PH - MB) {
        tip.style.display = "none";
        return;
      }
      tip.innerHTML = h.html;
      tip.style.display = "block";
      var r = box.getBoundingClientRect();
      var left = ev.clientX - r.left + 14, top = ev.clientY - r.top + 14;
      if (left + 220 > r.width) left -= 250;
      tip.style.left = left + "px";
      tip.style.top = top + "px";
      marker = { x: h.x, y: h.y };
      drawMarker();
    }

    var drag = null;
    svg.addEventListener("pointerdown", function (ev) {
      drag = { p: svgPoint(ev), v: { x0: view.x0, x1: view.x1, y0: view.y0, y1: view.y1 }, moved: false };
      svg.setPointerCapture(ev.pointerId);
    });
    svg.addEventListener("pointermove", function (ev) {
      if (drag && (ev.buttons & 1)) {
        var p = svgPoint(ev);
        var dx = (p.x - drag.p.x) / (PW - ML - MR) * (drag.v.x1 - drag.v.x0);
        var dy = (p.y - drag.p.y) / (PH - MT - MB) * (drag.v.y1 - drag.v.y0);
        if (Math.abs(p.x - drag.p.x) + Math.abs(p.y - drag.p.y) > 3) drag.moved = true;
        if (drag.moved) {
          view.x0 = drag.v.x0 - dx; view.x1 = drag.v.x1 - dx;
          view.y0 = drag.v.y0 + dy; view.y1 = drag.v.y1 + dy;
          draw();
        }
        return;
      }
      showTip(ev);
    });
    svg.addEventListener("pointerup", function (ev) {
      if (drag && !drag.moved) showTip(ev); /* a tap */
      drag = null;
    });
    svg.addEventListener("dblclick", function () {
      view.x0 = home.x0; view.x1 = home.x1; view.y0 = home.y0; view.y1 = home.y1; draw();
    });
    svg.addEventListener("pointerleave", function () { if (!drag) tip.style.display = "none"; });
    svg.addEventListener("wheel", function (ev) {
      ev.preventDefault();
      var p = svgPoint(ev), f = ev.deltaY < 0 ? 1 / 1.25 : 1.25;
      zoom(f, view.x0 + (p.x - ML) / (PW - ML - MR) * (view.x1 - view.x0),
           view.y0 + (PH - MB - p.y) / (PH - MT - MB) * (view.y1 - view.y0));
    }, { passive: false });

    draw();
    var plot = {
      redraw: draw,
      view: view,
      hoverCount: (cfg.hover || []).length,
      /* the time slider's sample (ringed in the warning colour) */
      setMarker: function (x, y) { marker = { x: x, y: y, time: true }; drawMarker(); },
      /* data (x, y) -> client pixel (for tests: where to hover) */
      toClient: function (x, y) {
        var pt = svg.createSVGPoint();
        pt.x = X(x); pt.y = Y(y);
        var c = pt.matrixTransform(svg.getScreenCTM());
        return { x: c.x, y: c.y };
      },
      svg: svg
    };
    api.plots.push(plot);
    return plot;
  }

  /* ---- an MMD's layers from one diagram document --------------------- */

  /* The grid's lines: delta-lines (constant δ, along β) and beta-lines
   * (constant β, along δ), broken where a point did not converge. */
  function gridLines(pts) {
    var dl = col(pts, "delta_deg"), bl = col(pts, "beta_deg");
    var ay = col(pts, "ay_g"), cn = col(pts, "cn");
    function lines(key, along) {
      var groups = {}, order = [];
      for (var i = 0; i < key.length; i++) {
        var k = String(key[i]);
        if (!(k in groups)) { groups[k] = []; order.push(k); }
        groups[k].push(i);
      }
      return order.map(function (k) {
        var idx = groups[k].slice().sort(function (a, b) { return along[a] - along[b]; });
        var out = [], cur = [];
        idx.forEach(function (i) {
          if (isNum(ay[i]) && isNum(cn[i])) cur.push([ay[i], cn[i]]);
          else { if (cur.length) out.push(cur); cur = []; }
        });
        if (cur.length) out.push(cur);
        return { value: Number(k), parts: out };
      });
    }
    return { delta: lines(dl, bl), beta: lines(bl, dl) };
  }

  /* At most about 25 lines of a family are drawn (every m-th of the grid,
   * m in 1, 2, 5, 10, ..., through the one nearest 0): the paper grid's
   * 181 β-lines every 0.1° would be a solid sheet.  Returns the kept
   * lines and m times the grid's step (for the legend). */
  function thin(lines) {
    var vals = lines.map(function (l) { return l.value; }).sort(function (a, b) { return a - b; });
    if (vals.length < 2) return { lines: lines, step: null, keep: function () { return true; } };
    var st = (vals[vals.length - 1] - vals[0]) / (vals.length - 1);
    var ms = [1, 2, 5, 10, 20, 25, 50, 100, 200, 500, 1000], m = 1;
    for (var i = 0; i < ms.length; i++) { m = ms[i]; if (vals.length / m <= 25) break; }
    var zero = vals.reduce(function (a, v) { return Math.abs(v) < Math.abs(a) ? v : a; }, vals[0]);
    var keep = function (v) {
      var k = Math.round((v - zero) / st);
      return ((k % m) + m) % m === 0;
    };
    return { lines: lines.filter(function (l) { return keep(l.value); }), step: m > 1 ? m * st : null, keep: keep };
  }

  function flat(lines) {
    var out = [];
    lines.forEach(function (l) { l.parts.forEach(function (p) { out.push(p); }); });
    return out;
  }

  /* The hover entries of a diagram's converged points. */
  function hoverPoints(pts, layer, name) {
    var dl = col(pts, "delta_deg"), hw = col(pts, "handwheel_deg"), bl = col(pts, "beta_deg");
    var ay = col(pts, "ay_g"), cn = col(pts, "cn"), st = col(pts, "status");
    var out = [];
    for (var i = 0; i < dl.length; i++) {
      if (!isNum(ay[i]) || !isNum(cn[i])) continue;
      out.push({ x: ay[i], y: cn[i], layer: layer,
        html: (name ? "<b>" + esc(name) + "</b><br>" : "") +
          "<span class=k>δ</span> <span data-v=delta>" + fmt(dl[i]) + "</span>°" +
          (isNum(hw[i]) ? " (handwheel " + fmt(hw[i]) + "°)" : "") + "<br>" +
          "<span class=k>β</span> <span data-v=beta>" + fmt(bl[i]) + "</span>°<br>" +
          "<span class=k>AY</span> <span data-v=ay>" + fmt(ay[i]) + "</span> g<br>" +
          "<span class=k>CN</span> <span data-v=cn>" + fmt(cn[i]) + "</span><br>" +
          "<span class=k>status</span> <span data-v=status>" + esc(st[i]) + "</span>" });
    }
    return out;
  }

  function esc(s) {
    return String(s === null || s === undefined ? "" : s).replace(/[&<>"]/g, function (c) {
      return { "&": "&amp;", "<": "&lt;", ">": "&gt;", '"': "&quot;" }[c];
    });
  }

  /* Saturation boundaries, trim line and max-AY points of metrics.json. */
  function metricLayers(m, keepBeta, keepDelta) {
    var out = [];
    if (!m) return out;
    /* a boundary's line goes through every grid line's point, its marks
     * sit on the lines drawn */
    function boundary(list, key, label, colour, shape, dash, id, keep) {
      var marks = [], tips = [], sides = { positive: [], negative: [] };
      (list || []).forEach(function (b) {
        ["positive", "negative"].forEach(function (side) {
          var s = b[side];
          if (s && s.reached && isNum(s.ay_g) && isNum(s.cn)) {
            if (!keep || keep(b[key])) {
              marks.push({ x: s.ay_g, y: s.cn, shape: shape, r: 4 });
              tips.push({ x: s.ay_g, y: s.cn, html: "<b>" + esc(label) + "</b>, AY " + (side === "positive" ? "&gt;" : "&lt;") + " 0<br>" +
                "<span class=k>δ</span> " + fmt(isNum(s.delta_deg) ? s.delta_deg : b.delta_deg) + "°<br>" +
                "<span class=k>β</span> " + fmt(isNum(s.beta_deg) ? s.beta_deg : b.beta_deg) + "°<br>" +
                "<span class=k>AY</span> " + fmt(s.ay_g) + " g<br><span class=k>CN</span> " + fmt(s.cn) + "<br>" +
                "<span class=k>force</span> " + fmt(s.force_N) + " N<br><span class=k>how</span> " + esc(s.how) });
            }
            sides[side].push([s.ay_g, s.cn, b[key]]);
          }
        });
      });
      var lines = ["positive", "negative"].map(function (side) {
        return sides[side].sort(function (a, b) { return a[2] - b[2]; }).map(function (p) { return [p[0], p[1]]; });
      });
      out.push({ id: id, label: label, colour: colour, width: 1.4, dash: dash, lines: lines, marks: marks, tips: tips, noBounds: true });
    }
    boundary(m.front_saturation, "beta_deg", W.front + " (on β-lines)", "var(--mmd-front)", "triangle", "2 3", "front", keepBeta);
    boundary(m.rear_saturation, "delta_deg", W.rear + " (on δ-lines)", "var(--mmd-rear)", "square", "8 3 2 3", "rear", keepDelta);
    var trim = [];
    ["negative", "positive"].forEach(function (side) {
      var t = m[side] && m[side].trim_line;
      if (t && t.ay_g) t.ay_g.forEach(function (a) { if (isNum(a)) trim.push([a, 0]); });
    });
    trim.sort(function (a, b) { return a[0] - b[0]; });
    out.push({ id: "trim", label: W.trim, colour: "var(--mmd-trim)", width: 3.5, lines: [trim], noBounds: true });
    var mx = [], mt = [];
    ["positive", "negative"].forEach(function (side) {
      var s = m[side];
      if (s && isNum(s.max_ay_g) && isNum(s.cn_at_max_ay)) {
        mx.push({ x: s.max_ay_g, y: s.cn_at_max_ay, shape: "ring", r: 8 });
        mt.push({ x: s.max_ay_g, y: s.cn_at_max_ay, html: "<b>" + esc(W.maxay) + "</b>, AY " + (side === "positive" ? "&gt;" : "&lt;") + " 0<br>" +
          "<span class=k>AY</span> " + fmt(s.max_ay_g) + " g<br><span class=k>CN</span> " + fmt(s.cn_at_max_ay) + "<br>" +
          "<span class=k>balance</span> " + esc(s.limit_balance) + "<br>" + esc((m.methods || {})["max_ay_g_" + side] || "") });
      }
    });
    out.push({ id: "maxay", label: W.maxay, colour: "var(--mmd-maxay)", marks: mx, tips: mt, noBounds: true });
    return out;
  }

  function failedNote(pts, parent) {
    var st = col(pts, "status"), ay = col(pts, "ay_g"), n = 0, by = {};
    for (var i = 0; i < st.length; i++)
      if (st[i] !== "ok" || !isNum(ay[i])) { n++; by[st[i]] = (by[st[i]] || 0) + 1; }
    if (!n) return;
    var parts = Object.keys(by).map(function (k) { return k + " × " + by[k]; });
    el("p", { "class": "warn" }, parent, n + " of " + st.length + " points did not converge (" +
       parts.join(", ") + "): they have no AY or CN and are not drawn; mmd.csv lists them with empty cells.");
  }

  function every(t) {
    return t.step ? ", every " + fmt(t.step, 3) + "°" : "";
  }

  function mmdLayers(d, colour, light, name, prefix, withMetrics) {
    var g = gridLines(d.points), td = thin(g.delta), tb = thin(g.beta);
    var L = [
      { id: prefix + "delta", label: (name ? name + ": " : "") + W.delta_lines + every(td), colour: colour, width: 1.2, lines: flat(td.lines) },
      { id: prefix + "beta", label: (name ? name + ": " : "") + W.beta_lines + every(tb), colour: light, width: 1.0, dash: "5 3", lines: flat(tb.lines) }
    ];
    if (withMetrics) L = L.concat(metricLayers(d.metrics, tb.keep, td.keep));
    return L;
  }

  /* ---- tables --------------------------------------------------------- */

  /* A table of rows (arrays of cells) under a header; sortable: a click
   * on a column's header sorts by it (numbers as numbers, empty last). */
  function table(parent, header, rows, opts) {
    opts = opts || {};
    var wrap = el("div", { "class": "table-wrap" }, parent);
    var t = el("table", { "class": "data" + (opts.sortable ? " sortable" : "") }, wrap);
    var thead = el("thead", {}, t), tr = el("tr", {}, thead);
    var tbody = el("tbody", {}, t);
    var dir = {};
    header.forEach(function (h, c) {
      var th = el("th", { scope: "col" }, tr, h);
      if (opts.sortable) {
        th.tabIndex = 0;
        th.title = "sort by " + h;
        var go = function () {
          dir[c] = dir[c] === 1 ? -1 : 1;
          rows.sort(function (a, b) {
            var x = a[c], y = b[c];
            if (x === null || x === undefined || x === "") return 1;
            if (y === null || y === undefined || y === "") return -1;
            if (isNum(x) && isNum(y)) return (x - y) * dir[c];
            return String(x).localeCompare(String(y)) * dir[c];
          });
          Array.prototype.forEach.call(tr.children, function (e) { e.removeAttribute("aria-sort"); });
          th.setAttribute("aria-sort", dir[c] === 1 ? "ascending" : "descending");
          body();
        };
        th.addEventListener("click", go);
        th.addEventListener("keydown", function (ev) { if (ev.key === "Enter") go(); });
      }
    });
    function body() {
      while (tbody.firstChild) tbody.removeChild(tbody.firstChild);
      rows.forEach(function (r) {
        var row = el("tr", {}, tbody);
        r.forEach(function (v, c) {
          var td = el("td", { "class": isNum(v) ? "num" : "" }, row);
          if (opts.html && opts.html[c]) td.innerHTML = v; else td.textContent = isNum(v) ? fmt(v, opts.digits || 6) : (v === null ? "—" : v);
        });
      });
    }
    body();
    return t;
  }

  /* metrics.json's headline metrics and how each was found. */
  var METRICS = [
    ["ackermann_deg_per_g", "deg/g", "Ackermann gradient l·g/V²"],
    ["steer_gradient_deg_per_g", "deg/g", "steer gradient dδ/dAY on the trim line, AY → 0"],
    ["understeer_gradient_deg_per_g", "deg/g", "understeer gradient K"],
    ["stability_index_per_g", "1/g", "stability index dCN/dAY at constant δ"],
    ["control_per_deg", "1/deg", "control dCN/dδ at constant β"],
    ["max_ay_trim_g", "g", "max AY on the trim line"],
    ["max_ay_g", "g", "max AY"],
    ["cn_at_max_ay", "1", "CN at max AY"],
    ["limit_balance", "", "balance at the limit"]
  ];
  /* a series' marker: filled circles, then open squares and triangles
   * (told apart in grey, and where two series meet) */
  var SHAPES = ["circle", "square", "triangle"];
  var AT_ORIGIN = { steer_gradient_deg_per_g: 1, understeer_gradient_deg_per_g: 1, stability_index_per_g: 1, control_per_deg: 1 };

  function how(m, key) {
    var me = m.methods || {};
    if (me[key]) return me[key];
    if (AT_ORIGIN[key] && me.metrics_at_origin) return me.metrics_at_origin;
    var p = me[key + "_positive"], n = me[key + "_negative"];
    if (key === "cn_at_max_ay" || key === "limit_balance") { p = me.max_ay_g_positive; n = me.max_ay_g_negative; }
    if (p && n && p !== n) return "AY > 0: " + p + "; AY < 0: " + n;
    if (p || n) return p || n;
    if (key === "ackermann_deg_per_g") return "l·g / V² of the run's wheelbase and speed";
    return "";
  }

  function metricsTable(m, parent) {
    if (!m) {
      el("p", { "class": "note" }, parent, "No metrics.json in this folder (a run writes none where no point converged).");
      return;
    }
    var rows = METRICS.map(function (r) {
      var k = r[0];
      return [r[2], k, r[1], m[k], m.positive ? m.positive[k] : null, m.negative ? m.negative[k] : null, how(m, k)];
    });
    table(parent, ["metric", "metrics.json key", "unit", "headline", "AY > 0", "AY < 0", "how it was found"], rows);
    var p = el("p", { "class": "note" }, parent);
    p.textContent = "source: " + (m.source === "model" ? "the model (dedicated steady solves)" : m.source) +
      ". " + (m.points !== undefined ? m.converged + " of " + m.points + " grid points converged. " : "") +
      "Headline limit values are (AY > 0 − AY < 0) / 2; the values are metrics.json's, as written by the run.";
    if (m.origin && m.origin.method) {
      var det = el("details", {}, parent);
      el("summary", {}, det, "how the metrics at the origin were found");
      el("p", {}, det, m.origin.method);
      if (m.methods && m.methods.saturation) el("p", {}, det, "Saturation boundaries: " + m.methods.saturation);
    }
  }

  function settingsBlock(run, parent) {
    if (!run) return;
    var det = el("details", { "class": "settings" }, parent);
    el("summary", {}, det, "settings and model");
    var rows = [];
    function add(k, v) { rows.push([k, v === null || v === undefined ? "—" : (typeof v === "object" ? JSON.stringify(v) : v)]); }
    if (run.model) {
      add("model", run.model.name + " (" + run.model.id + " " + run.model.version + ")");
      add("model file", run.model.path);
      add("model sha256", run.model.sha256);
    }
    add("vehicle", run.vehicle + (run.vehicle_file ? " (" + run.vehicle_file + ")" : ""));
    add("scenario", run.scenario || "—");
    add("method", run.method);
    add("speed [km/h]", run.speed_kph);
    if (run.grid) {
      ["steer_deg", "beta_deg"].forEach(function (k) {
        var g = run.grid[k];
        if (g) add(k === "steer_deg" ? "δ grid [deg]" : "β grid [deg]", g.from + " … " + g.to + " by " + g.step + " (" + g.count + ")");
      });
    }
    add("command line", "mmd " + (run.command_line || []).join(" "));
    add("mmd version", run.mmd_version);
    add("started (UTC)", run.start_time_utc);
    if (isNum(run.wall_time_s)) add("wall time [s]", run.wall_time_s);
    table(det, ["setting", "value"], rows);
    var pr = [];
    for (var k in run.parameters || {}) pr.push([k, run.parameters[k]]);
    for (var c in run.constants || {}) pr.push(["constants." + c, run.constants[c]]);
    if (pr.length) {
      el("h3", {}, det, "model parameters (as the model read them back)");
      table(det, ["parameter", "value"], pr, { sortable: true, digits: 10 });
    }
  }

  function filesBlock(parent) {
    var s = section("files", parent);
    var ul = el("ul", { "class": "files" }, s);
    (D.files || []).forEach(function (f) {
      var li = el("li", {}, ul);
      el("a", { href: encodeURI(f) }, li, f);
    });
  }

  function header(kind, run) {
    var h = el("header", {}, app);
    el("h1", {}, h, "mmd " + kind + ": " + D.title);
    el("p", { "class": "sub" }, h, runLine(run));
  }

  function footer() {
    el("footer", {}, app, "Written by mmd " + D.mmd_version + " from the files of this folder; one self-contained page, nothing loaded from the network.");
  }

  /* ---- the kinds ------------------------------------------------------ */

  function diagramPage() {
    var d = D.diagram;
    header("diagram", d.run);
    var s = section("Milliken Moment Diagram");
    failedNote(d.points, s);
    makePlot(s, {
      title: "MMD", xlabel: W.ay, ylabel: W.cn,
      layers: mmdLayers(d, "var(--mmd-delta)", "var(--mmd-beta)", "", "", true),
      hover: hoverPoints(d.points)
    });
    metricsTable(d.metrics, section("metrics"));
    settingsBlock(d.run, section("run"));
    filesBlock();
    footer();
  }

  function comparePage() {
    var ds = D.diagrams;
    header("compare", null);
    el("p", { "class": "sub" }, app, ds.map(function (d) { return d.name + ": " + runLine(d.run); }).join(" | "));
    var s = section("the diagrams overlaid");
    var layers = [], hover = [];
    ds.forEach(function (d, k) {
      var c = "var(--mmd-series-" + (k % 8) + ")";
      layers = layers.concat(mmdLayers(d, c, c, d.name, "d" + k + "-", false));
      layers[layers.length - 1].width = 0.8;
      layers[layers.length - 1].opacity = 0.6;
      if (d.metrics) {
        var mx = [];
        ["positive", "negative"].forEach(function (side) {
          var m = d.metrics[side];
          if (m && isNum(m.max_ay_g) && isNum(m.cn_at_max_ay)) mx.push({ x: m.max_ay_g, y: m.cn_at_max_ay, shape: "ring", r: 8 });
        });
        layers.push({ id: "d" + k + "-max", label: d.name + ": " + W.maxay + " (ring)", colour: c, marks: mx, noBounds: true });
      }
      hover = hover.concat(hoverPoints(d.points, "d" + k + "-delta", d.name));
      failedNote(d.points, s);
    });
    makePlot(s, { title: "compare", xlabel: W.ay, ylabel: W.cn, layers: layers, hover: hover });
    var t = section("metrics side by side (compare.csv)");
    var c = D.compare, cols = c.columns;
    var rows = [], sides = [];
    for (var i = 0; i < c.rows; i++) {
      var r = cols.map(function (h) { return c.data[h][i]; });
      (/^(positive|negative)\./.test(String(r[0])) ? sides : rows).push(r);
    }
    table(t, cols, rows);
    if (sides.length) {
      var det = el("details", {}, t);
      el("summary", {}, det, "each side: AY > 0 (positive.*) and AY < 0 (negative.*)");
      table(det, cols, sides);
    }
    el("p", { "class": "note" }, t, "Each diagram's values are its metrics.json's; the last columns are the differences from the first diagram (compare.csv). Headline limits are (positive − negative) / 2.");
    ds.forEach(function (d) {
      var sub = section("metrics: " + d.name);
      metricsTable(d.metrics, sub);
      settingsBlock(d.run, sub);
    });
    filesBlock();
    footer();
  }

  function maneuverPage() {
    var tr = D.trajectory, d = D.diagram, man = D.maneuver, ssab = D.ssab;
    header(W.maneuver, D.run);
    el("p", { "class": "sub" }, app, (man.type || "") + (man.completed ? ", completed" : ", stopped: " + man.failure) +
       " · " + man.samples + " samples of " + man.sample_s + " s");
    var t = col(tr, "t_s"), ay = col(tr, "ay_g"), cn = col(tr, "cn");
    var path = [], cur = [];
    for (var i = 0; i < t.length; i++) {
      if (isNum(ay[i]) && isNum(cn[i])) cur.push([ay[i], cn[i]]); else { if (cur.length) path.push(cur); cur = []; }
    }
    if (cur.length) path.push(cur);
    var s = section("the trajectory on the MMD");
    var layers = [];
    if (d) {
      failedNote(d.points, s);
      layers = mmdLayers(d, "var(--mmd-delta)", "var(--mmd-beta)", "", "", !!d.metrics);
      if (!d.metrics)
        el("p", { "class": "note" }, s, "The MMD's grid lines (its folder has mmd.csv and run.json); the margins below are ssab.json's, read off its boundaries.");
    } else {
      el("p", { "class": "note" }, s, "The MMD the margins were read off is not in this folder: the trajectory alone.");
    }
    layers.push({ id: "path", label: W.maneuver + " trajectory", colour: "var(--mmd-path)", width: 2.2, lines: path });
    var hov = d ? hoverPoints(d.points, "delta") : [];
    var mmdPlot = makePlot(s, { title: "trajectory on the MMD", xlabel: W.ay, ylabel: W.cn, layers: layers, hover: hov });

    /* the x-y path on the course */
    var xy = section("the path on the course");
    var xs = col(tr, "x_m"), ys = col(tr, "y_m"), track = [];
    for (var j = 0; j < xs.length; j++) if (isNum(xs[j]) && isNum(ys[j])) track.push([xs[j], ys[j]]);
    var cl = [];
    var course = man.course || {};
    (course.lanes || []).forEach(function (ln) {
      cl.push([[ln.x_start_m, ln.y_left_m], [ln.x_end_m, ln.y_left_m]]);
      cl.push([[ln.x_start_m, ln.y_right_m], [ln.x_end_m, ln.y_right_m]]);
    });
    var cones = [];
    (man.gates || []).forEach(function (g) {
      var f = g.passed ? null : "var(--mmd-warn)";
      cones.push({ x: g.x_m, y: g.y_left_cone_m, shape: "triangle", r: 4, fill: f });
      cones.push({ x: g.x_m, y: g.y_right_cone_m, shape: "triangle", r: 4, fill: f });
    });
    var xyLayers = [{ id: "track", label: "vehicle's track (CG)", colour: "var(--mmd-path)", width: 2, lines: [track] }];
    if (cl.length) xyLayers.push({ id: "lanes", label: "lane edges", colour: "var(--mmd-axis)", width: 1, dash: "4 3", lines: cl });
    if (cones.length) xyLayers.push({ id: "cones", label: "cones (filled red: gate missed)", colour: "var(--mmd-cone)", marks: cones });
    var xyPlot = makePlot(xy, { title: "path", xlabel: W.x, ylabel: W.y, layers: xyLayers, hover: [], minSpan: 4 });

    /* time scrubbing */
    var sc = section("time");
    var row = el("div", { "class": "scrub" }, sc);
    var play = el("button", { type: "button" }, row, "play");
    var slider = el("input", { type: "range", min: 0, max: Math.max(0, t.length - 1), step: 1, value: 0, id: "time", "aria-label": "time" }, row);
    var now = el("span", { "class": "now-t" }, row);
    var readout = el("div", { "class": "readout" }, sc);
    el("p", { "class": "note" }, sc, "The sample's row of trajectory.csv; its point is ringed on both plots.");
    var names = tr.columns.filter(function (c) { return c !== "t_s"; });
    function at(i) {
      now.textContent = W.time.replace(" [s]", "") + " = " + fmt(t[i], 5) + " s";
      mmdPlot.setMarker(ay[i], cn[i]);
      xyPlot.setMarker(xs[i], ys[i]);
      while (readout.firstChild) readout.removeChild(readout.firstChild);
      names.forEach(function (c) {
        var x = tr.data[c][i], d = el("div", {}, readout);
        el("span", { "class": "k" }, d, c);
        el("span", { "class": "v", "data-col": c }, d, isNum(x) ? fmt(x, 5) : (x === null ? "—" : x));
      });
    }
    slider.addEventListener("input", function () { at(Number(slider.value)); });
    var timer = null;
    play.addEventListener("click", function () {
      if (timer) { clearInterval(timer); timer = null; play.textContent = "play"; return; }
      play.textContent = "pause";
      timer = setInterval(function () {
        var i = Number(slider.value) + Math.max(1, Math.round(t.length / 300));
        if (i >= t.length) { clearInterval(timer); timer = null; play.textContent = "play"; i = t.length - 1; }
        slider.value = i; at(i);
      }, 30);
    });
    if (t.length) at(0);

    var mg = section("SSAB margins (ssab.json)");
    var rows = [];
    ["stability_margin", "control_margin"].forEach(function (k) {
      var m = ssab[k] || {};
      rows.push([k, m.min_deg, m.t_s, m.definition || ""]);
    });
    table(mg, ["margin", "least [deg]", "at t [s]", "definition"], rows);
    if (ssab.mmd) el("p", { "class": "note" }, mg, "MMD: " + ssab.mmd.source + ", " + ssab.mmd.model + ", " +
       ssab.mmd.converged + " of " + ssab.mmd.points + " points converged. " + (ssab.side_rule || ""));
    if (man.gates && man.gates.length) {
      var gs = section("gates (maneuver.json)");
      table(gs, ["x [m]", "section", "passed", "least clearance [m]", "at t [s]"], man.gates.map(function (g) {
        return [g.x_m, g.section, g.reached ? (g.passed ? "yes" : "no") : "not reached", g.min_clearance_m, g.t_min_clearance_s];
      }), { sortable: true });
    }
    settingsBlock(D.run, section("run"));
    filesBlock();
    footer();
  }

  function studyPage() {
    var st = D.study, c = D.cases;
    header("study", null);
    el("p", { "class": "sub" }, app, (st.name || "") + " · " + st.case_count + " cases · scenario " + (st.scenario || ""));
    var keys = (st.columns || []).map(function (k) { return k.header; }).filter(function (h) { return c.data[h]; });
    var metrics = METRICS.map(function (m) { return m[0]; }).filter(function (k) { return c.data[k] && c.data[k].some(isNum); });
    var s = section("plots");
    el("p", { "class": "note" }, s, "Each headline metric against each varied setting, one line per value of the other settings (study.csv). The y range spans at least 2% of the largest |value|, so flat data looks flat.");
    var grid = el("div", { "class": "small-multiples" }, s);
    keys.forEach(function (kx) {
      var x = c.data[kx];
      if (!x.some(isNum)) return;
      var others = keys.filter(function (k) { return k !== kx; });
      metrics.forEach(function (km) {
        var y = c.data[km], groups = {}, order = [];
        for (var i = 0; i < c.rows; i++) {
          var g = others.map(function (o) { return o + " = " + c.data[o][i]; }).join(", ");
          if (!(g in groups)) { groups[g] = []; order.push(g); }
          if (isNum(x[i]) && isNum(y[i])) groups[g].push([x[i], y[i]]);
        }
        var big = 0;
        y.forEach(function (v) { if (isNum(v)) big = Math.max(big, Math.abs(v)); });
        var layers = order.map(function (g, k) {
          var pts = groups[g].sort(function (a, b) { return a[0] - b[0]; });
          return { id: "s" + k, label: order.length > 1 ? g : km, colour: "var(--mmd-series-" + (k % 8) + ")", width: 1.6,
                   lines: [pts], marks: pts.map(function (p) { return { x: p[0], y: p[1], r: 4, shape: SHAPES[k % 3], fill: k ? "none" : null }; }) };
        });
        var hov = [];
        for (var j = 0; j < c.rows; j++)
          if (isNum(x[j]) && isNum(y[j])) hov.push({ x: x[j], y: y[j], html: esc(c.data.id[j]) + "<br>" + esc(kx) + " = " + fmt(x[j]) + "<br>" + esc(km) + " = " + fmt(y[j]) });
        var cell = el("div", { "class": "multiple" }, grid);
        el("h3", {}, cell, km + " vs " + kx);
        makePlot(cell, { title: km, xlabel: kx, ylabel: km, layers: layers, hover: hov, minSpan: 0.02 * big, w: 560, h: 380 });
      });
    });
    var t = section("cases (study.csv; click a column to sort)");
    var rows = [];
    for (var i = 0; i < c.rows; i++) rows.push(c.columns.map(function (h) { return c.data[h][i]; }));
    table(t, c.columns, rows, { sortable: true });
    if (D.sensitivity && D.sensitivity.rows) {
      var se = section("sensitivities (sensitivity.csv)");
      var sr = [], sc = D.sensitivity;
      for (var r = 0; r < sc.rows; r++) sr.push(sc.columns.map(function (h) { return sc.data[h][r]; }));
      table(se, sc.columns, sr, { sortable: true });
    }
    filesBlock();
    footer();
  }

  try {
    while (app.firstChild) app.removeChild(app.firstChild);
    ({ diagram: diagramPage, compare: comparePage, maneuver: maneuverPage, study: studyPage })[D.kind]();
    document.body.setAttribute("data-ready", "1");
  } catch (e) {
    el("p", { "class": "warn" }, app, "This report could not be drawn: " + e.message);
    throw e;
  }
})();
