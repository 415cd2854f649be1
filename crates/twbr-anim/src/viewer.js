// The twbr animation viewer: the embedded scene drawn by WebGL through three.js (inlined
// before this script as the global THREE, crates/twbr-anim/vendor/three-0.187.0/), with a
// depth buffer, so that overlapping and interpenetrating bodies are drawn in the right
// order at every pixel. The camera is the same perspective orbit as
// crates/twbr-anim/src/camera.rs (the GIF's): a point projects to the same pixel in both.
"use strict";
(function () {
  const errors = [];
  function report(text) {
    errors.push(String(text));
    const el = document.getElementById("errors");
    el.textContent = errors.join("\n");
    el.hidden = false;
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
  const BACKGROUND = "#f4f4ef", GRID = "#c9c9c0", TRAIL = "#d04040", CONTACT = "#e02020";
  const canvas = document.getElementById("view");
  const frames = S.frames;
  const t0 = frames[0].t, t1 = frames[frames.length - 1].t;
  const cam = { az: AZIMUTH, el: ELEVATION, dist: DISTANCE * S.size };
  let t = t0, playing = true, speed = S.speed, last = null, dirty = true;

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

  function centre(f) {
    const n = f.poses.length / 12, c = [0, 0, 0];
    for (let j = 0; j < n; j++) for (let i = 0; i < 3; i++) c[i] += f.poses[12 * j + i] / n;
    return c;
  }

  // Newell's normal of a polygon (either orientation: the faces are lit on both sides).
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

  let renderer;
  try {
    renderer = new THREE.WebGLRenderer({ canvas: canvas, antialias: true });
  } catch (e) {
    report("this page draws with WebGL, which this browser does not give it: " + e.message);
    document.body.setAttribute("data-status", "no-webgl");
    return;
  }
  renderer.setClearColor(new THREE.Color(BACKGROUND), 1);
  const scene = new THREE.Scene();
  const camera = new THREE.PerspectiveCamera(FOV * 180 / Math.PI, 1, 1, 2);
  camera.up.set(0, 0, 1);

  // Lighting: a soft ambient term and a light from above the camera (the GIF's), both
  // sides of every face lit alike. Intensities in three.js's physical units (× π).
  scene.add(new THREE.AmbientLight(0xffffff, 0.5 * Math.PI));
  const sun = new THREE.DirectionalLight(0xffffff, 0.62 * Math.PI);
  scene.add(sun);

  // The bodies: one mesh each, flat faces (one normal per face), the face colours as
  // vertex colours, placed by a matrix from the frame's pose.
  const colour = new THREE.Color();
  const bodies = S.bodies.map(function (b) {
    const v = b.vertices, pos = [], nor = [], col = [];
    for (const face of b.faces) {
      const idx = face.slice(1);
      const pts = idx.map((i) => [v[3 * i], v[3 * i + 1], v[3 * i + 2]]);
      const n = normal(pts), len = Math.hypot(n[0], n[1], n[2]) || 1;
      colour.set(face[0]);
      for (let k = 1; k + 1 < pts.length; k++) {
        for (const p of [pts[0], pts[k], pts[k + 1]]) {
          pos.push(p[0], p[1], p[2]);
          nor.push(n[0] / len, n[1] / len, n[2] / len);
          col.push(colour.r, colour.g, colour.b);
        }
      }
    }
    const g = new THREE.BufferGeometry();
    g.setAttribute("position", new THREE.Float32BufferAttribute(pos, 3));
    g.setAttribute("normal", new THREE.Float32BufferAttribute(nor, 3));
    g.setAttribute("color", new THREE.Float32BufferAttribute(col, 3));
    const m = new THREE.Mesh(g, new THREE.MeshLambertMaterial({
      vertexColors: true, side: THREE.DoubleSide,
    }));
    m.matrixAutoUpdate = false;
    scene.add(m);
    return m;
  });

  // The ground grid: lines every `step` over ±half, moved under the target.
  const step = Math.pow(10, Math.round(Math.log10(S.size / 2)));
  const half = Math.ceil(2.5 * S.size / step) * step;
  const grid = (function () {
    const pos = [], n = Math.round(2 * half / step);
    for (let i = 0; i <= n; i++) {
      const s = -half + i * step;
      pos.push(s, -half, 0, s, half, 0, -half, s, 0, half, s, 0);
    }
    const g = new THREE.BufferGeometry();
    g.setAttribute("position", new THREE.Float32BufferAttribute(pos, 3));
    const l = new THREE.LineSegments(g, new THREE.LineBasicMaterial({ color: GRID }));
    scene.add(l);
    return l;
  })();

  // The trail: one line per trail point through every frame, drawn up to the frame shown.
  const nTrail = frames[0].trail.length / 3;
  const trails = [];
  for (let i = 0; i < nTrail; i++) {
    const pos = [];
    for (const f of frames) pos.push(f.trail[3 * i], f.trail[3 * i + 1], f.trail[3 * i + 2]);
    const g = new THREE.BufferGeometry();
    g.setAttribute("position", new THREE.Float32BufferAttribute(pos, 3));
    const l = new THREE.Line(g, new THREE.LineBasicMaterial({ color: TRAIL }));
    l.frustumCulled = false;
    scene.add(l);
    trails.push(l);
  }

  // The contact points: round dots of 7 px, over everything (as markers, not bodies).
  const nContacts = frames[0].contacts.length / 3;
  const dots = (function () {
    const g = new THREE.BufferGeometry();
    g.setAttribute("position", new THREE.Float32BufferAttribute(new Array(3 * nContacts).fill(0), 3));
    // A raw shader writes its colour as it is: the sRGB bytes of CONTACT.
    const c = [1, 3, 5].map((i) => parseInt(CONTACT.substr(i, 2), 16) / 255);
    const m = new THREE.ShaderMaterial({
      uniforms: { size: { value: 7 }, colour: { value: c } },
      vertexShader: "uniform float size;\n" +
        "void main() { gl_Position = projectionMatrix * modelViewMatrix * vec4(position, 1.0);\n" +
        "  gl_PointSize = size; }",
      fragmentShader: "uniform vec3 colour;\n" +
        "void main() { vec2 d = gl_PointCoord - 0.5; if (dot(d, d) > 0.25) discard;\n" +
        "  gl_FragColor = vec4(colour, 1.0); }",
      depthTest: false,
      depthWrite: false,
    });
    const p = new THREE.Points(g, m);
    p.frustumCulled = false;
    p.renderOrder = 1;
    scene.add(p);
    return p;
  })();

  const follow = document.getElementById("follow");
  const fixedTarget = centre(frames[0]);

  function draw() {
    const dpr = window.devicePixelRatio || 1;
    const w = canvas.clientWidth, h = canvas.clientHeight;
    if (canvas.width !== Math.round(w * dpr) || canvas.height !== Math.round(h * dpr)) {
      renderer.setPixelRatio(dpr);
      renderer.setSize(w, h, false);
    }
    const k = frameAt(t), f = frames[k];
    const target = follow.checked ? centre(f) : fixedTarget;

    // The camera: the orbit of camera.rs, Z up.
    const ce = Math.cos(cam.el), se = Math.sin(cam.el);
    const off = [cam.dist * ce * Math.cos(cam.az), cam.dist * ce * Math.sin(cam.az),
      cam.dist * se];
    camera.position.set(target[0] + off[0], target[1] + off[1], target[2] + off[2]);
    camera.lookAt(target[0], target[1], target[2]);
    camera.aspect = w / Math.max(h, 1);
    camera.near = 0.01 * cam.dist;
    camera.far = 10 * cam.dist + 100 * S.size;
    camera.updateProjectionMatrix();
    camera.updateMatrixWorld();
    // The light: from behind the camera, a little above it, and from above.
    const e = camera.matrixWorld.elements;
    const back = [e[8], e[9], e[10]], up = [e[4], e[5], e[6]];
    sun.position.set(back[0] + 0.3 * up[0], back[1] + 0.3 * up[1], back[2] + 0.3 * up[2] + 0.5);

    bodies.forEach(function (m, j) {
      const P = f.poses, o = 12 * j;
      m.matrix.set(P[o + 3], P[o + 4], P[o + 5], P[o],
        P[o + 6], P[o + 7], P[o + 8], P[o + 1],
        P[o + 9], P[o + 10], P[o + 11], P[o + 2],
        0, 0, 0, 1);
      m.matrixWorldNeedsUpdate = true;
    });
    grid.position.set(Math.round(target[0] / step) * step, Math.round(target[1] / step) * step,
      S.ground);
    for (const l of trails) l.geometry.setDrawRange(0, k + 1);
    const attr = dots.geometry.getAttribute("position");
    for (let i = 0; i < 3 * nContacts; i++) attr.array[i] = f.contacts[i];
    attr.needsUpdate = true;
    dots.material.uniforms.size.value = 7 * dpr;

    renderer.render(scene, camera);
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

  // Drawn when something changed: while playing, after an input, on a resize.
  function tick(now) {
    if (playing && last !== null) {
      t += (now - last) / 1000 * speed;
      if (t > t1) t = t0 + (t - t1) % Math.max(t1 - t0, 1e-9);
      dirty = true;
    }
    last = now;
    const dpr = window.devicePixelRatio || 1;
    if (canvas.width !== Math.round(canvas.clientWidth * dpr) ||
      canvas.height !== Math.round(canvas.clientHeight * dpr)) dirty = true;
    if (dirty) { dirty = false; draw(); }
    window.requestAnimationFrame(tick);
  }
  const changed = function () { dirty = true; };

  buildPanel();
  document.getElementById("play").addEventListener("click", function () {
    playing = !playing;
    if (playing && t >= t1) t = t0;
    last = null; // time runs from the next frame on, not from the last frame drawn
    changed();
  });
  document.getElementById("scrub").addEventListener("input", function (e) {
    t = Number(e.target.value);
    playing = false;
    changed();
  });
  document.getElementById("speed").addEventListener("change", function (e) {
    speed = Number(e.target.value);
  });
  follow.addEventListener("change", changed);
  document.getElementById("reset").addEventListener("click", function () {
    cam.az = AZIMUTH; cam.el = ELEVATION; cam.dist = DISTANCE * S.size;
    changed();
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
    changed();
  });
  canvas.addEventListener("pointerup", function () { drag = null; });
  canvas.addEventListener("wheel", function (e) {
    e.preventDefault();
    cam.dist *= Math.exp(e.deltaY * 0.001);
    changed();
  }, { passive: false });
  draw();
  dirty = false;
  document.body.setAttribute("data-status", "drawn");
  window.requestAnimationFrame(tick);
})();
