// sslcombo viewer page: draws the frames the server streams over the WebSocket.
// Latest frame wins: a frame that arrives before the previous one was drawn replaces it.
// Field coordinates are metres, +x right, +y up; window.sslViewer exposes the transform.
// Parts: labels.js (label placement), plots.js (plots and markers under the field), legend.js.
"use strict";

(function () {
  const TEAM_FILL = { blue: "#1e5cff", yellow: "#ffd600" };
  const TEAM_TEXT = { blue: "#ffffff", yellow: "#111111" };
  const BALL_FILL = "#ff7a00";
  const GRASS = "#2f7a34", RUNOFF = "#276a2c", LINE = "#f2f2f2";
  const CELL = { NONE: 0, OURS: 1, THEIRS: 101 };  // see sslcombo/viewer/overlays.py
  const P = window.sslParts;
  const ICON = {
    play: '<svg viewBox="0 0 16 16" width="14" height="14"><path d="M3 2 L14 8 L3 14 Z" fill="currentColor"/></svg>',
    pause: '<svg viewBox="0 0 16 16" width="14" height="14"><rect x="3" y="2" width="3.5" height="12" fill="currentColor"/>' +
      '<rect x="9.5" y="2" width="3.5" height="12" fill="currentColor"/></svg>',
  };

  const canvas = document.getElementById("field");
  const ctx = canvas.getContext("2d");
  const $ = (id) => document.getElementById(id);

  const state = {
    connected: false, mode: null, source: null, field: null,
    robot: { radius: 0.09, kicker_offset: 0.08 }, ball: { radius: 0.0215 },
    overlays: { dominant: false, passes: true, prediction: true, roles: true, debug: true, trails: true },
    series: null, compare: null, showCompare: true, selected: null, view: { zoom: 1, panX: 0, panY: 0 },
    labels: [], hiddenLabels: 0, legendRows: [], measure: null, roles: {},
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
    const s = Math.min(w / (2 * hx), h / (2 * hy)) * state.view.zoom;
    state.transform = { scale: s, ox: w / 2 + state.view.panX, oy: h / 2 + state.view.panY, width: w, height: h };
  }
  function canvasToWorld(cx, cy) {
    const t = state.transform;
    return [(cx - t.ox) / t.scale, (t.oy - cy) / t.scale];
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
    for (const s of frame.shapes || []) {
      if (!shapeVisible(s)) continue;
      ctx.strokeStyle = s.color; ctx.fillStyle = s.color;
      ctx.globalAlpha = s.overlay === "debug" ? 0.75 : 1.0;
      let labelAt = null;
      if (s.kind === "line") {
        const a = worldToCanvas(s.a[0], s.a[1]), b = worldToCanvas(s.b[0], s.b[1]);
        ctx.setLineDash(s.layer === "shoot" ? [8, 4] : []);
        ctx.beginPath(); ctx.moveTo(a[0], a[1]); ctx.lineTo(b[0], b[1]); ctx.stroke();
        if (Math.hypot(b[0] - a[0], b[1] - a[1]) > 40) labelAt = [(a[0] + b[0]) / 2, (a[1] + b[1]) / 2];
      } else if (s.kind === "point") {
        const p = worldToCanvas(s.p[0], s.p[1]);
        ctx.beginPath(); ctx.arc(p[0], p[1], 4, 0, 2 * Math.PI); ctx.fill();
        labelAt = p;
      } else if (s.kind === "circle") {
        const c = worldToCanvas(s.c[0], s.c[1]);
        ctx.beginPath(); ctx.arc(c[0], c[1], Math.max(1, px(s.r)), 0, 2 * Math.PI); ctx.stroke();
        labelAt = [c[0] + px(s.r), c[1]];
      } else if (s.kind === "path" && s.points.length) {
        ctx.beginPath();
        s.points.forEach((q, i) => { const p = worldToCanvas(q[0], q[1]); if (i) ctx.lineTo(p[0], p[1]); else ctx.moveTo(p[0], p[1]); });
        ctx.stroke();
        const last = s.points[s.points.length - 1];
        labelAt = worldToCanvas(last[0], last[1]);
      }
      ctx.setLineDash([]);
      if (s.label && labelAt) pendingLabels.push({ text: s.label, at: labelAt, color: s.color, debug: s.overlay === "debug" });
    }
    ctx.globalAlpha = 1.0;
    ctx.restore();
  }

  // every label of the frame, placed so that none overlaps another or a robot (labels.js):
  // robot ids and roles first (always shown), then tactics, then the shapes' labels (left out
  // where there is no room; the legend still names their colours)
  let pendingLabels = [];
  function drawLabels(frame) {
    const t = state.transform;
    const placer = new P.LabelPlacer(ctx, { x: 0, y: 0, w: t.width, h: t.height });
    const R = px(state.robot.radius);
    for (const r of frame.robots) { const [cx, cy] = worldToCanvas(r.x, r.y); placer.blockDisc(cx, cy, R); }
    if (frame.ball) { const [bx, by] = worldToCanvas(frame.ball.x, frame.ball.y); placer.blockDisc(bx, by, Math.max(4, px(state.ball.radius))); }
    const idFont = `bold ${Math.max(11, Math.round(px(0.11)))}px sans-serif`;
    for (const r of frame.robots) {
      const [cx, cy] = worldToCanvas(r.x, r.y);
      const role = state.roles[`${r.team}:${r.id}`];
      const text = role ? `${r.id} ${role}` : String(r.id);
      placer.place(text, cx + R * 0.75, cy - R * 0.75, { dx: 0, dy: -Math.max(12, px(0.11)) - 2, font: idFont,
        fill: role ? "#fffbcc" : "#fff", stroke: "rgba(0,0,0,0.75)", must: true });
    }
    if (state.overlays.roles) {
      const font = `${Math.max(10, Math.round(px(0.08)))}px sans-serif`;
      for (const r of frame.robots) {
        const tac = frame.tactics[`${r.team}:${r.id}`];
        if (!tac) continue;
        const [cx, cy] = worldToCanvas(r.x, r.y);
        ctx.font = font;
        const w = ctx.measureText(tac).width + 4;
        placer.place(tac, cx, cy + R, { dx: -w / 2, dy: 2, font, fill: "#fff", back: "rgba(0,0,0,0.55)" });
      }
    }
    for (const l of pendingLabels) {
      placer.place(l.text, l.at[0], l.at[1], { font: l.debug ? "10px sans-serif" : `${Math.max(11, Math.round(px(0.08)))}px sans-serif`,
        fill: l.color, back: "rgba(0,0,0,0.6)" });
    }
    pendingLabels = [];
    state.labels = placer.placed.map((p) => ({ text: p.text, x: p.x, y: p.y, w: p.w, h: p.h }));
    state.hiddenLabels = placer.hidden;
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
    if (state.selected === `${r.team}:${r.id}`) {
      ctx.save(); ctx.strokeStyle = "#ff3bd4"; ctx.lineWidth = 2.5;
      ctx.beginPath(); ctx.arc(cx, cy, R + 5, 0, 2 * Math.PI); ctx.stroke(); ctx.restore();
    }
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

  // trails, the trial comparison, the distance tool and the legend's rows (layers.js)
  const layers = P.makeLayers({ ctx, state, worldToCanvas, px, shapeVisible, $, TEAM_FILL, BALL_FILL });
  const { drawTrails, drawCompare, drawMeasure, legendEntries } = layers;

  function draw() {
    fit();
    drawField();
    drawDominant();
    drawFieldLines();
    drawCompare();
    const fr = state.frame;
    if (fr) {
      pendingLabels = [];
      drawTrails(fr);
      drawShapes(fr);
      drawBallPath(fr);
      drawLabels(fr);  // before the bodies: a leader line never crosses a robot or the ball
      for (const r of fr.robots) drawRobot(r);
      drawBall(fr.ball);
      drawHud(fr);
      state.drawnIndex = fr.index;
    }
    drawMeasure();
    plots.draw(fr ? fr.t : null);
    state.legendRows = P.drawLegend($("legend"), legendEntries(fr));
    canvas.dataset.frameIndex = fr ? String(fr.index) : "";
    canvas.dataset.dominantIndex = state.overlays.dominant && state.dominant ? String(state.dominant.index) : "";
    canvas.dataset.dominantModel = state.overlays.dominant && state.dominant ? state.dominant.model : "";
    canvas.dataset.zoom = String(state.view.zoom);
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

  function robotInfo(fr) {
    const el = $("robot-info");
    if (!state.selected || !fr) { el.textContent = "click a robot"; return; }
    const r = fr.robots.find((q) => `${q.team}:${q.id}` === state.selected);
    if (!r) { el.textContent = `${state.selected}: not seen in this frame`; return; }
    const role = state.roles[state.selected];
    const lines = [`${r.team} ${r.id}${role ? ` (role ${role})` : ""}`,
      `at (${r.x.toFixed(3)}, ${r.y.toFixed(3)}) m, heading ${(r.theta * 180 / Math.PI).toFixed(1)}°`];
    if (r.vx !== undefined) {
      const sp = Math.hypot(r.vx, r.vy);
      const lim = state.series && state.series.limits[r.team];
      lines.push(`velocity (${r.vx.toFixed(2)}, ${r.vy.toFixed(2)}) m/s`, `speed ${sp.toFixed(2)} m/s` + (lim ? ` of ${lim.toFixed(1)} (${Math.round(100 * sp / lim)} %)` : ""));
    }
    const tac = fr.tactics[state.selected];
    lines.push(`tactic ${tac || "–"}`);
    const c = (fr.commands || []).find((q) => q.team === r.team && q.id === r.id);
    if (c) {
      lines.push(`command: forward ${(+c.forward).toFixed(2)}, left ${(+c.left).toFixed(2)} m/s,`,
        `  turn ${(+c.angular).toFixed(2)} rad/s` + (c.kick_mode && c.kick_mode !== "none" ? `, kick ${c.kick_mode} ${(+c.kick_speed).toFixed(1)} m/s` : ""));
    } else lines.push("command: – (not recorded)");
    el.textContent = lines.join("\n");
  }

  function updatePanel(fr) {
    robotInfo(fr);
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
    const play = $("play"), want = m.playing ? "pause" : "play";
    if (play.dataset.icon !== want) {
      play.innerHTML = ICON[want]; play.dataset.icon = want; play.setAttribute("aria-label", want);
    }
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
    const runs = $("compare-run"), had = runs.value;
    runs.replaceChildren();
    for (const r of m.runs || []) runs.add(new Option(`${r.run} (${r.recorded} of ${r.trials} recorded)`, r.run));
    if (had) runs.value = had;
    $("compare").disabled = !(m.runs && m.runs.length);
    $("source-name").textContent = `results: ${m.folder || ""} (pick a trial)`;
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
      if (t.seed) li.title = `seed ${t.seed}`;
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
        state.series = null; plots.setSeries(null); state.roles = m.roles || {}; state.selected = null;
        state.error = null; banner("");
        {
          const meta = m.meta || {};
          const outcome = meta.class || meta.outcome;
          $("source-name").textContent = `${m.kind}: ${m.name}` + (outcome ? ` (${outcome})` : "") +
            (meta.adaptive ? ` — adaptive selector: ${meta.adaptive.play} in class ${meta.adaptive.class}` +
              ` (believed ${Object.entries(meta.adaptive.values).map(([k, v]) => `${k} ${Math.round(100 * v)} %`).join(", ")})` : "");
        }
        P.renderAdapt($("adapt-box"), $("adapt-info"), $("adapt-kicks"), m.adapt || null);
        state.needsDraw = true;
        break;
      case "timeline": showTimeline(m); break;
      case "frame":
        state.stats.received++;
        if (state.pending) state.stats.skipped++;
        state.pending = m;
        break;
      case "series": state.series = m; plots.setSeries(m); state.roles = m.roles || state.roles; state.needsDraw = true; break;
      case "compare":
        state.compare = m; state.showCompare = true; $("ov-compare").checked = true;
        $("compare-summary").textContent = `${m.run}: ${m.recorded} of ${m.trials} trials recorded and drawn; ` +
          Object.entries(m.counts).map(([o, n]) => `${o} ${n}`).join(", ");
        state.needsDraw = true;
        break;
      case "dominant":
        if (m.model !== $("dr-model").value) break;  // a map of a model no longer chosen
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
    ws.onopen = () => {
      state.connected = true; retryMs = 500;
      if (!state.source) $("source-name").textContent = "connected";
    };
    ws.onmessage = onMessage;
    ws.onclose = (ev) => {
      state.connected = false;
      $("source-name").textContent = "disconnected";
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
  for (const name of ["dominant", "passes", "prediction", "roles", "debug", "trails"]) {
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
  function currentIndex() { return state.frame ? state.frame.index : 0; }
  function jump(dir) {
    const m = P.jumpTarget(state.series && state.series.markers, currentIndex(), dir);
    if (m) { send({ type: "pause" }); send({ type: "seek", index: m.index }); }
    return m;
  }
  window.addEventListener("keydown", (e) => {
    const tag = e.target.tagName;
    if ((tag === "INPUT" && e.target.type !== "checkbox") || tag === "SELECT") return;
    if (e.key === " ") { e.preventDefault(); $("play").click(); }
    else if (e.key === "ArrowRight") send({ type: "step", delta: 1 });
    else if (e.key === "ArrowLeft") send({ type: "step", delta: -1 });
    else if (e.key === "]" || e.key === "PageDown") { e.preventDefault(); jump(1); }
    else if (e.key === "[" || e.key === "PageUp") { e.preventDefault(); jump(-1); }
    else if (e.key === "Home") { send({ type: "pause" }); send({ type: "seek", index: state.timeline ? state.timeline.first : 0 }); }
    else if (e.key === "End") { send({ type: "pause" }); send({ type: "seek", index: state.timeline ? state.timeline.last : 0 }); }
    else if (e.key === "+" || e.key === "=") zoomAt(1.25);
    else if (e.key === "-") zoomAt(0.8);
    else if (e.key === "0") resetView();
  });
  window.addEventListener("resize", () => { state.needsDraw = true; });

  // zoom about a canvas point (CSS px; default: the centre), pan by dragging, click to pick a robot
  function zoomAt(factor, cssX, cssY) {
    const dpr = window.devicePixelRatio || 1, t = state.transform;
    const cx = cssX === undefined ? t.width / 2 : cssX * dpr, cy = cssY === undefined ? t.height / 2 : cssY * dpr;
    const [wx, wy] = canvasToWorld(cx, cy);
    const zoom = Math.min(20, Math.max(0.5, state.view.zoom * factor));
    state.view.zoom = zoom;
    fit();
    const [nx, ny] = worldToCanvas(wx, wy);
    state.view.panX += cx - nx; state.view.panY += cy - ny;
    state.needsDraw = true;
  }
  function resetView() { state.view = { zoom: 1, panX: 0, panY: 0 }; state.needsDraw = true; }
  function robotAt(cx, cy) {
    const fr = state.frame;
    if (!fr) return null;
    let best = null, bd = px(state.robot.radius) * 1.3;
    for (const r of fr.robots) {
      const [x, y] = worldToCanvas(r.x, r.y), d = Math.hypot(x - cx, y - cy);
      if (d < bd) { bd = d; best = `${r.team}:${r.id}`; }
    }
    return best;
  }
  canvas.addEventListener("wheel", (e) => {
    e.preventDefault();
    const r = canvas.getBoundingClientRect();
    zoomAt(e.deltaY < 0 ? 1.2 : 1 / 1.2, e.clientX - r.left, e.clientY - r.top);
  }, { passive: false });
  let drag = null;
  canvas.addEventListener("mousedown", (e) => {
    const r = canvas.getBoundingClientRect(), dpr = window.devicePixelRatio || 1;
    const cx = (e.clientX - r.left) * dpr, cy = (e.clientY - r.top) * dpr;
    drag = { x: e.clientX, y: e.clientY, panX: state.view.panX, panY: state.view.panY, moved: false, cx, cy,
      measure: e.shiftKey };
    if (e.shiftKey) { const w = canvasToWorld(cx, cy); state.measure = { a: w, b: w }; }
  });
  window.addEventListener("mousemove", (e) => {
    if (!drag) return;
    const dpr = window.devicePixelRatio || 1, dx = e.clientX - drag.x, dy = e.clientY - drag.y;
    if (Math.hypot(dx, dy) > 4) drag.moved = true;
    if (drag.measure) {
      const r = canvas.getBoundingClientRect();
      state.measure.b = canvasToWorld((e.clientX - r.left) * dpr, (e.clientY - r.top) * dpr);
    } else if (drag.moved) { state.view.panX = drag.panX + dx * dpr; state.view.panY = drag.panY + dy * dpr; }
    state.needsDraw = true;
  });
  window.addEventListener("mouseup", () => {
    if (drag && !drag.moved && !drag.measure) {
      state.selected = robotAt(drag.cx, drag.cy);
      if (!state.selected) state.measure = null;
      robotInfo(state.frame);
      state.needsDraw = true;
    }
    drag = null;
  });
  canvas.addEventListener("dblclick", resetView);

  // the plots: a click goes to that time (to a marker, when one is within a few pixels)
  const plots = new P.Plots($("plots"));
  $("plots").addEventListener("click", (e) => {
    const r = $("plots").getBoundingClientRect(), x = e.clientX - r.left;
    const m = plots.markerNear(x);
    const s = state.series;
    if (!s) return;
    let index;
    if (m) index = m.index;
    else {
      const t = plots.timeAt(x);
      if (t === null) return;
      let i = 0;
      while (i + 1 < s.t.length && s.t[i + 1] <= t) i++;
      index = s.index[i];
    }
    send({ type: "pause" }); send({ type: "seek", index });
  });
  $("compare").addEventListener("click", () => { const run = $("compare-run").value; if (run) send({ type: "compare", run }); });
  $("ov-compare").addEventListener("change", (e) => { state.showCompare = e.target.checked; state.needsDraw = true; });

  window.sslViewer = { state, worldToCanvas, canvasToWorld, canvas, send, plots, zoomAt, resetView, jump,
    redraw: () => { state.needsDraw = true; } };
  connect();
  requestAnimationFrame(loop);
})();
