// sslcombo viewer page: draws the frames the server streams over the WebSocket.
// Latest frame wins: a frame that arrives before the previous one was drawn replaces it.
// Field coordinates are metres, +x right, +y up; window.sslViewer exposes the transform.
"use strict";

(function () {
  const TEAM_FILL = { blue: "#1e5cff", yellow: "#ffd600" };
  const TEAM_TEXT = { blue: "#ffffff", yellow: "#111111" };
  const BALL_FILL = "#ff7a00";
  const GRASS = "#2f7a34", RUNOFF = "#276a2c", LINE = "#f2f2f2";
  const CELL = { NONE: 0, OURS: 1, THEIRS: 101 };  // see sslcombo/viewer/overlays.py

  const canvas = document.getElementById("field");
  const ctx = canvas.getContext("2d");
  const $ = (id) => document.getElementById(id);

  const state = {
    connected: false, mode: null, source: null, field: null,
    robot: { radius: 0.09, kicker_offset: 0.08 }, ball: { radius: 0.0215 },
    overlays: { dominant: false, passes: true, prediction: true, roles: true, debug: true },
    frame: null, pending: null, drawnIndex: null, timeline: null,
    dominant: null, dominantCanvas: null, trials: [], currentTrial: null,
    error: null, stats: { received: 0, drawn: 0, skipped: 0, bytes: 0, recent: [], fps: 0 },
    transform: { scale: 1, ox: 0, oy: 0 }, needsDraw: true,
  };
  let ws = null, retryMs = 500;

  // ---------------------------------------------------------------- transform
  function fit() {
    const dpr = window.devicePixelRatio || 1;
    const r = canvas.getBoundingClientRect();
    const w = Math.max(1, Math.round(r.width * dpr)), h = Math.max(1, Math.round(r.height * dpr));
    if (canvas.width !== w || canvas.height !== h) { canvas.width = w; canvas.height = h; }
    const f = state.field;
    const hx = f ? f.length / 2 + (f.boundary || 0) + 0.05 : 3, hy = f ? f.width / 2 + (f.boundary || 0) + 0.05 : 2;
    const s = Math.min(w / (2 * hx), h / (2 * hy));
    state.transform = { scale: s, ox: w / 2, oy: h / 2, width: w, height: h };
  }
  function worldToCanvas(x, y) {
    const t = state.transform;
    return [t.ox + x * t.scale, t.oy - y * t.scale];
  }
  function px(m) { return m * state.transform.scale; }

  // ---------------------------------------------------------------- drawing
  function drawField() {
    const f = state.field;
    const t = state.transform;
    ctx.fillStyle = "#15171a";
    ctx.fillRect(0, 0, t.width, t.height);
    if (!f) return;
    const L = f.length / 2, W = f.width / 2, b = f.boundary || 0;
    let [x0, y0] = worldToCanvas(-L - b, W + b);
    ctx.fillStyle = RUNOFF;
    ctx.fillRect(x0, y0, px(2 * (L + b)), px(2 * (W + b)));
    [x0, y0] = worldToCanvas(-L, W);
    ctx.fillStyle = GRASS;
    ctx.fillRect(x0, y0, px(2 * L), px(2 * W));
  }

  function drawFieldLines() {
    const f = state.field;
    if (!f) return;
    const L = f.length / 2, W = f.width / 2;
    ctx.strokeStyle = LINE;
    ctx.lineWidth = Math.max(1, px(0.01));
    const line = (a, b) => {
      const p = worldToCanvas(a[0], a[1]), q = worldToCanvas(b[0], b[1]);
      ctx.beginPath(); ctx.moveTo(p[0], p[1]); ctx.lineTo(q[0], q[1]); ctx.stroke();
    };
    let [x0, y0] = worldToCanvas(-L, W);
    ctx.strokeRect(x0, y0, px(2 * L), px(2 * W));
    line([0, -W], [0, W]);
    const c = worldToCanvas(0, 0);
    ctx.beginPath(); ctx.arc(c[0], c[1], px(f.center_circle_radius || 0.5), 0, 2 * Math.PI); ctx.stroke();
    ctx.fillStyle = LINE;
    ctx.beginPath(); ctx.arc(c[0], c[1], Math.max(1.5, px(0.01)), 0, 2 * Math.PI); ctx.fill();
    for (const side of [-1, 1]) {
      drawDefenseArea(f, side);
      // goal: inner width goal_width, depth goal_depth behind the line; blue defends -x
      const g = f.goal_width / 2, d = f.goal_depth || 0.18;
      ctx.strokeStyle = side < 0 ? TEAM_FILL.blue : TEAM_FILL.yellow;
      ctx.lineWidth = Math.max(2, px(f.goal_wall_thickness || 0.02));
      ctx.beginPath();
      let p = worldToCanvas(side * L, g); ctx.moveTo(p[0], p[1]);
      p = worldToCanvas(side * (L + d), g); ctx.lineTo(p[0], p[1]);
      p = worldToCanvas(side * (L + d), -g); ctx.lineTo(p[0], p[1]);
      p = worldToCanvas(side * L, -g); ctx.lineTo(p[0], p[1]);
      ctx.stroke();
      ctx.strokeStyle = LINE;
      ctx.lineWidth = Math.max(1, px(0.01));
    }
  }

  function drawDefenseArea(f, side) {
    const L = f.length / 2;
    ctx.beginPath();
    if (f.defense_shape === "arc") {
      // quarter circles of defense_radius around (goal line, +-stretch/2), joined by a straight segment
      const r = f.defense_radius, s = (f.defense_stretch || 0) / 2;
      const cTop = worldToCanvas(side * L, s), cBot = worldToCanvas(side * L, -s);
      const R = px(r);
      if (side < 0) {
        ctx.arc(cTop[0], cTop[1], R, -Math.PI / 2, 0, false);
        ctx.lineTo(cBot[0] + R, cBot[1]);
        ctx.arc(cBot[0], cBot[1], R, 0, Math.PI / 2, false);
      } else {
        ctx.arc(cTop[0], cTop[1], R, -Math.PI / 2, -Math.PI, true);
        ctx.lineTo(cBot[0] - R, cBot[1]);
        ctx.arc(cBot[0], cBot[1], R, Math.PI, Math.PI / 2, true);
      }
    } else {
      const d = f.defense_depth, hw = f.defense_width / 2;
      let p = worldToCanvas(side * L, hw); ctx.moveTo(p[0], p[1]);
      p = worldToCanvas(side * (L - d), hw); ctx.lineTo(p[0], p[1]);
      p = worldToCanvas(side * (L - d), -hw); ctx.lineTo(p[0], p[1]);
      p = worldToCanvas(side * L, -hw); ctx.lineTo(p[0], p[1]);
    }
    ctx.stroke();
  }

  function drawDominant() {
    const d = state.dominant;
    if (!state.overlays.dominant || !d || !state.dominantCanvas) return;
    const [x0, y1] = worldToCanvas(d.extent[0], d.extent[3]);
    ctx.save();
    ctx.imageSmoothingEnabled = true;
    ctx.drawImage(state.dominantCanvas, x0, y1, px(d.extent[1] - d.extent[0]), px(d.extent[3] - d.extent[2]));
    ctx.strokeStyle = "rgba(255,255,255,0.9)";
    ctx.lineWidth = 2;
    ctx.setLineDash([6, 3]);
    for (const line of d.boundary || []) {
      ctx.beginPath();
      line.forEach((q, i) => { const p = worldToCanvas(q[0], q[1]); if (i) ctx.lineTo(p[0], p[1]); else ctx.moveTo(p[0], p[1]); });
      ctx.stroke();
    }
    ctx.restore();
  }

  function buildDominantCanvas(d) {
    const bytes = Uint8Array.from(atob(d.data), (c) => c.charCodeAt(0));
    if (bytes.length !== d.nx * d.ny) throw new Error("dominant grid has the wrong size");
    const off = document.createElement("canvas");
    off.width = d.nx; off.height = d.ny;
    const octx = off.getContext("2d");
    const img = octx.createImageData(d.nx, d.ny);
    const px4 = img.data;
    for (let j = 0; j < d.ny; j++) {
      const row = (d.ny - 1 - j) * d.nx; // grid row 0 is the lowest y: the bottom of the image
      for (let i = 0; i < d.nx; i++) {
        const v = bytes[j * d.nx + i], o = (row + i) * 4;
        if (v === CELL.NONE) { px4[o + 3] = 0; continue; }
        const ours = v < CELL.THEIRS;
        const strength = (v - (ours ? CELL.OURS : CELL.THEIRS)) / 99;
        if (ours) { px4[o] = 40; px4[o + 1] = 110; px4[o + 2] = 255; }
        else { px4[o] = 255; px4[o + 1] = 215; px4[o + 2] = 0; }
        px4[o + 3] = Math.round(255 * (0.22 + 0.4 * strength));
      }
    }
    octx.putImageData(img, 0, 0);
    return off;
  }

  function shapeVisible(s) { return state.overlays[s.overlay] !== false; }

  function drawShapes(frame) {
    ctx.save();
    ctx.lineWidth = 2;
    const big = `${Math.max(11, Math.round(px(0.09)))}px sans-serif`, small = "10px sans-serif";
    for (const s of frame.shapes || []) {
      if (!shapeVisible(s)) continue;
      ctx.strokeStyle = s.color; ctx.fillStyle = s.color;
      // debug-layer labels are small and faint, so they do not hide robot ids and play labels
      ctx.font = s.overlay === "debug" ? small : big;
      ctx.globalAlpha = s.overlay === "debug" ? 0.75 : 1.0;
      let labelAt = null;
      if (s.kind === "line") {
        const a = worldToCanvas(s.a[0], s.a[1]), b = worldToCanvas(s.b[0], s.b[1]);
        ctx.setLineDash(s.layer === "shoot" ? [8, 4] : []);
        ctx.beginPath(); ctx.moveTo(a[0], a[1]); ctx.lineTo(b[0], b[1]); ctx.stroke();
        if (Math.hypot(b[0] - a[0], b[1] - a[1]) > 40) labelAt = [(a[0] + b[0]) / 2 + 4, (a[1] + b[1]) / 2 - 4];
      } else if (s.kind === "point") {
        const p = worldToCanvas(s.p[0], s.p[1]);
        ctx.beginPath(); ctx.arc(p[0], p[1], 4, 0, 2 * Math.PI); ctx.fill();
        labelAt = [p[0] + 6, p[1] + 14];
      } else if (s.kind === "circle") {
        const c = worldToCanvas(s.c[0], s.c[1]);
        ctx.beginPath(); ctx.arc(c[0], c[1], Math.max(1, px(s.r)), 0, 2 * Math.PI); ctx.stroke();
        labelAt = [c[0] + px(s.r) + 4, c[1]];
      } else if (s.kind === "path" && s.points.length) {
        ctx.beginPath();
        s.points.forEach((q, i) => { const p = worldToCanvas(q[0], q[1]); if (i) ctx.lineTo(p[0], p[1]); else ctx.moveTo(p[0], p[1]); });
        ctx.stroke();
        const last = s.points[s.points.length - 1];
        labelAt = worldToCanvas(last[0], last[1]);
      }
      ctx.setLineDash([]);
      if (s.label && labelAt) ctx.fillText(s.label, labelAt[0], labelAt[1]);
    }
    ctx.globalAlpha = 1.0;
    ctx.restore();
  }

  function drawBallPath(frame) {
    if (!state.overlays.prediction || !frame.ball_path || frame.ball_path.length < 2) return;
    ctx.save();
    ctx.strokeStyle = "rgba(255,150,40,0.85)";
    ctx.lineWidth = 2;
    ctx.setLineDash([4, 4]);
    ctx.beginPath();
    frame.ball_path.forEach((q, i) => { const p = worldToCanvas(q[0], q[1]); if (i) ctx.lineTo(p[0], p[1]); else ctx.moveTo(p[0], p[1]); });
    ctx.stroke();
    ctx.restore();
  }

  function drawRobot(r) {
    const R = px(state.robot.radius), k = px(state.robot.kicker_offset);
    const [cx, cy] = worldToCanvas(r.x, r.y);
    const a = -r.theta; // canvas y points down
    const half = Math.acos(Math.min(1, state.robot.kicker_offset / state.robot.radius));
    ctx.save();
    ctx.translate(cx, cy);
    ctx.rotate(a);
    // body: a circle with its front cut flat at kicker_offset (the front faces +x before rotation)
    ctx.beginPath();
    ctx.arc(0, 0, R, half, 2 * Math.PI - half, false);
    ctx.closePath();
    ctx.fillStyle = TEAM_FILL[r.team] || "#888";
    ctx.fill();
    ctx.lineWidth = 1;
    ctx.strokeStyle = "#000";
    ctx.stroke();
    // kicker bar along the flat front shows the heading
    const bar = Math.max(3, px(0.02));
    const chord = R * Math.sin(half);
    ctx.fillStyle = "#222";
    ctx.fillRect(k - bar, -chord, bar, 2 * chord);
    ctx.restore();
    // id beside the robot (upper right), so the body stays one colour
    ctx.font = `bold ${Math.max(11, Math.round(px(0.11)))}px sans-serif`;
    ctx.fillStyle = "#fff";
    ctx.strokeStyle = "rgba(0,0,0,0.7)";
    ctx.lineWidth = 3;
    const tx = cx + R * 0.8, ty = cy - R * 0.8;
    ctx.strokeText(String(r.id), tx, ty);
    ctx.fillText(String(r.id), tx, ty);
  }

  function drawRoles(frame) {
    if (!state.overlays.roles) return;
    ctx.save();
    ctx.font = `${Math.max(10, Math.round(px(0.09)))}px sans-serif`;
    ctx.textAlign = "center";
    for (const r of frame.robots) {
      const tac = frame.tactics[`${r.team}:${r.id}`];
      if (!tac) continue;
      const [cx, cy] = worldToCanvas(r.x, r.y);
      ctx.fillStyle = "rgba(0,0,0,0.55)";
      const w = ctx.measureText(tac).width + 6, h = Math.max(12, px(0.11));
      ctx.fillRect(cx - w / 2, cy + px(state.robot.radius) + 2, w, h);
      ctx.fillStyle = "#fff";
      ctx.fillText(tac, cx, cy + px(state.robot.radius) + h - 2);
    }
    ctx.restore();
  }

  function drawBall(ball) {
    if (!ball) return;
    const [cx, cy] = worldToCanvas(ball.x, ball.y);
    ctx.beginPath();
    ctx.arc(cx, cy, Math.max(3.5, px(state.ball.radius)), 0, 2 * Math.PI);
    ctx.fillStyle = BALL_FILL;
    ctx.fill();
    ctx.lineWidth = 1;
    ctx.strokeStyle = "#402000";
    ctx.stroke();
  }

  function drawHud(frame) {
    ctx.save();
    ctx.font = "14px sans-serif";
    ctx.fillStyle = "rgba(255,255,255,0.9)";
    let text = `t = ${frame.t.toFixed(2)} s   frame ${frame.index}`;
    if (state.overlays.roles && frame.play) text += `   play: ${frame.play}`;
    ctx.fillText(text, 10, 20);
    ctx.restore();
  }

  function draw() {
    fit();
    drawField();
    drawDominant();
    drawFieldLines();
    const fr = state.frame;
    if (fr) {
      drawShapes(fr);
      drawBallPath(fr);
      for (const r of fr.robots) drawRobot(r);
      drawBall(fr.ball);
      drawRoles(fr);
      drawHud(fr);
      state.drawnIndex = fr.index;
    }
    canvas.dataset.frameIndex = fr ? String(fr.index) : "";
    canvas.dataset.dominantIndex = state.overlays.dominant && state.dominant ? String(state.dominant.index) : "";
  }

  function loop() {
    if (state.pending) {
      state.frame = state.pending;
      state.pending = null;
      state.stats.drawn++;
      state.stats.recent.push(performance.now());
      if (state.stats.recent.length > 240) state.stats.recent.shift();
      updatePanel(state.frame);
      state.needsDraw = true;
    }
    if (state.needsDraw) { state.needsDraw = false; draw(); }
    requestAnimationFrame(loop);
  }

  // ---------------------------------------------------------------- panel
  function banner(text, kind) {
    const el = $("banner");
    el.textContent = text || "";
    el.classList.toggle("hidden", !text);
    el.classList.toggle("info", kind === "info");
  }

  function updatePanel(fr) {
    $("time").textContent = `${fr.t.toFixed(2)} s  #${fr.index}`;
    if (!state.seeking) $("timeline").value = String(fr.index);
    $("play-name").textContent = fr.play || "–";
    const tl = $("tactics"); tl.replaceChildren();
    for (const [k, v] of Object.entries(fr.tactics || {})) {
      const li = document.createElement("li"); li.textContent = `${k}  ${v}`; tl.appendChild(li);
    }
    const ev = $("events"); ev.replaceChildren();
    for (const e of fr.events || []) {
      const li = document.createElement("li");
      li.textContent = `${e.t.toFixed(2)} s ${e.kind}${e.team ? " " + e.team : ""}${e.robot_id !== undefined ? " " + e.robot_id : ""}`;
      ev.appendChild(li);
    }
  }

  function updateStats() {
    const s = state.stats, now = performance.now();
    while (s.recent.length && now - s.recent[0] > 1000) s.recent.shift();
    s.fps = s.recent.length;
    $("stats").textContent = `received ${s.received}, drawn ${s.drawn}, skipped ${s.skipped}, ` +
      `${s.fps} frames/s`;
  }
  setInterval(updateStats, 500);

  function showTimeline(m) {
    state.timeline = m;
    const slider = $("timeline");
    slider.min = String(Math.max(0, m.first)); slider.max = String(Math.max(0, m.last));
    $("play").textContent = m.playing ? "⏸" : "▶";
    const sel = $("speed");
    if (Math.abs(parseFloat(sel.value) - m.speed) > 1e-9) {
      let found = false;
      for (const o of sel.options) if (Math.abs(parseFloat(o.value) - m.speed) < 1e-9) { sel.value = o.value; found = true; }
      if (!found) { const o = new Option(`${m.speed}×`, String(m.speed)); sel.add(o); sel.value = o.value; }
    }
  }

  function showTrials(m) {
    state.trials = m.trials || [];
    $("trials-box").classList.remove("hidden");
    const filter = $("outcome-filter");
    const chosen = filter.value;
    filter.replaceChildren(new Option("all", ""));
    const counts = {};
    for (const t of state.trials) counts[t.outcome] = (counts[t.outcome] || 0) + 1;
    for (const [o, n] of Object.entries(counts).sort()) filter.add(new Option(`${o} (${n})`, o));
    filter.value = chosen in counts ? chosen : "";
    $("trial-summary").textContent = `${m.folder || ""}: ${state.trials.length} trials` +
      (m.problems && m.problems.length ? ` (${m.problems.length} unreadable)` : "");
    renderTrials();
    if (m.problems && m.problems.length) banner(m.problems.join("\n"));
  }

  function renderTrials() {
    const want = $("outcome-filter").value;
    const ul = $("trials"); ul.replaceChildren();
    for (const t of state.trials) {
      if (want && t.outcome !== want) continue;
      const li = document.createElement("li");
      li.dataset.id = t.id;
      const o = document.createElement("span"); o.className = "outcome"; o.textContent = t.outcome;
      li.appendChild(o);
      li.appendChild(document.createTextNode(` ${t.label}`));
      if (t.id === state.currentTrial) li.classList.add("current");
      li.addEventListener("click", () => { state.currentTrial = t.id; send({ type: "open_trial", id: t.id }); renderTrials(); });
      ul.appendChild(li);
    }
  }

  // ---------------------------------------------------------------- messages
  function onMessage(ev) {
    let m;
    try { m = JSON.parse(ev.data); } catch (e) { console.error("bad message", e); return; }
    state.stats.bytes += ev.data.length;
    switch (m.type) {
      case "hello": {
        state.mode = m.mode;
        state.overlays = Object.assign({}, m.overlays);
        syncOverlayBoxes();
        const sel = $("dr-model"); sel.replaceChildren();
        for (const name of m.models) sel.add(new Option(name, name));
        sel.value = m.model;
        break;
      }
      case "source":
        state.source = m; state.field = m.field; state.robot = m.robot; state.ball = m.ball;
        state.frame = null; state.pending = null; state.dominant = null; state.dominantCanvas = null;
        state.error = null; banner("");
        $("source-name").textContent = `${m.kind}: ${m.name}` + (m.meta && m.meta.outcome ? ` (${m.meta.outcome})` : "") +
          (m.meta && m.meta.adaptive ? ` — adaptive selector: ${m.meta.adaptive.play} in class ${m.meta.adaptive.class}` +
            ` (believed ${Object.entries(m.meta.adaptive.values).map(([k, v]) => `${k} ${Math.round(100 * v)} %`).join(", ")})` : "");
        state.needsDraw = true;
        break;
      case "timeline": showTimeline(m); break;
      case "frame":
        state.stats.received++;
        if (state.pending) state.stats.skipped++;
        state.pending = m;
        break;
      case "dominant":
        try {
          state.dominantCanvas = buildDominantCanvas(m);
          state.dominant = m;
        } catch (e) { banner(`dominant region: ${e.message}`); }
        state.needsDraw = true;
        break;
      case "overlays": state.overlays = Object.assign({}, m.overlays); syncOverlayBoxes(); state.needsDraw = true; break;
      case "trials": showTrials(m); break;
      case "status": banner(m.message, "info"); break;
      case "error": state.error = m.message; banner(m.message); console.warn("viewer:", m.message); break;
      case "pong": break;
      default: console.warn("unknown message", m.type);
    }
  }

  function send(msg) {
    if (ws && ws.readyState === WebSocket.OPEN) ws.send(JSON.stringify(msg));
  }

  function connect() {
    ws = new WebSocket(`ws://${location.host}/ws`);
    ws.onopen = () => { state.connected = true; retryMs = 500; };
    ws.onmessage = onMessage;
    ws.onclose = (ev) => {
      state.connected = false;
      if (ev.code === 1009) banner("the viewer closed the connection: a message was too large");
      else if (!state.error) banner("disconnected from the viewer; reconnecting…", "info");
      setTimeout(connect, retryMs);
      retryMs = Math.min(retryMs * 2, 5000);
    };
  }

  // ---------------------------------------------------------------- controls
  function syncOverlayBoxes() {
    for (const name of Object.keys(state.overlays)) {
      const box = $(`ov-${name}`);
      if (box) box.checked = !!state.overlays[name];
    }
  }
  for (const name of ["dominant", "passes", "prediction", "roles", "debug"]) {
    $(`ov-${name}`).addEventListener("change", (e) => {
      state.overlays[name] = e.target.checked;
      state.needsDraw = true;
      send({ type: "overlay", name, on: e.target.checked });
    });
  }
  $("dr-model").addEventListener("change", (e) => send({ type: "dominant_model", model: e.target.value }));
  $("play").addEventListener("click", () => send({ type: state.timeline && state.timeline.playing ? "pause" : "play" }));
  $("step-back").addEventListener("click", () => send({ type: "step", delta: -1 }));
  $("step-fwd").addEventListener("click", () => send({ type: "step", delta: 1 }));
  $("speed").addEventListener("change", (e) => send({ type: "speed", value: parseFloat(e.target.value) }));
  $("outcome-filter").addEventListener("change", renderTrials);
  const slider = $("timeline");
  let lastSeek = 0;
  slider.addEventListener("input", () => {
    state.seeking = true;
    const now = performance.now();
    if (now - lastSeek > 40) { lastSeek = now; send({ type: "seek", index: parseInt(slider.value, 10) }); }
  });
  slider.addEventListener("change", () => { state.seeking = false; send({ type: "seek", index: parseInt(slider.value, 10) }); });
  window.addEventListener("keydown", (e) => {
    if (e.target.tagName === "INPUT" && e.target.type !== "checkbox") return;
    if (e.key === " ") { e.preventDefault(); $("play").click(); }
    else if (e.key === "ArrowRight") send({ type: "step", delta: 1 });
    else if (e.key === "ArrowLeft") send({ type: "step", delta: -1 });
  });
  window.addEventListener("resize", () => { state.needsDraw = true; });

  window.sslViewer = { state, worldToCanvas, canvas, send, redraw: () => { state.needsDraw = true; } };
  connect();
  requestAnimationFrame(loop);
})();
