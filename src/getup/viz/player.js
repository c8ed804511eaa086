// The stick-figure player of getup's HTML pages (see getup/viz/player.py); no libraries.
(function () {
  "use strict";
  var NS = "http://www.w3.org/2000/svg";
  var runs = JSON.parse(document.getElementById("player-data").textContent);
  var svg = document.getElementById("animation");
  var slider = document.getElementById("time-slider");
  var button = document.getElementById("play-button");
  var label = document.getElementById("time-label");
  var select = document.getElementById("run-select");
  var TICK_MS = 15;
  var run = null, scene = null, frame = 0, playing = false, wall0 = 0, t0 = 0;

  function el(name, attrs, parent) {
    var e = document.createElementNS(NS, name);
    for (var k in attrs) { e.setAttribute(k, attrs[k]); }
    if (parent) { parent.appendChild(e); }
    return e;
  }
  function pts(P) { return P.map(function (p) { return p[0] + "," + p[1]; }).join(" "); }

  function build(r) {
    run = runs[r];
    while (svg.firstChild) { svg.removeChild(svg.firstChild); }
    var L = run.limits, w = L[1] - L[0], h = L[3] - L[2];
    svg.setAttribute("viewBox", L[0] + " " + (-L[3]) + " " + w + " " + h);
    svg.setAttribute("data-run", r);
    var g = el("g", {transform: "scale(1,-1)"}, svg);
    el("rect", {x: L[0] - 20, y: L[2] - 20, width: w + 40, height: 20 - L[2],
      fill: "#e6e6e6"}, g);
    el("line", {x1: L[0] - 20, y1: 0, x2: L[1] + 20, y2: 0, stroke: "#555",
      "stroke-width": 0.008}, g);
    scene = {arrows: [], foot: el("polygon", {points: pts(run.foot), fill: "#777",
      "class": "foot"}, g)};
    if (run.warm) {
      scene.warm = el("polyline", {fill: "none", stroke: "__WARM_COLOR__", "stroke-width": 0.025,
        "stroke-opacity": 0.4, "stroke-linejoin": "round", "stroke-linecap": "round",
        "class": "warm"}, g);
    }
    scene.body = el("polyline", {fill: "none", stroke: "__FINAL_COLOR__", "stroke-width": 0.04,
      "stroke-linejoin": "round", "stroke-linecap": "round", "class": "final"}, g);
    scene.joints = [];
    for (var j = 0; j < 6; j++) {
      scene.joints.push(el("circle", {r: 0.022, fill: "__FINAL_COLOR__", stroke: "#000",
        "stroke-width": 0.005}, g));
    }
    for (var a = 0; a < 6; a++) {
      var ag = el("g", {"class": a < 5 ? "contact-arrow" : "foot-arrow"}, g);
      var color = a < 5 ? "#2a9d3a" : "#333";
      scene.arrows.push({g: ag, line: el("line", {stroke: color, "stroke-width": 0.012}, ag),
                         head: el("polygon", {fill: color}, ag)});
    }
    slider.max = run.t.length - 1;
    slider.setAttribute("max", run.t.length - 1);
    if (select) { select.value = String(r); }
  }

  function drawArrow(s, a) {
    if (!a) { s.g.setAttribute("display", "none"); return; }
    s.g.setAttribute("display", "inline");
    var dx = a[2] - a[0], dy = a[3] - a[1], len = Math.hypot(dx, dy);
    var hl = Math.min(0.06, 0.4 * len), hw = 0.6 * hl, ux = dx / len, uy = dy / len;
    var bx = a[2] - ux * hl, by = a[3] - uy * hl;
    s.line.setAttribute("x1", a[0]); s.line.setAttribute("y1", a[1]);
    s.line.setAttribute("x2", bx); s.line.setAttribute("y2", by);
    s.head.setAttribute("points", a[2] + "," + a[3] + " " + (bx - uy * hw) + "," +
      (by + ux * hw) + " " + (bx + uy * hw) + "," + (by - ux * hw));
  }

  function draw(k) {
    k = Math.max(0, Math.min(run.t.length - 1, Math.round(k)));
    frame = k;
    var P = run.P[k];
    scene.body.setAttribute("points", pts(P));
    if (run.feet) { scene.foot.setAttribute("points", pts(run.feet[k])); }
    if (scene.warm) { scene.warm.setAttribute("points", pts(run.warm[k])); }
    for (var j = 0; j < 6; j++) {
      scene.joints[j].setAttribute("cx", P[j][0]);
      scene.joints[j].setAttribute("cy", P[j][1]);
    }
    for (var a = 0; a < 6; a++) { drawArrow(scene.arrows[a], run.arrows[k][a]); }
    svg.setAttribute("data-frame", k);
    svg.setAttribute("data-time", run.t[k].toFixed(3));
    slider.value = k;
    slider.setAttribute("value", k);
    label.textContent = "t = " + run.t[k].toFixed(2) + " s / " + run.T.toFixed(2) +
      " s (node " + k + " of " + (run.t.length - 1) + ")";
  }

  function setPlaying(on) {
    playing = on;
    button.textContent = on ? "Pause" : "Play";
    button.setAttribute("data-playing", on ? "true" : "false");
    if (on) {
      if (frame >= run.t.length - 1) { draw(0); }
      wall0 = performance.now();
      t0 = run.t[frame];
      setTimeout(step, TICK_MS);
    }
  }

  function step() {
    if (!playing) { return; }
    var target = t0 + (performance.now() - wall0) / 1000, k = frame;
    while (k + 1 < run.t.length && run.t[k + 1] <= target) { k++; }
    draw(k);
    if (k >= run.t.length - 1) { setPlaying(false); } else { setTimeout(step, TICK_MS); }
  }

  function nearest(time) {
    var best = 0;
    for (var k = 1; k < run.t.length; k++) {
      if (Math.abs(run.t[k] - time) < Math.abs(run.t[best] - time)) { best = k; }
    }
    return best;
  }

  function fromHash() {
    var opts = {};
    location.hash.replace(/^#/, "").split("&").forEach(function (kv) {
      if (kv) { var p = kv.split("="); opts[decodeURIComponent(p[0])] = p.length > 1 ?
        decodeURIComponent(p[1]) : ""; }
    });
    var r = parseInt(opts.run, 10);
    build(r >= 0 && r < runs.length ? r : 0);
    var k = 0;
    if (opts.frame !== undefined && isFinite(parseInt(opts.frame, 10))) {
      k = parseInt(opts.frame, 10);
    } else if (opts.t !== undefined && isFinite(parseFloat(opts.t))) {
      k = nearest(parseFloat(opts.t));
    }
    setPlaying(false);
    draw(k);
    if (opts.play !== undefined) { setPlaying(true); }
  }

  slider.addEventListener("input", function () { setPlaying(false); draw(+slider.value); });
  button.addEventListener("click", function () { setPlaying(!playing); });
  if (select) {
    select.addEventListener("change", function () {
      setPlaying(false); build(+select.value); draw(0);
    });
  }
  window.addEventListener("hashchange", fromHash);
  fromHash();
})();
