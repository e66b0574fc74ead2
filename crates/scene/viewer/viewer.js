// modik viewer: draws the scene JSON embedded in this page with WebGL 2.
//
// Rules this file keeps: no network (the page's Content-Security-Policy forbids it anyway),
// every text from the data is set as text (textContent), never parsed as markup, and the page reports
// what it drew in #status (tests read it).
'use strict';
(function () {
  const statusEl = document.getElementById('status');
  const errors = [];
  const stats = { firstFrameMs: null, drawnLinks: 0, drawnSolutions: 0 };

  function fail(message) {
    errors.push(String(message));
    writeStatus();
  }
  window.addEventListener('error', (e) => fail(e.message));

  // ---- DOM helpers: text only --------------------------------------------------------
  function el(tag, text, cls) {
    const e = document.createElement(tag);
    if (text !== undefined && text !== null) e.textContent = String(text);
    if (cls) e.className = cls;
    return e;
  }
  function section(title) {
    const s = el('section');
    s.appendChild(el('h2', title));
    document.getElementById('panels').appendChild(s);
    return s;
  }
  function fmt(v, digits) {
    if (v === null || v === undefined || !Number.isFinite(v)) return '–';
    return v.toFixed(digits);
  }

  // ---- data ---------------------------------------------------------------------------
  function decode(text, Type) {
    const bin = atob(text);
    const bytes = new Uint8Array(bin.length);
    for (let i = 0; i < bin.length; i++) bytes[i] = bin.charCodeAt(i);
    return new Type(bytes.buffer);
  }
  const scene = JSON.parse(document.getElementById('scene').textContent);
  const shaders = JSON.parse(document.getElementById('shaders').textContent);

  // ---- 4×4 column-major matrices (Float64Array) ----------------------------------------
  function identity() {
    const m = new Float64Array(16);
    m[0] = m[5] = m[10] = m[15] = 1;
    return m;
  }
  function mul(a, b) {
    const o = new Float64Array(16);
    for (let c = 0; c < 4; c++) {
      for (let r = 0; r < 4; r++) {
        let s = 0;
        for (let k = 0; k < 4; k++) s += a[k * 4 + r] * b[c * 4 + k];
        o[c * 4 + r] = s;
      }
    }
    return o;
  }
  // [x, y, z, qx, qy, qz, qw] → matrix
  function fromPose(p) {
    const [x, y, z, qx, qy, qz, qw] = p;
    const m = identity();
    m[0] = 1 - 2 * (qy * qy + qz * qz);
    m[1] = 2 * (qx * qy + qz * qw);
    m[2] = 2 * (qx * qz - qy * qw);
    m[4] = 2 * (qx * qy - qz * qw);
    m[5] = 1 - 2 * (qx * qx + qz * qz);
    m[6] = 2 * (qy * qz + qx * qw);
    m[8] = 2 * (qx * qz + qy * qw);
    m[9] = 2 * (qy * qz - qx * qw);
    m[10] = 1 - 2 * (qx * qx + qy * qy);
    m[12] = x;
    m[13] = y;
    m[14] = z;
    return m;
  }
  function scaled(m, s) {
    const o = Float64Array.from(m);
    for (let c = 0; c < 3; c++) for (let r = 0; r < 3; r++) o[c * 4 + r] *= s[c];
    return o;
  }
  // rotation by angle about a unit axis, or translation along it
  function motion(joint, q) {
    const [ax, ay, az] = joint.axis;
    if (joint.kind === 'prismatic') return fromPose([ax * q, ay * q, az * q, 0, 0, 0, 1]);
    const s = Math.sin(q / 2);
    return fromPose([0, 0, 0, ax * s, ay * s, az * s, Math.cos(q / 2)]);
  }
  // FK of every link: frame i = frame i-1 · origin i · motion(q i), link = frame · offset
  function linkPoses(robot, q) {
    const frames = [];
    let t = identity();
    robot.joints.forEach((j, i) => {
      t = mul(mul(t, fromPose(j.origin)), motion(j, q[i]));
      frames.push(t);
    });
    const links = robot.links.map((l) =>
      mul(l.segment === null ? identity() : frames[l.segment], fromPose(l.offset)));
    const tip = mul(frames.length ? frames[frames.length - 1] : identity(), fromPose(robot.tip_offset));
    return { links, tip };
  }
  function perspective(fovy, aspect, near, far) {
    const f = 1 / Math.tan(fovy / 2);
    const m = new Float64Array(16);
    m[0] = f / aspect;
    m[5] = f;
    m[10] = (far + near) / (near - far);
    m[11] = -1;
    m[14] = (2 * far * near) / (near - far);
    return m;
  }
  function lookAt(eye, at, up) {
    const sub = (a, b) => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
    const norm = (v) => { const l = Math.hypot(v[0], v[1], v[2]) || 1; return [v[0] / l, v[1] / l, v[2] / l]; };
    const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
    const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    const f = norm(sub(at, eye));
    const s = norm(cross(f, up));
    const u = cross(s, f);
    const m = identity();
    m[0] = s[0]; m[4] = s[1]; m[8] = s[2];
    m[1] = u[0]; m[5] = u[1]; m[9] = u[2];
    m[2] = -f[0]; m[6] = -f[1]; m[10] = -f[2];
    m[12] = -dot(s, eye); m[13] = -dot(u, eye); m[14] = dot(f, eye);
    return m;
  }

  // ---- WebGL --------------------------------------------------------------------------
  const canvas = document.getElementById('view');
  const gl = canvas.getContext('webgl2', { antialias: true, preserveDrawingBuffer: true });
  if (!gl) {
    fail('WebGL 2 is not available in this browser');
    return;
  }
  function program(vs, fs) {
    const p = gl.createProgram();
    for (const [type, src] of [[gl.VERTEX_SHADER, vs], [gl.FRAGMENT_SHADER, fs]]) {
      const s = gl.createShader(type);
      gl.shaderSource(s, src);
      gl.compileShader(s);
      if (!gl.getShaderParameter(s, gl.COMPILE_STATUS)) throw new Error('shader: ' + gl.getShaderInfoLog(s));
      gl.attachShader(p, s);
    }
    gl.linkProgram(p);
    if (!gl.getProgramParameter(p, gl.LINK_STATUS)) throw new Error('link: ' + gl.getProgramInfoLog(p));
    const u = {};
    const n = gl.getProgramParameter(p, gl.ACTIVE_UNIFORMS);
    for (let i = 0; i < n; i++) {
      const name = gl.getActiveUniform(p, i).name;
      u[name] = gl.getUniformLocation(p, name);
    }
    return { p, u };
  }
  const meshProg = program(shaders.mesh_vert, shaders.mesh_frag);
  const lineProg = program(shaders.line_vert, shaders.line_frag);

  const gpuMeshes = scene.meshes.map((m) => {
    const vao = gl.createVertexArray();
    gl.bindVertexArray(vao);
    const vb = gl.createBuffer();
    gl.bindBuffer(gl.ARRAY_BUFFER, vb);
    gl.bufferData(gl.ARRAY_BUFFER, decode(m.positions, Float32Array), gl.STATIC_DRAW);
    const loc = gl.getAttribLocation(meshProg.p, 'aPos');
    gl.enableVertexAttribArray(loc);
    gl.vertexAttribPointer(loc, 3, gl.FLOAT, false, 0, 0);
    const ib = gl.createBuffer();
    const idx = decode(m.indices, Uint32Array);
    gl.bindBuffer(gl.ELEMENT_ARRAY_BUFFER, ib);
    gl.bufferData(gl.ELEMENT_ARRAY_BUFFER, idx, gl.STATIC_DRAW);
    gl.bindVertexArray(null);
    return { vao, count: idx.length };
  });

  function lineBuffer(data) {
    const vao = gl.createVertexArray();
    gl.bindVertexArray(vao);
    const b = gl.createBuffer();
    gl.bindBuffer(gl.ARRAY_BUFFER, b);
    gl.bufferData(gl.ARRAY_BUFFER, new Float32Array(data), gl.STATIC_DRAW);
    const pos = gl.getAttribLocation(lineProg.p, 'aPos');
    const col = gl.getAttribLocation(lineProg.p, 'aColor');
    gl.enableVertexAttribArray(pos);
    gl.vertexAttribPointer(pos, 3, gl.FLOAT, false, 24, 0);
    gl.enableVertexAttribArray(col);
    gl.vertexAttribPointer(col, 3, gl.FLOAT, false, 24, 12);
    gl.bindVertexArray(null);
    return { vao, b, count: data.length / 6 };
  }

  // the size of everything: each robot's reach from its joint offsets
  function reach(robot) {
    let r = Math.hypot(robot.tip_offset[0], robot.tip_offset[1], robot.tip_offset[2]);
    for (const j of robot.joints) r += Math.hypot(j.origin[0], j.origin[1], j.origin[2]);
    for (const j of robot.joints) if (j.kind === 'prismatic') r += Math.max(Math.abs(j.lower), Math.abs(j.upper));
    return Math.max(r, 0.2);
  }
  const size = Math.max(0.2, ...scene.robots.map(reach));

  function gridLines() {
    const step = size > 3 ? 0.5 : size > 0.8 ? 0.1 : 0.05;
    const n = Math.ceil((1.2 * size) / step);
    const d = [];
    for (let i = -n; i <= n; i++) {
      const c = i === 0 ? 0.55 : i % 10 === 0 ? 0.68 : 0.82;
      d.push(i * step, -n * step, 0, c, c, c, i * step, n * step, 0, c, c, c);
      d.push(-n * step, i * step, 0, c, c, c, n * step, i * step, 0, c, c, c);
    }
    return d;
  }
  function axes(m, len) {
    const o = [m[12], m[13], m[14]];
    const d = [];
    for (let k = 0; k < 3; k++) {
      // x red, y green, z blue, muted so that only colliding links are pure red
      const c = [[0.85, 0.3, 0.25], [0.2, 0.7, 0.25], [0.2, 0.35, 0.9]][k];
      d.push(...o, ...c, o[0] + len * m[k * 4], o[1] + len * m[k * 4 + 1], o[2] + len * m[k * 4 + 2], ...c);
    }
    return d;
  }
  const grid = lineBuffer(gridLines());
  let overlay = lineBuffer([]);

  // ---- camera -------------------------------------------------------------------------
  const cam = { target: [0, 0, 0.3 * size], dist: 1.9 * size, az: 0.8, el: 0.42 };
  function viewMatrix() {
    const ce = Math.cos(cam.el);
    const eye = [
      cam.target[0] + cam.dist * ce * Math.cos(cam.az),
      cam.target[1] + cam.dist * ce * Math.sin(cam.az),
      cam.target[2] + cam.dist * Math.sin(cam.el),
    ];
    return lookAt(eye, cam.target, [0, 0, 1]);
  }
  let drag = null;
  canvas.addEventListener('contextmenu', (e) => e.preventDefault());
  canvas.addEventListener('pointerdown', (e) => {
    drag = { x: e.clientX, y: e.clientY, pan: e.button === 2 || e.shiftKey };
    canvas.setPointerCapture(e.pointerId);
  });
  canvas.addEventListener('pointerup', () => { drag = null; });
  canvas.addEventListener('pointermove', (e) => {
    if (!drag) return;
    const dx = e.clientX - drag.x;
    const dy = e.clientY - drag.y;
    drag.x = e.clientX;
    drag.y = e.clientY;
    if (drag.pan) {
      const v = viewMatrix();
      const k = cam.dist / canvas.clientHeight;
      for (let i = 0; i < 3; i++) cam.target[i] += k * (-dx * v[i * 4] + dy * v[i * 4 + 1]);
    } else {
      cam.az -= dx * 0.008;
      cam.el = Math.max(-1.55, Math.min(1.55, cam.el + dy * 0.008));
    }
    redraw();
  });
  canvas.addEventListener('wheel', (e) => {
    e.preventDefault();
    cam.dist *= Math.exp(e.deltaY * 0.001);
    cam.dist = Math.max(0.02 * size, Math.min(50 * size, cam.dist));
    redraw();
  }, { passive: false });

  // ---- state and what is shown --------------------------------------------------------
  const state = { target: 0, solution: 0, ghosts: false, path: 0, time: 0, playing: false, kc: null, point: 0, family: null };
  (function readHash() {
    for (const part of location.hash.replace(/^#/, '').split('&')) {
      const [k, v] = part.split('=');
      const n = Number(v);
      if (k === 'target' && Number.isInteger(n)) state.target = n;
      if (k === 'solution' && Number.isInteger(n)) state.solution = n;
      if (k === 'ghosts') state.ghosts = v === '1';
      if (k === 'path' && Number.isInteger(n)) state.path = n;
      if (k === 't' && Number.isFinite(n)) state.time = n;
      if (k === 'kc' && Number.isInteger(n)) state.kc = n;
      if (k === 'point' && Number.isInteger(n)) state.point = n;
      if (k === 'family' && Number.isInteger(n)) state.family = n;
    }
  })();
  const targets = scene.targets;
  state.target = Math.min(Math.max(0, state.target), Math.max(0, targets.length - 1));

  function currentTarget() { return targets[state.target] || null; }
  // what the robot shows: a plan sample, or the selected solution
  // the plan path shown, when the page shows a plan (and no target)
  function planPath() {
    const plan = scene.plan;
    if (!plan || !plan.paths.length || currentTarget()) return null;
    return plan.paths[Math.min(state.path, plan.paths.length - 1)];
  }
  function shown() {
    const path = planPath();
    if (path) return { robot: scene.robots[scene.plan.robot], q: planQ(path, state.time), collision: null };
    const t = currentTarget();
    if (!t || !t.solutions.length) {
      const robot = scene.robots[t ? t.robot : 0];
      return robot ? { robot, q: robot.joints.map(() => 0), collision: null, none: true } : null;
    }
    const s = t.solutions[Math.min(state.solution, t.solutions.length - 1)];
    return { robot: scene.robots[t.robot], q: s.q, collision: s.collision };
  }
  // the families of a target as the curves of its elbow (computed by modik), loops closed
  function familyCurves(t) {
    if (!t || !t.families) return [];
    return t.families.map((f, i) => ({
      points: f.kind === 'loop' && f.curve.length > 2 ? [...f.curve, f.curve[0]] : f.curve,
      selected: i === state.family,
    }));
  }
  // the solution range the slider walks: the selected family's samples, else every solution
  function scrubRange(t) {
    const f = t.families && state.family !== null ? t.families[state.family] : null;
    return f ? [f.first, f.first + f.samples - 1] : [0, t.solutions.length - 1];
  }
  function planQ(path, time) {
    const ts = path.time;
    if (!ts.length) return [];
    if (time <= ts[0]) return path.q[0];
    for (let i = 1; i < ts.length; i++) {
      if (time <= ts[i]) {
        const u = ts[i] > ts[i - 1] ? (time - ts[i - 1]) / (ts[i] - ts[i - 1]) : 1;
        return path.q[i].map((v, k) => path.q[i - 1][k] + u * (v - path.q[i - 1][k]));
      }
    }
    return path.q[ts.length - 1];
  }

  const RED = [0.95, 0.06, 0.06, 1];
  const CONTACT = [1.0, 0.85, 0.0, 1];
  function drawMesh(meshIndex, model, color, view) {
    const g = gpuMeshes[meshIndex];
    gl.uniformMatrix4fv(meshProg.u.uModel, false, new Float32Array(model));
    gl.uniform4fv(meshProg.u.uColor, color);
    gl.bindVertexArray(g.vao);
    gl.drawElements(gl.TRIANGLES, g.count, gl.UNSIGNED_INT, 0);
  }
  function drawRobot(robot, q, collision, alpha) {
    const { links } = linkPoses(robot, q);
    const red = new Set();
    if (collision) for (const c of collision) { red.add(c.a); if (!c.obstacle) red.add(c.b); }
    let drawn = 0;
    robot.links.forEach((l, i) => {
      if (!l.visuals.length) return;
      drawn++;
      for (const v of l.visuals) {
        const base = red.has(l.name) ? RED : v.color;
        const color = [base[0], base[1], base[2], alpha * base[3]];
        drawMesh(v.mesh, scaled(mul(links[i], fromPose(v.pose)), v.scale), color);
      }
    });
    return drawn;
  }

  function redraw() {
    if (!redraw.pending) {
      redraw.pending = true;
      requestAnimationFrame(frame);
    }
  }
  function frame() {
    redraw.pending = false;
    try {
      render();
    } catch (e) {
      fail(e && e.message ? e.message : e);
    }
  }
  function render() {
    const dpr = window.devicePixelRatio || 1;
    const w = Math.max(1, Math.round(canvas.clientWidth * dpr));
    const h = Math.max(1, Math.round(canvas.clientHeight * dpr));
    if (canvas.width !== w || canvas.height !== h) {
      canvas.width = w;
      canvas.height = h;
    }
    gl.viewport(0, 0, w, h);
    gl.clearColor(0.96, 0.965, 0.975, 1);
    gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
    gl.enable(gl.DEPTH_TEST);
    const view = viewMatrix();
    const proj = perspective(0.8, w / h, 0.01 * size, 100 * size);

    // lines: grid, base frame, target frame, contact segments
    const s = shown();
    const t = currentTarget();
    const lines = axes(identity(), 0.25 * size);
    if (t && t.pose && t.axis) {
      // an axis target: the line the tool axis must lie on, through the target point
      const [x, y, z] = t.pose, [a, b, c] = t.axis, l = 0.2 * size, col = [0.2, 0.35, 0.9];
      lines.push(x - l * a, y - l * b, z - l * c, ...col, x + l * a, y + l * b, z + l * c, ...col);
    } else if (t && t.pose) lines.push(...axes(fromPose(t.pose), 0.15 * size));
    if (s) lines.push(...axes(linkPoses(s.robot, s.q).tip, 0.08 * size));
    if (s && s.collision) {
      for (const c of s.collision) lines.push(...c.on_a, 1, 0.85, 0, ...c.on_b, 1, 0.85, 0);
    }
    // self-motion families: the elbow's way along each family, the selected one brighter
    for (const f of familyCurves(t)) {
      const c = f.selected ? [0.05, 0.55, 0.2] : [0.55, 0.75, 0.6];
      for (let i = 1; i < f.points.length; i++) lines.push(...f.points[i - 1], ...c, ...f.points[i], ...c);
    }
    const path = planPath();
    if (path) {
      // the tip's way along the whole path, once per path
      if (!path.tipTrace) path.tipTrace = path.q.map((q) => linkPoses(scene.robots[scene.plan.robot], q).tip);
      for (let i = 1; i < path.tipTrace.length; i++) {
        const a = path.tipTrace[i - 1];
        const b = path.tipTrace[i];
        lines.push(a[12], a[13], a[14], 0.45, 0.3, 0.7, b[12], b[13], b[14], 0.45, 0.3, 0.7);
      }
    }
    gl.deleteBuffer(overlay.b);
    gl.deleteVertexArray(overlay.vao);
    overlay = lineBuffer(lines);
    gl.useProgram(lineProg.p);
    gl.uniformMatrix4fv(lineProg.u.uView, false, new Float32Array(view));
    gl.uniformMatrix4fv(lineProg.u.uProj, false, new Float32Array(proj));
    for (const b of [grid, overlay]) {
      gl.bindVertexArray(b.vao);
      gl.drawArrays(gl.LINES, 0, b.count);
    }

    gl.useProgram(meshProg.p);
    gl.uniformMatrix4fv(meshProg.u.uView, false, new Float32Array(view));
    gl.uniformMatrix4fv(meshProg.u.uProj, false, new Float32Array(proj));
    for (const o of scene.obstacles) {
      const v = o.visual;
      drawMesh(v.mesh, scaled(fromPose(v.pose), v.scale), [v.color[0], v.color[1], v.color[2], 0.85]);
    }
    stats.drawnLinks = 0;
    stats.drawnSolutions = 0;
    if (s) {
      stats.drawnLinks = drawRobot(s.robot, s.q, s.collision, 1);
      stats.drawnSolutions = s.none ? 0 : 1;
      if (s.collision) {
        const r = 0.012 * size;
        for (const c of s.collision) {
          for (const p of [c.on_a, c.on_b]) {
            drawMesh(2, scaled(fromPose([p[0], p[1], p[2], 0, 0, 0, 1]), [r, r, r]), CONTACT);
          }
        }
      }
      stats.tip = linkPoses(s.robot, s.q).tip;
    }
    // ghosts last, translucent, without writing depth
    if (state.ghosts && t && !scene.plan) {
      gl.enable(gl.BLEND);
      gl.blendFunc(gl.SRC_ALPHA, gl.ONE_MINUS_SRC_ALPHA);
      gl.depthMask(false);
      t.solutions.forEach((sol, i) => {
        if (i === state.solution) return;
        drawRobot(scene.robots[t.robot], sol.q, null, 0.22);
        stats.drawnSolutions++;
      });
      gl.depthMask(true);
      gl.disable(gl.BLEND);
    }
    if (stats.firstFrameMs === null) {
      stats.firstFrameMs = performance.now();
      statusEl.dataset.ready = '1';
    }
    writeStatus();
  }

  // the status line; when the data itself is broken (no scene to describe) only the errors
  function writeStatus() {
    let parts;
    try {
      parts = statusParts();
    } catch (e) {
      parts = ['errors=' + errors.length];
    }
    statusEl.textContent = parts.join(' ') + (errors.length ? ' error: ' + errors.join(' | ') : '');
  }
  function statusParts() {
    const t = currentTarget();
    const s = t && t.solutions[state.solution];
    const tip = stats.tip ? [stats.tip[12], stats.tip[13], stats.tip[14]].map((v) => v.toFixed(9)).join(',') : '';
    return [
      'robots=' + scene.robots.length,
      'links=' + (scene.robots[t ? t.robot : 0] || { links: [] }).links.length,
      'drawn_links=' + stats.drawnLinks,
      'targets=' + targets.length,
      'target=' + state.target,
      'solutions=' + (t ? t.solutions.length : 0),
      'solution=' + state.solution,
      'drawn_solutions=' + stats.drawnSolutions,
      'colliding=' + (s && s.collision ? s.collision.length : 0),
      'families=' + (t && t.families ? t.families.length : 0),
      'family=' + (state.family === null ? '' : state.family),
      'plan_paths=' + (scene.plan ? scene.plan.paths.length : 0),
      'plan_path=' + (planPath() ? state.path : ''),
      'plan_samples=' + (planPath() ? planPath().time.length : 0),
      'time=' + state.time.toFixed(3),
      'kcs=' + (scene.sweep ? scene.sweep.kcs.length : 0),
      'kc=' + (state.kc === null ? '' : state.kc),
      'tip=' + tip,
      'first_frame_ms=' + (stats.firstFrameMs === null ? '' : stats.firstFrameMs.toFixed(1)),
      'errors=' + errors.length,
    ];
  }

  // ---- panels -------------------------------------------------------------------------
  document.getElementById('title').textContent = scene.title;
  document.title = 'modik · ' + scene.title;
  const notes = document.getElementById('notes');
  for (const n of scene.notes) notes.appendChild(el('li', n));

  const deg = (robot, i, v) => (robot.joints[i].kind === 'prismatic' ? v.toFixed(3) : (v * 180 / Math.PI).toFixed(1));
  let solutionsBody = null;
  let contactsBox = null;
  let scrub = null;
  if (targets.length) {
    const box = section('Solutions');
    if (targets.length > 1) {
      const label = el('label', 'Target ');
      const select = el('select');
      select.id = 'target';
      select.addEventListener('change', () => selectTarget(Number(select.value), 0));
      label.appendChild(select);
      box.appendChild(label);
    }
    const g = el('label');
    const ghosts = el('input');
    ghosts.type = 'checkbox';
    ghosts.id = 'ghosts';
    ghosts.checked = state.ghosts;
    ghosts.addEventListener('change', () => { state.ghosts = ghosts.checked; redraw(); });
    g.appendChild(ghosts);
    g.appendChild(document.createTextNode(' all branches (ghosts)'));
    box.appendChild(g);
    const fl = el('label', 'Self-motion family ');
    const fs = el('select');
    fs.id = 'family';
    fs.addEventListener('change', () => {
      const t = currentTarget();
      state.family = fs.value === '' ? null : Number(fs.value);
      selectSolution(scrubRange(t)[0]);
    });
    fl.appendChild(fs);
    box.appendChild(fl);
    scrub = el('input');
    scrub.type = 'range';
    scrub.min = '0';
    scrub.step = '1';
    scrub.addEventListener('input', () => selectSolution(Number(scrub.value)));
    box.appendChild(scrub);
    const info = el('div', '', 'mono');
    info.id = 'target-info';
    box.appendChild(info);
    const table = el('table');
    const head = el('tr');
    for (const h of ['#', 'q (° / m)', 'σmin', 'flags', 'collision']) head.appendChild(el('th', h));
    const thead = el('thead');
    thead.appendChild(head);
    table.appendChild(thead);
    solutionsBody = el('tbody');
    table.appendChild(solutionsBody);
    box.appendChild(table);
    contactsBox = el('div');
    box.appendChild(contactsBox);
  }
  function fillFamilySelect() {
    const select = document.getElementById('family');
    const t = currentTarget();
    const families = (t && t.families) || [];
    select.parentElement.hidden = !families.length;
    select.replaceChildren(el('option', 'every solution'));
    select.firstChild.value = '';
    families.forEach((f, i) => {
      const o = el('option', f.label);
      o.value = String(i);
      select.appendChild(o);
    });
    select.value = state.family === null ? '' : String(state.family);
  }
  // the targets the selector offers: a sweep's opened KC's task points, else every target
  function targetChoices() {
    const kc = scene.sweep && state.kc !== null ? scene.sweep.kcs[state.kc] : null;
    return kc && kc.targets.length ? kc.targets : targets.map((_, i) => i);
  }
  function fillTargetSelect() {
    const select = document.getElementById('target');
    if (!select) return;
    select.replaceChildren();
    for (const i of targetChoices()) {
      const o = el('option', targets[i].label);
      o.value = String(i);
      select.appendChild(o);
    }
    select.value = String(state.target);
  }
  function fillSolutions() {
    if (!solutionsBody) return;
    fillTargetSelect();
    const t = currentTarget();
    const robot = scene.robots[t.robot];
    const [first, last] = scrubRange(t);
    // the rows of the slider's range in pages of ROWS, the page of the selected one (a
    // family has thousands of samples), built again only when the page changes
    const ROWS = 200;
    const lo = first + Math.floor(Math.max(0, state.solution - first) / ROWS) * ROWS;
    const hi = Math.min(last, lo + ROWS - 1);
    const key = state.target + ':' + first + ':' + last + ':' + lo;
    if (solutionsBody.dataset.key === key) {
      for (const tr of solutionsBody.children) tr.className = Number(tr.dataset.i) === state.solution ? 'selected' : '';
    } else {
      solutionsBody.dataset.key = key;
      solutionsBody.replaceChildren();
    }
    if (!solutionsBody.children.length) t.solutions.slice(lo, hi + 1).forEach((s, k) => {
      const i = lo + k;
      const tr = el('tr');
      tr.dataset.i = String(i);
      if (i === state.solution) tr.className = 'selected';
      tr.appendChild(el('td', i));
      tr.appendChild(el('td', s.q.map((v, k) => deg(robot, k, v)).join(' '), 'mono'));
      tr.appendChild(el('td', fmt(s.sigma_min, 4)));
      const flags = [];
      if (s.singular) flags.push('singular');
      if (t.continuum) flags.push('continuum');
      tr.appendChild(el('td', flags.join(' ')));
      const c = s.collision;
      tr.appendChild(c === null || c === undefined ? el('td', 'not checked')
        : c.length ? el('td', c.length + ' pair' + (c.length > 1 ? 's' : ''), 'bad') : el('td', 'free', 'good'));
      tr.addEventListener('click', () => selectSolution(i));
      solutionsBody.appendChild(tr);
    });
    const info = document.getElementById('target-info');
    const p = t.pose;
    info.textContent = 'robot ' + robot.name + ' · method ' + (t.method || '–') +
      (p ? ' · target xyz ' + p.slice(0, 3).map((v) => v.toFixed(4)).join(', ') : '') +
      (t.position_only ? ' (position only)' : '') +
      (t.axis ? ' · tool axis along ' + t.axis.map((v) => v.toFixed(3)).join(', ') + ' (roll free)' : '') + (t.continuum ? ' · continuum: the slider walks the samples' : '') +
      (t.note ? ' · ' + t.note : '') + (t.solutions.length ? '' : ' · no solution');
    scrub.min = String(first);
    scrub.max = String(Math.max(first, last));
    scrub.value = String(state.solution);
    scrub.hidden = last - first < 1;
    fillFamilySelect();
    fillContacts();
  }
  function fillContacts() {
    contactsBox.replaceChildren();
    const t = currentTarget();
    const s = t && t.solutions[state.solution];
    if (!s || !s.collision || !s.collision.length) return;
    contactsBox.appendChild(el('h2', 'Colliding pairs of solution ' + state.solution));
    const ul = el('ul');
    for (const c of s.collision) {
      ul.appendChild(el('li', c.a + ' ↔ ' + c.b + (c.obstacle ? ' (obstacle)' : '') + ': depth ' + (c.depth * 1000).toFixed(2) + ' mm', 'bad'));
    }
    contactsBox.appendChild(ul);
  }
  function selectTarget(i, solution) {
    state.target = Math.min(Math.max(0, i), targets.length - 1);
    state.solution = solution;
    state.family = null;
    const select = document.getElementById('target');
    if (select) select.value = String(state.target);
    fillSolutions();
    redraw();
  }
  function selectSolution(i) {
    const t = currentTarget();
    state.solution = Math.min(Math.max(0, i), Math.max(0, t.solutions.length - 1));
    fillSolutions();
    redraw();
  }
  if (targets.length) {
    const t = currentTarget();
    const families = t.families || [];
    if (state.family !== null && !(state.family >= 0 && state.family < families.length)) state.family = null;
    const [lo, hi] = scrubRange(t);
    if (state.family !== null && (state.solution < lo || state.solution > hi)) state.solution = lo;
    state.solution = Math.min(Math.max(0, state.solution), Math.max(0, t.solutions.length - 1));
    fillSolutions();
  }
  if (scene.obstacles.length) {
    const box = section('Obstacles');
    const ul = el('ul');
    for (const o of scene.obstacles) ul.appendChild(el('li', o.name));
    box.appendChild(ul);
  }

  // ---- plan: play / pause, time slider, torque and power curves -------------------------
  const plotColors = ['#4e79a7', '#f28e2b', '#e15759', '#76b7b2', '#59a14f', '#edc948', '#b07aa1', '#ff9da7', '#9c755f', '#bab0ac'];
  if (scene.plan && scene.plan.paths.length) {
    const plan = scene.plan;
    const box = section('Plan: ' + plan.cost_kind);
    state.path = Math.min(Math.max(0, state.path), plan.paths.length - 1);
    const select = el('select');
    plan.paths.forEach((p, i) => {
      const o = el('option', p.name + ' (' + fmt(p.cost, 3) + ' ' + plan.unit + ')');
      o.value = String(i);
      select.appendChild(o);
    });
    select.value = String(state.path);
    const play = el('button', 'play');
    const slider = el('input');
    slider.type = 'range';
    slider.min = '0';
    slider.step = 'any';
    const label = el('div', '', 'mono');
    const torque = el('canvas', null, 'plot');
    const power = el('canvas', null, 'plot');
    box.append(select, play, slider, label, el('div', 'joint torques'), torque, el('div', 'power Σ τ·q̇'), power);
    const duration = () => { const p = plan.paths[state.path]; return p.time.length ? p.time[p.time.length - 1] : 0; };
    function plot(c, series, unit) {
      const w = (c.width = c.clientWidth || 320);
      const h = (c.height = 150);
      const ctx = c.getContext('2d');
      const p = plan.paths[state.path];
      ctx.clearRect(0, 0, w, h);
      const vals = series.flat().filter(Number.isFinite);
      let lo = Math.min(0, ...vals);
      let hi = Math.max(0, ...vals);
      if (hi - lo < 1e-12) hi = lo + 1;
      const T = duration() || 1;
      const X = (t) => 30 + ((w - 36) * t) / T;
      const Y = (v) => h - 14 - ((h - 22) * (v - lo)) / (hi - lo);
      ctx.strokeStyle = '#bbb';
      ctx.beginPath(); ctx.moveTo(X(0), Y(0)); ctx.lineTo(X(T), Y(0)); ctx.stroke();
      ctx.fillStyle = '#555';
      ctx.font = '10px sans-serif';
      ctx.fillText(hi.toPrecision(3) + ' ' + unit, 2, 10);
      ctx.fillText(lo.toPrecision(3), 2, h - 16);
      ctx.fillText(T.toFixed(2) + ' s', w - 40, h - 2);
      const joints = series[0] ? series[0].length : 0;
      for (let k = 0; k < joints; k++) {
        ctx.strokeStyle = plotColors[k % plotColors.length];
        ctx.beginPath();
        series.forEach((v, i) => { const x = X(p.time[i]); const y = Y(v[k]); if (i) ctx.lineTo(x, y); else ctx.moveTo(x, y); });
        ctx.stroke();
      }
      ctx.strokeStyle = '#000';
      ctx.beginPath(); ctx.moveTo(X(state.time), 4); ctx.lineTo(X(state.time), h - 14); ctx.stroke();
    }
    function update() {
      const p = plan.paths[state.path];
      slider.max = String(duration());
      slider.value = String(state.time);
      label.textContent = 't = ' + state.time.toFixed(3) + ' s of ' + duration().toFixed(3) + ' s';
      plot(torque, p.tau, 'N·m');
      plot(power, p.power.map((v) => [v]), 'W');
      redraw();
    }
    select.addEventListener('change', () => { state.path = Number(select.value); state.time = Math.min(state.time, duration()); update(); });
    slider.addEventListener('input', () => { state.time = Number(slider.value); update(); });
    let last = null;
    function tick(now) {
      if (!state.playing) return;
      if (last !== null) state.time += (now - last) / 1000;
      last = now;
      if (state.time >= duration()) { state.time = duration(); state.playing = false; play.textContent = 'play'; }
      update();
      if (state.playing) requestAnimationFrame(tick);
    }
    play.addEventListener('click', () => {
      state.playing = !state.playing;
      play.textContent = state.playing ? 'pause' : 'play';
      if (state.playing) {
        if (state.time >= duration()) state.time = 0;
        last = null;
        requestAnimationFrame(tick);
      }
    });
    state.time = Math.min(Math.max(0, state.time), duration());
    update();
  }

  // ---- sweep: ranked KCs and the heat map ------------------------------------------------
  if (scene.sweep && scene.sweep.kcs.length) {
    const sw = scene.sweep;
    const box = section('Sweep: top ' + sw.kcs.length + ' KCs');
    const table = el('table');
    const head = el('tr');
    for (const h of ['rank', 'KC', ...sw.columns]) head.appendChild(el('th', h));
    const thead = el('thead');
    thead.appendChild(head);
    table.appendChild(thead);
    const body = el('tbody');
    const rows = [];
    sw.kcs.forEach((kc, i) => {
      const tr = el('tr');
      tr.appendChild(el('td', kc.rank));
      const name = el('td');
      name.appendChild(el('div', kc.name, 'mono'));
      name.appendChild(el('div', kc.modules.join(' · ')));
      tr.appendChild(name);
      for (const v of kc.counts) tr.appendChild(el('td', Number.isInteger(v) ? v : fmt(v, 3)));
      tr.addEventListener('click', () => openKc(i, 0));
      body.appendChild(tr);
      rows.push(tr);
    });
    table.appendChild(body);
    box.appendChild(el('div', 'Heat map: solutions per task point (rows: KCs by rank; click a cell)'));
    const heat = el('canvas', null, 'heat');
    box.appendChild(heat);
    box.appendChild(table);
    const points = sw.points.length || Math.max(0, ...sw.kcs.map((k) => k.per_point.length));
    const cell = Math.max(2, Math.min(16, Math.floor(320 / Math.max(1, points))));
    const rowH = Math.max(2, Math.min(8, Math.floor(400 / sw.kcs.length)));
    heat.width = Math.max(1, points * cell);
    heat.height = Math.max(1, sw.kcs.length * rowH);
    heat.style.height = heat.height + 'px';
    const ctx = heat.getContext('2d');
    const most = Math.max(1, ...sw.kcs.flatMap((k) => k.per_point));
    sw.kcs.forEach((kc, r) => kc.per_point.forEach((n, c) => {
      const v = n / most;
      ctx.fillStyle = n === 0 ? '#eee' : 'rgb(' + Math.round(255 * (1 - v)) + ',' + Math.round(120 + 100 * (1 - v)) + ',' + Math.round(255 * v) + ')';
      ctx.fillRect(c * cell, r * rowH, cell, rowH);
    }));
    heat.addEventListener('click', (e) => {
      const rect = heat.getBoundingClientRect();
      const c = Math.floor(((e.clientX - rect.left) / rect.width) * heat.width / cell);
      const r = Math.floor(((e.clientY - rect.top) / rect.height) * heat.height / rowH);
      if (r >= 0 && r < sw.kcs.length) openKc(r, c);
    });
    function openKc(i, point) {
      state.kc = i;
      rows.forEach((tr, k) => { tr.className = k === i ? 'selected' : ''; });
      const kc = sw.kcs[i];
      if (kc.targets.length) {
        const n = Math.min(Math.max(0, point), kc.targets.length - 1);
        selectTarget(kc.targets[n], 0);
      }
      redraw();
    }
    // the page opens the KC and task point its hash names, else the best KC that opens
    if (state.kc === null || state.kc < 0 || state.kc >= sw.kcs.length) {
      const first = sw.kcs.findIndex((k) => k.targets.length);
      state.kc = first >= 0 ? first : null;
    }
    if (state.kc !== null) openKc(state.kc, state.point);
  }

  new ResizeObserver(() => redraw()).observe(canvas);
  redraw();
})();
