// The twbr animation viewer: the embedded scene drawn on a 2-D canvas with a perspective
// projection (the same as crates/twbr-anim/src/camera.rs) and the painter's algorithm.
"use strict";
(function () {
  const errors = [];
  function report(text) {
    errors.push(String(text));
    const el = document.getElementById("errors");
    el.textContent = errors.join("\n");
    document.body.setAttribute("data-errors", String(errors.length));
  }
  window.addEventListener("error", function (e) { report(e.message); });
  const consoleError = console.error.bind(console);
  console.error = function () {
    report(Array.prototype.join.call(arguments, " "));
    consoleError.apply(null, arguments);
  };
  document.body.setAttribute("data-errors", "0");

  const S = JSON.parse(document.getElementById("scene").textContent);
  const FOV = 0.7, AZIMUTH = -1.0, ELEVATION = 0.35, DISTANCE = 2.6;
  const canvas = document.getElementById("view");
  const ctx = canvas.getContext("2d");
  const frames = S.frames;
  const t0 = frames[0].t, t1 = frames[frames.length - 1].t;
  const cam = { az: AZIMUTH, el: ELEVATION, dist: DISTANCE * S.size };
  let t = t0, playing = true, speed = S.speed, last = null;

  const query = new URLSearchParams(window.location.search);
  if (query.has("t")) {
    const v = parseFloat(query.get("t"));
    if (isFinite(v)) { t = Math.min(Math.max(v, t0), t1); playing = false; }
  }

  function frameAt(time) {
    let lo = 0, hi = frames.length - 1;
    while (hi - lo > 1) {
      const mid = (lo + hi) >> 1;
      if (frames[mid].t < time) lo = mid; else hi = mid;
    }
    return time - frames[lo].t <= frames[hi].t - time ? lo : hi;
  }

  const sub = (a, b) => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
  const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
  const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
    a[0] * b[1] - a[1] * b[0]];
  const unit = (a) => { const n = Math.max(Math.sqrt(dot(a, a)), 1e-300);
    return [a[0] / n, a[1] / n, a[2] / n]; };

  function camera(target, w, h) {
    const ce = Math.cos(cam.el), se = Math.sin(cam.el);
    const eye = [target[0] + cam.dist * ce * Math.cos(cam.az),
      target[1] + cam.dist * ce * Math.sin(cam.az), target[2] + cam.dist * se];
    const forward = unit(sub(target, eye));
    const right = unit(cross(forward, [0, 0, 1]));
    const up = cross(right, forward);
    const focal = 0.5 * h / Math.tan(FOV / 2);
    const light = unit([-forward[0] + 0.3 * up[0], -forward[1] + 0.3 * up[1],
      -forward[2] + 0.3 * up[2] + 0.5]);
    return {
      project(p) {
        const d = sub(p, eye), z = dot(d, forward);
        if (z < 1e-6) return null;
        return [w / 2 + focal * dot(d, right) / z, h / 2 - focal * dot(d, up) / z, z];
      },
      shade(n) { return 0.45 + 0.55 * Math.abs(dot(unit(n), light)); },
    };
  }

  function centre(f) {
    const n = f.poses.length / 12, c = [0, 0, 0];
    for (let j = 0; j < n; j++) for (let i = 0; i < 3; i++) c[i] += f.poses[12 * j + i] / n;
    return c;
  }

  function normal(pts) {
    const n = [0, 0, 0];
    for (let i = 0; i < pts.length; i++) {
      const a = pts[i], b = pts[(i + 1) % pts.length];
      n[0] += (a[1] - b[1]) * (a[2] + b[2]);
      n[1] += (a[2] - b[2]) * (a[0] + b[0]);
      n[2] += (a[0] - b[0]) * (a[1] + b[1]);
    }
    return n;
  }

  function shadeColour(hex, k) {
    const c = [1, 3, 5].map((i) => Math.round(parseInt(hex.substr(i, 2), 16) * k));
    return "rgb(" + c.join(",") + ")";
  }

  const follow = document.getElementById("follow");
  const fixedTarget = centre(frames[0]);

  function draw() {
    const dpr = window.devicePixelRatio || 1;
    const w = canvas.clientWidth, h = canvas.clientHeight;
    if (canvas.width !== Math.round(w * dpr) || canvas.height !== Math.round(h * dpr)) {
      canvas.width = Math.round(w * dpr);
      canvas.height = Math.round(h * dpr);
    }
    ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    ctx.fillStyle = "#f4f4ef";
    ctx.fillRect(0, 0, w, h);
    const k = frameAt(t), f = frames[k];
    const target = follow.checked ? centre(f) : fixedTarget;
    const c = camera(target, w, h);

    // The ground grid round the target.
    const step = Math.pow(10, Math.round(Math.log10(S.size / 2)));
    const half = Math.ceil(2.5 * S.size / step) * step;
    const gx = Math.round(target[0] / step) * step, gy = Math.round(target[1] / step) * step;
    ctx.lineWidth = 1;
    ctx.strokeStyle = "#c9c9c0";
    ctx.beginPath();
    for (let s = -half; s <= half + 1e-9; s += step) {
      for (const [a, b] of [[[gx + s, gy - half], [gx + s, gy + half]],
        [[gx - half, gy + s], [gx + half, gy + s]]]) {
        const p = c.project([a[0], a[1], S.ground]), q = c.project([b[0], b[1], S.ground]);
        if (p && q) { ctx.moveTo(p[0], p[1]); ctx.lineTo(q[0], q[1]); }
      }
    }
    ctx.stroke();

    // The trail up to this frame.
    const nTrail = f.trail.length / 3;
    ctx.strokeStyle = "#d04040";
    ctx.lineWidth = 1.5;
    for (let i = 0; i < nTrail; i++) {
      ctx.beginPath();
      let started = false;
      for (let j = 0; j <= k; j++) {
        const tr = frames[j].trail;
        const p = c.project([tr[3 * i], tr[3 * i + 1], tr[3 * i + 2]]);
        if (!p) { started = false; continue; }
        if (started) ctx.lineTo(p[0], p[1]); else { ctx.moveTo(p[0], p[1]); started = true; }
      }
      ctx.stroke();
    }

    // The bodies' faces, far to near.
    const polys = [];
    S.bodies.forEach(function (b, j) {
      const P = f.poses.slice(12 * j, 12 * j + 12);
      const world = [];
      for (let v = 0; v < b.vertices.length; v += 3) {
        const x = b.vertices[v], y = b.vertices[v + 1], z = b.vertices[v + 2];
        world.push([P[0] + P[3] * x + P[4] * y + P[5] * z,
          P[1] + P[6] * x + P[7] * y + P[8] * z,
          P[2] + P[9] * x + P[10] * y + P[11] * z]);
      }
      for (const face of b.faces) {
        const pts = face.slice(1).map((i) => world[i]);
        const scr = pts.map((p) => c.project(p));
        if (scr.some((p) => p === null)) continue;
        const depth = scr.reduce((s, p) => s + p[2], 0) / scr.length;
        polys.push({ scr, depth, colour: shadeColour(face[0], c.shade(normal(pts))) });
      }
    });
    polys.sort((a, b) => b.depth - a.depth);
    ctx.lineWidth = 0.5;
    for (const p of polys) {
      ctx.beginPath();
      ctx.moveTo(p.scr[0][0], p.scr[0][1]);
      for (let i = 1; i < p.scr.length; i++) ctx.lineTo(p.scr[i][0], p.scr[i][1]);
      ctx.closePath();
      ctx.fillStyle = p.colour;
      ctx.strokeStyle = p.colour;
      ctx.fill();
      ctx.stroke();
    }

    // The contact points.
    ctx.fillStyle = "#e02020";
    for (let i = 0; i < f.contacts.length; i += 3) {
      const p = c.project([f.contacts[i], f.contacts[i + 1], f.contacts[i + 2]]);
      if (p) { ctx.beginPath(); ctx.arc(p[0], p[1], 3.5, 0, 2 * Math.PI); ctx.fill(); }
    }
    panel(f);
  }

  const cells = [];
  function buildPanel() {
    document.getElementById("model").textContent = S.model;
    document.getElementById("title").textContent = S.title;
    document.getElementById("source").textContent = "from " + S.source;
    document.getElementById("warnings").textContent = S.warnings.join("\n");
    const table = document.getElementById("values");
    S.columns.forEach(function (name) {
      const row = table.insertRow();
      row.insertCell().textContent = name;
      const v = row.insertCell();
      v.className = "v";
      cells.push(v);
    });
    const scrub = document.getElementById("scrub");
    scrub.min = String(t0);
    scrub.max = String(t1);
    const sel = document.getElementById("speed");
    if (![].some.call(sel.options, (o) => Number(o.value) === speed)) {
      const o = document.createElement("option");
      o.textContent = String(speed);
      sel.appendChild(o);
    }
    sel.value = String(speed);
  }

  function panel(f) {
    document.getElementById("time").textContent = "t = " + f.t.toFixed(3) + " s";
    f.values.forEach(function (v, i) { cells[i].textContent = v.toPrecision(6); });
    document.getElementById("scrub").value = String(t);
    document.getElementById("play").textContent = playing ? "Pause" : "Play";
  }

  function tick(now) {
    if (playing && last !== null) {
      t += (now - last) / 1000 * speed;
      if (t > t1) t = t0 + (t - t1) % Math.max(t1 - t0, 1e-9);
    }
    last = now;
    draw();
    window.requestAnimationFrame(tick);
  }

  buildPanel();
  document.getElementById("play").addEventListener("click", function () {
    playing = !playing;
    if (playing && t >= t1) t = t0;
  });
  document.getElementById("scrub").addEventListener("input", function (e) {
    t = Number(e.target.value);
    playing = false;
  });
  document.getElementById("speed").addEventListener("change", function (e) {
    speed = Number(e.target.value);
  });
  document.getElementById("reset").addEventListener("click", function () {
    cam.az = AZIMUTH; cam.el = ELEVATION; cam.dist = DISTANCE * S.size;
  });
  let drag = null;
  canvas.addEventListener("pointerdown", function (e) {
    drag = [e.clientX, e.clientY];
    canvas.setPointerCapture(e.pointerId);
  });
  canvas.addEventListener("pointermove", function (e) {
    if (!drag) return;
    cam.az -= (e.clientX - drag[0]) * 0.01;
    cam.el = Math.min(1.5, Math.max(-0.2, cam.el + (e.clientY - drag[1]) * 0.01));
    drag = [e.clientX, e.clientY];
  });
  canvas.addEventListener("pointerup", function () { drag = null; });
  canvas.addEventListener("wheel", function (e) {
    e.preventDefault();
    cam.dist *= Math.exp(e.deltaY * 0.001);
  }, { passive: false });
  draw();
  document.body.setAttribute("data-status", "drawn");
  window.requestAnimationFrame(tick);
})();
