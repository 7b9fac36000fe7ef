// legmotion replay page: builds the meshcat scene from the embedded commands, owns the clock
// (play / pause / speed / slider), seeks meshcat's animation to it, colours the collision
// spheres by distance and draws the time series with a cursor at the same time.
//
// Page API (tests, scripts): window.legmotionView
//   seek(t), play(), pause(), playing(), setSpeed(s), time()   the clock [s, run time]
//   sceneTime()    time of meshcat's animation actions (+ t0)
//   cursorTime()   time at which the plot cursor was last drawn
//   sliderTime()   the slider's value
//   pose(name)     'waist' | 'lsole' | 'rsole': 4x4 world pose (row-major nested arrays, z up)
//                  of that frame in the scene as drawn
//                  ('ghost_waist' too for a simulated run)
//   show(layer, v) layer 'robot' | 'spheres' | 'footprints' | 'traces' | 'ghost' on or off
//   frameTimes     the animation's key times (run time)
(function () {
  "use strict";
  const data = JSON.parse(document.getElementById("legmotion-data").textContent);
  const pane = document.getElementById("meshcat-pane");
  const viewer = new MeshCat.Viewer(pane);

  function bytes(b64) {
    const s = atob(b64);
    const out = new Uint8Array(s.length);
    for (let i = 0; i < s.length; i++) out[i] = s.charCodeAt(i);
    return out;
  }
  const sceneText = document.getElementById("legmotion-scene").textContent;
  for (const line of sceneText.split("\n")) {
    const b64 = line.trim();
    if (b64) viewer.handle_command_bytearray(bytes(b64));
  }

  const find = (path) => viewer.scene_tree.find(path.split("/").filter((s) => s.length));
  viewer.set_property(["Axes"], "visible", false);

  // The page's clock drives meshcat's animation: its own player is switched off.
  const animator = viewer.animator;
  animator.update = function () {};
  try { viewer.gui.removeFolder(animator.folder); } catch (e) { /* older dat.GUI */ }
  for (const action of animator.actions) action.play();

  const T = data.t;
  const t0 = T[0];
  const tEnd = T[T.length - 1];
  const nFrames = T.length;
  let clock = t0;
  let playing = true;
  let speed = 1.0;
  let endHold = 0.0;
  let lastWall = null;
  let cursorTime = NaN;

  function frameIndex(t) {  // last frame at or before t
    let lo = 0, hi = nFrames - 1;
    if (t >= T[hi]) return hi;
    while (hi - lo > 1) {
      const mid = (lo + hi) >> 1;
      if (T[mid] <= t + 1e-9) lo = mid; else hi = mid;
    }
    return lo;
  }

  // --- collision spheres -------------------------------------------------------------------
  const sphereObjs = data.spheres.paths.map((p) => find(p + "/<object>").object);
  const sphereNodes = data.spheres.paths.map((p) => find(p));
  function distanceColor(d) {
    if (d === null || d === undefined) return [0.6, 0.6, 0.6];
    const x = Math.max(0, Math.min(1, (d - data.safety_distance) / data.spheres.span));
    if (d <= data.safety_distance) return [1.0, 0.0, 0.0];
    return x < 0.5 ? [1.0, 2 * x, 0.05] : [2 * (1 - x), 1.0, 0.05];
  }
  function colourSpheres(i) {
    const row = data.spheres.distance[i] || [];
    for (let k = 0; k < sphereObjs.length; k++) {
      const c = distanceColor(row[k]);
      if (sphereObjs[k].material) sphereObjs[k].material.color.setRGB(c[0], c[1], c[2]);
    }
  }

  // --- camera ------------------------------------------------------------------------------
  // meshcat's scene is z up; the camera and its orbit target live in three.js world axes
  // (y up): robot (x, y, z) -> three (x, z, -y).
  const toThree = (p) => [p[0], p[2], -p[1]];
  function setTarget(p, keepOffset) {
    const c = viewer.camera, tg = viewer.controls.target, q = toThree(p);
    if (keepOffset) {
      const d = [q[0] - tg.x, q[1] - tg.y, q[2] - tg.z];
      c.position.set(c.position.x + d[0], c.position.y + d[1], c.position.z + d[2]);
    }
    tg.set(q[0], q[1], q[2]);
    viewer.controls.update();
    viewer.set_dirty();
  }
  function lookTarget(i) {
    const w = data.waist[i];
    return [w[0], w[1], 0.45 * w[2]];
  }
  {
    const p = lookTarget(0);
    const h = Math.max(0.3, data.waist[0][2]);  // scale the view with the robot
    const eye = toThree([p[0] + 1.7 * h, p[1] - 2.6 * h, p[2] + 0.9 * h]);
    viewer.camera.position.set(eye[0], eye[1], eye[2]);
    setTarget(p, false);
  }

  // --- plots -------------------------------------------------------------------------------
  const qpColors = ["#2f7d46", "#ff9a2e", "#ff4040", "#c050ff", "#40b0ff", "#ffff40"];
  const plots = [];
  function makePlot(id, spec) {
    const canvas = document.getElementById(id);
    const plot = { canvas, spec, bg: document.createElement("canvas"), box: null };
    canvas.addEventListener("click", (ev) => {
      const r = canvas.getBoundingClientRect();
      const b = plot.box;
      if (!b) return;
      const x = (ev.clientX - r.left) * (window.devicePixelRatio || 1);
      seek(t0 + (x - b.x0) / (b.x1 - b.x0) * (tEnd - t0));
    });
    plots.push(plot);
    return plot;
  }
  const finite = (v) => v !== null && v !== undefined && isFinite(v);
  function range(arrays, extra) {
    let lo = Infinity, hi = -Infinity;
    for (const a of arrays) if (a) for (const v of a) if (finite(v)) { lo = Math.min(lo, v); hi = Math.max(hi, v); }
    for (const v of extra || []) if (finite(v)) { lo = Math.min(lo, v); hi = Math.max(hi, v); }
    if (!isFinite(lo)) { lo = 0; hi = 1; }
    if (hi - lo < 1e-6) { lo -= 0.01; hi += 0.01; }
    const m = 0.08 * (hi - lo);
    return [lo - m, hi + m];
  }
  function drawBackground(plot) {
    const dpr = window.devicePixelRatio || 1;
    const cw = Math.max(10, Math.round(plot.canvas.clientWidth * dpr));
    const ch = Math.max(10, Math.round(plot.canvas.clientHeight * dpr));
    plot.canvas.width = cw; plot.canvas.height = ch;
    plot.bg.width = cw; plot.bg.height = ch;
    const g = plot.bg.getContext("2d");
    const s = plot.spec;
    const box = { x0: 48 * dpr, x1: cw - 8 * dpr, y0: (s.strip ? 14 : 16) * dpr,
                  y1: ch - (s.strip ? 4 : 16) * dpr, dpr };
    plot.box = box;
    const X = (t) => box.x0 + (t - t0) / Math.max(1e-9, tEnd - t0) * (box.x1 - box.x0);
    g.fillStyle = "#111820"; g.fillRect(0, 0, cw, ch);
    g.font = `${11 * dpr}px system-ui, sans-serif`;
    g.fillStyle = "#aab4c0"; g.fillText(s.label, box.x0, 11 * dpr);
    if (s.strip) {
      for (let i = 0; i < nFrames; i++) {
        const a = X(i > 0 ? T[i - 1] : T[0]), b = X(T[i]);
        g.fillStyle = qpColors[Math.min(data.qp_status[i], qpColors.length - 1)];
        g.fillRect(a, box.y0, Math.max(1, b - a + 0.5), box.y1 - box.y0);
      }
      let x = box.x0 + g.measureText(s.label).width + 14 * dpr;
      data.qp_words.forEach((w, k) => {
        g.fillStyle = qpColors[Math.min(k, qpColors.length - 1)];
        g.fillRect(x, 3 * dpr, 8 * dpr, 8 * dpr);
        g.fillStyle = "#aab4c0"; g.fillText(w, x + 11 * dpr, 11 * dpr);
        x += g.measureText(w).width + 22 * dpr;
      });
      return;
    }
    const [lo, hi] = s.range;
    const Y = (v) => box.y1 - (v - lo) / (hi - lo) * (box.y1 - box.y0);
    plot.Y = Y; plot.X = X;
    g.strokeStyle = "#2a3440"; g.lineWidth = 1;
    g.strokeRect(box.x0, box.y0, box.x1 - box.x0, box.y1 - box.y0);
    g.fillStyle = "#7f8a96";
    for (const v of [lo + 0.08 / 1.16 * (hi - lo), hi - 0.08 / 1.16 * (hi - lo)]) {
      g.fillText(v.toFixed(3), 2 * dpr, Y(v) + 4 * dpr);
    }
    const step = Math.max(0.5, Math.ceil((tEnd - t0) / 8 * 2) / 2);
    for (let tt = Math.ceil(t0 / step) * step; tt <= tEnd + 1e-9; tt += step) {
      g.fillText(tt.toFixed(1), X(tt) - 6 * dpr, ch - 3 * dpr);
      g.beginPath(); g.moveTo(X(tt), box.y0); g.lineTo(X(tt), box.y1); g.stroke();
    }
    if (s.band) {  // support polygon extent
      g.fillStyle = "rgba(160,170,185,0.22)";
      g.beginPath();
      let open = false;
      const [a, b] = s.band;
      for (let i = 0; i < nFrames; i++) {
        if (!finite(a[i]) || !finite(b[i])) continue;
        if (!open) { g.moveTo(X(T[i]), Y(b[i])); open = true; } else g.lineTo(X(T[i]), Y(b[i]));
      }
      for (let i = nFrames - 1; i >= 0; i--) if (finite(a[i])) g.lineTo(X(T[i]), Y(a[i]));
      g.closePath(); g.fill();
    }
    for (const h of s.hlines || []) {
      g.strokeStyle = h.color; g.setLineDash([6 * dpr, 4 * dpr]); g.lineWidth = 1.2 * dpr;
      g.beginPath(); g.moveTo(box.x0, Y(h.y)); g.lineTo(box.x1, Y(h.y)); g.stroke();
      g.setLineDash([]);
      g.fillStyle = h.color; g.fillText(h.label, box.x1 - 70 * dpr, Y(h.y) - 3 * dpr);
    }
    let lx = box.x0 + g.measureText(s.label).width + 14 * dpr;
    for (const ser of s.series) {
      if (!ser.y) continue;
      g.strokeStyle = ser.color; g.lineWidth = (ser.width || 1.5) * dpr;
      g.setLineDash(ser.dash ? ser.dash.map((d) => d * dpr) : []);
      g.beginPath();
      let pen = false;
      for (let i = 0; i < nFrames; i++) {
        const v = ser.y[i];
        if (!finite(v)) { pen = false; continue; }
        if (!pen) { g.moveTo(X(T[i]), Y(v)); pen = true; } else g.lineTo(X(T[i]), Y(v));
      }
      g.stroke(); g.setLineDash([]);
      g.fillStyle = ser.color; g.fillText(ser.label, lx, 11 * dpr);
      lx += g.measureText(ser.label).width + 12 * dpr;
    }
  }
  function drawCursor(plot, t) {
    const g = plot.canvas.getContext("2d");
    const b = plot.box;
    if (!b) return;
    g.drawImage(plot.bg, 0, 0);
    const x = b.x0 + (t - t0) / Math.max(1e-9, tEnd - t0) * (b.x1 - b.x0);
    g.strokeStyle = "#ffffff"; g.lineWidth = 1.5 * b.dpr;
    g.beginPath(); g.moveTo(x, b.y0 - 2 * b.dpr); g.lineTo(x, b.y1); g.stroke();
    if (!plot.spec.strip) {
      const i = frameIndex(t);
      for (const ser of plot.spec.series) {
        if (!ser.y || !finite(ser.y[i])) continue;
        g.fillStyle = ser.color;
        g.beginPath(); g.arc(x, plot.Y(ser.y[i]), 3 * b.dpr, 0, 2 * Math.PI); g.fill();
      }
    }
  }

  const ghost = data.ghost;
  const dist = [data.min_distance, data.sphere_min_distance];
  makePlot("lm-plot-distance", {
    label: "leg distance [m]",
    range: range(dist, [data.safety_distance, 0]),
    series: [{ y: data.min_distance, color: "#f0f0f0", label: "min_distance" },
             { y: data.sphere_min_distance, color: "#40d0ff", label: "recomputed", width: 1,
               dash: [3, 3] }],
    hlines: [{ y: data.safety_distance, color: "#ff5050", label: "d_s" }],
  });
  const zmpSpec = (axis) => {
    const band = axis === "x" ? data.support_x : data.support_y;
    const series = [{ y: data["zmp_ref_" + axis], color: "#20c050", label: "generator", width: 2 },
                    { y: data["zmp_" + axis], color: "#ff40ff", label: "multi-body" }];
    if (ghost && ghost["zmp_" + axis]) series.push({ y: ghost["zmp_" + axis], color: "#00e0e0",
                                                      label: "measured", width: 1 });
    return { label: `ZMP ${axis} [m] (band: support polygon)`, band,
             range: range([band[0], band[1]].concat(series.map((s) => s.y))), series };
  };
  makePlot("lm-plot-zmpx", zmpSpec("x"));
  makePlot("lm-plot-zmpy", zmpSpec("y"));
  makePlot("lm-plot-qp", { label: "QP status", strip: true });

  const head = document.getElementById("lm-head");
  head.innerHTML = "";
  const title = document.createElement("span");
  title.textContent = data.title + " ";
  const verdict = document.createElement("span");
  verdict.className = data.success ? "ok" : "fail";
  verdict.textContent = data.success ? "success" : ("failed: " + (data.failure || ""));
  head.appendChild(title); head.appendChild(verdict);
  head.title = head.textContent;
  if (ghost) {
    document.getElementById("lm-legend-ghost").hidden = false;
    document.getElementById("lm-ghost-toggle").hidden = false;
  }

  // --- controls ----------------------------------------------------------------------------
  const slider = document.getElementById("lm-slider");
  const timeLabel = document.getElementById("lm-time");
  const playButton = document.getElementById("lm-play");
  slider.min = String(t0); slider.max = String(tEnd); slider.step = "any";
  slider.addEventListener("input", () => { setPlaying(false); seek(parseFloat(slider.value)); });
  playButton.addEventListener("click", () => setPlaying(!playing));
  document.getElementById("lm-speed").addEventListener("change", (ev) => {
    speed = parseFloat(ev.target.value);
  });
  window.addEventListener("keydown", (ev) => {
    if (ev.code === "Space" && ev.target.tagName !== "INPUT") { setPlaying(!playing); ev.preventDefault(); }
  });
  function toggle(id, fn) {
    const box = document.getElementById(id);
    box.addEventListener("change", () => { fn(box.checked); viewer.set_dirty(); });
  }
  const layers = {
    robot: (v) => find("robot").set_property("visible", v),
    spheres: (v) => sphereNodes.forEach((n) => n.set_property("visible", v)),
    footprints: (v) => find("ground/footprints").set_property("visible", v),
    traces: (v) => ["ground/traces", "ground/swing", "markers"].forEach(
      (p) => find(p).set_property("visible", v)),
    ghost: (v) => { if (ghost) find("ghost").set_property("visible", v); },
  };
  for (const name of ["spheres", "footprints", "traces", "ghost"]) toggle("lm-show-" + name, layers[name]);
  function show(name, v) {
    layers[name](v);
    const box = document.getElementById("lm-show-" + name);
    if (box) box.checked = v;
    viewer.set_dirty();
  }
  const follow = document.getElementById("lm-follow");

  function setPlaying(p) {
    playing = p;
    playButton.textContent = p ? "pause" : "play";
    lastWall = null;
    endHold = 0;
  }

  function seek(t) {
    clock = Math.max(t0, Math.min(tEnd, t));
    animator.seek(clock - t0);
    const i = frameIndex(clock);
    colourSpheres(i);
    if (follow.checked) setTarget(lookTarget(i), true);
    slider.value = String(clock);
    timeLabel.textContent = clock.toFixed(3) + " s";
    for (const p of plots) drawCursor(p, clock);
    cursorTime = clock;
    viewer.set_dirty();
  }

  function layout() {
    const w = pane.clientWidth, h = pane.clientHeight;
    viewer.set_3d_pane_size(w, h);
    for (const p of plots) drawBackground(p);
    for (const p of plots) drawCursor(p, clock);
  }
  let lastSize = "";
  function tick(now) {
    const size = pane.clientWidth + "x" + pane.clientHeight + "@" + (window.devicePixelRatio || 1);
    if (size !== lastSize) { lastSize = size; layout(); }
    if (playing) {
      const dt = lastWall === null ? 0 : Math.min(0.1, (now - lastWall) / 1000);
      lastWall = now;
      if (clock >= tEnd) {
        endHold += dt;
        if (endHold > 1.0) { endHold = 0; seek(t0); }
      } else {
        seek(clock + dt * speed);
      }
    }
    requestAnimationFrame(tick);
  }
  window.addEventListener("resize", () => { lastSize = ""; });

  function worldPose(name) {
    const path = data.frames[name];
    if (!path) throw new Error("no frame " + name);
    const obj = find(path).object;
    viewer.scene.updateMatrixWorld(true);
    const inv = viewer.scene.matrixWorld.clone().invert();
    const m = inv.multiply(obj.matrixWorld).elements;  // column-major
    return [[m[0], m[4], m[8], m[12]], [m[1], m[5], m[9], m[13]],
            [m[2], m[6], m[10], m[14]], [m[3], m[7], m[11], m[15]]];
  }

  seek(t0);
  window.legmotionView = {
    frameTimes: T.slice(), t0, tEnd,
    seek, play: () => setPlaying(true), pause: () => setPlaying(false),
    playing: () => playing, setSpeed: (s) => { speed = s; }, time: () => clock,
    sceneTime: () => t0 + animator.actions.reduce((acc, a) => Math.max(acc, a.time), 0),
    cursorTime: () => cursorTime, sliderTime: () => parseFloat(slider.value),
    pose: worldPose, show, ready: true,
  };
  requestAnimationFrame(tick);
})();
