// Layers of the field drawn from more than the frame: the trails (the server's series), the
// comparison of a run's trials (its "compare" message), the distance tool; and the legend's rows
// for whatever is on. makeLayers(env) binds them to app.js's canvas, state and transform.
"use strict";

(function () {
  const OUTCOME_COLOR = { success: "#4cd964", missed_redirect: "#ff9f43", intercepted: "#ff4d4d", saved: "#c56cf0",
    wide: "#ff66c4", timeout: "#9e9e9e", error: "#ffffff", unclassified: "#cccccc" };
  const TRAIL_SECONDS = 1.5;  // [s] of trail behind the ball and the robots

  function makeLayers(env) {
    const { ctx, state, worldToCanvas, px, shapeVisible, $, TEAM_FILL, BALL_FILL } = env;
    const P = window.sslParts;

    // the series sample at or before frame index `index`
    function sampleAt(index) {
      const s = state.series;
      if (!s || !s.index.length) return -1;
      let lo = 0, hi = s.index.length - 1;
      if (index < s.index[0]) return -1;
      while (lo < hi) { const mid = (lo + hi + 1) >> 1; if (s.index[mid] <= index) lo = mid; else hi = mid - 1; }
      return lo;
    }

    function drawTrail(points, i0, i1, color, width) {
      ctx.save();
      ctx.strokeStyle = color; ctx.lineWidth = width; ctx.lineCap = "round";
      for (let i = Math.max(i0, 1); i <= i1; i++) {
        const a = points[i - 1], b = points[i];
        if (!a || !b) continue;
        ctx.globalAlpha = 0.15 + 0.75 * (i - i0) / Math.max(1, i1 - i0);  // fades into the past
        const p = worldToCanvas(a[0], a[1]), q = worldToCanvas(b[0], b[1]);
        ctx.beginPath(); ctx.moveTo(p[0], p[1]); ctx.lineTo(q[0], q[1]); ctx.stroke();
      }
      ctx.restore();
    }

    function drawTrails(fr) {
      const s = state.series;
      if (!state.overlays.trails || !s) return;
      const i1 = sampleAt(fr.index);
      if (i1 < 1) return;
      let i0 = i1;
      while (i0 > 0 && s.t[i1] - s.t[i0 - 1] <= TRAIL_SECONDS) i0--;
      for (const [key, pts] of Object.entries(s.robots)) {
        drawTrail(pts, i0, i1, key.startsWith("yellow") ? "#fff07a" : "#8fb0ff", 2);
      }
      drawTrail(s.ball, i0, i1, "#ffb347", 3);
    }

    function drawCompare() {
      const c = state.compare;
      if (!c || !state.showCompare) return;
      ctx.save();
      const h = c.heat;
      if (h && h.max > 0) {
        for (let j = 0; j < h.ny; j++) for (let i = 0; i < h.nx; i++) {
          const n = h.counts[j * h.nx + i];
          if (!n) continue;
          const [x0, y0] = worldToCanvas(h.x0 + i * h.cell, h.y0 + (j + 1) * h.cell);
          ctx.fillStyle = `rgba(255,40,40,${(0.25 + 0.6 * n / h.max).toFixed(3)})`;
          ctx.fillRect(x0, y0, px(h.cell), px(h.cell));
        }
      }
      for (const p of c.paths) {
        ctx.strokeStyle = OUTCOME_COLOR[p.outcome] || "#fff"; ctx.globalAlpha = 0.7; ctx.lineWidth = 1.5;
        ctx.beginPath();
        p.points.forEach((q, i) => { const w = worldToCanvas(q[0], q[1]); if (i) ctx.lineTo(w[0], w[1]); else ctx.moveTo(w[0], w[1]); });
        ctx.stroke();
      }
      ctx.globalAlpha = 1;
      for (const m of c.met) {
        const [x, y] = worldToCanvas(m.p[0], m.p[1]);
        ctx.strokeStyle = "#ffffff"; ctx.lineWidth = 1.5;
        ctx.beginPath(); ctx.arc(x, y, 4, 0, 2 * Math.PI); ctx.stroke();
      }
      for (const f of c.points) {
        const [x, y] = worldToCanvas(f.p[0], f.p[1]);
        ctx.strokeStyle = OUTCOME_COLOR[f.outcome] || "#fff"; ctx.lineWidth = 2.5;
        ctx.beginPath(); ctx.moveTo(x - 5, y - 5); ctx.lineTo(x + 5, y + 5); ctx.moveTo(x + 5, y - 5); ctx.lineTo(x - 5, y + 5); ctx.stroke();
      }
      ctx.restore();
    }

    function drawMeasure() {
      const m = state.measure;
      if (!m) return;
      const a = worldToCanvas(m.a[0], m.a[1]), b = worldToCanvas(m.b[0], m.b[1]);
      ctx.save();
      ctx.strokeStyle = "#00e5ff"; ctx.lineWidth = 2; ctx.setLineDash([6, 3]);
      ctx.beginPath(); ctx.moveTo(a[0], a[1]); ctx.lineTo(b[0], b[1]); ctx.stroke();
      ctx.setLineDash([]);
      const d = Math.hypot(m.b[0] - m.a[0], m.b[1] - m.a[1]);
      ctx.font = "bold 13px sans-serif"; ctx.fillStyle = "#00e5ff"; ctx.strokeStyle = "#000"; ctx.lineWidth = 3;
      const text = `${d.toFixed(3)} m`;
      ctx.strokeText(text, b[0] + 8, b[1] - 8); ctx.fillText(text, b[0] + 8, b[1] - 8);
      ctx.restore();
    }

    function legendEntries(fr) {
      const out = [];
      const add = (group, e) => out.push({ group, ...e });
      add("robots & ball", { swatch: "dot", color: TEAM_FILL.blue, r: 6, label: "blue team (ours); flat side: kicker" });
      add("robots & ball", { swatch: "dot", color: TEAM_FILL.yellow, r: 6, label: "yellow team (opponents)" });
      add("robots & ball", { swatch: "dot", color: BALL_FILL, r: 4, label: "ball" });
      if (Object.keys(state.roles).length) add("robots & ball", { swatch: "text", color: "#fffbcc", text: "1 B", label: "id and role in the play (A passes, B redirects, C shoots)" });
      if (state.selected) add("robots & ball", { swatch: "ring", color: "#ff3bd4", label: `selected: ${state.selected}` });
      if (state.overlays.dominant) {
        const model = state.dominant ? state.dominant.model : $("dr-model").value;
        add(`dominant region (${model})`, { swatch: "fill", color: "rgb(40,110,255)", alpha: 0.55, label: "blue reaches first (stronger: bigger lead)" });
        add(`dominant region (${model})`, { swatch: "fill", color: "rgb(255,215,0)", alpha: 0.55, label: "yellow reaches first" });
        add(`dominant region (${model})`, { swatch: "dash", color: "rgba(255,255,255,0.9)", dash: [6, 3], label: "boundary: both arrive together" });
      }
      const seen = new Set();
      for (const s of (fr && fr.shapes) || []) {
        if (!shapeVisible(s)) continue;
        const name = P.legendLabel(s.label) || s.layer;
        const key = `${s.overlay}|${s.color}|${name}|${s.kind}`;
        if (seen.has(key)) continue;
        seen.add(key);
        const group = { passes: "pass & shoot lines", prediction: "ball path & meeting point", roles: "play, roles & tactics", debug: "debug shapes" }[s.overlay] || s.overlay;
        const swatch = s.kind === "point" ? "dot" : s.kind === "circle" ? "ring" : s.layer === "shoot" ? "dash" : "line";
        add(group, { swatch, color: s.color, dash: [8, 4], label: `${name} (${s.layer} ${s.kind})` });
      }
      if (state.overlays.prediction) add("ball path & meeting point", { swatch: "dash", color: "rgba(255,150,40,0.85)", dash: [4, 4], label: "ball's path, two-phase model (viewer)" });
      if (state.overlays.roles && fr && Object.keys(fr.tactics || {}).length) add("play, roles & tactics", { swatch: "box", color: "#000", label: "the robot's tactic" });
      if (state.overlays.trails && state.series) {
        add("trails", { swatch: "line", color: "#ffb347", width: 3, label: `ball, last ${TRAIL_SECONDS} s` });
        add("trails", { swatch: "line", color: "#8fb0ff", label: "blue robots" });
        add("trails", { swatch: "line", color: "#fff07a", label: "yellow robots" });
      }
      if (state.compare && state.showCompare) {
        const g = `compare: ${state.compare.run}`;
        for (const [o, n] of Object.entries(state.compare.counts)) add(g, { swatch: "line", color: OUTCOME_COLOR[o] || "#fff", label: `${o} (${n}): ball path` });
        add(g, { swatch: "cross", color: "#ff4d4d", label: "where the play broke (colour: outcome)" });
        add(g, { swatch: "ring", color: "#ffffff", r: 4, label: "where B met the ball" });
        add(g, { swatch: "gradient", from: "rgba(255,40,40,0.25)", color: "rgba(255,40,40,0.85)",
          label: `failures per ${state.compare.heat.cell} m cell (max ${state.compare.heat.max})` });
      }
      if (state.measure) add("tools", { swatch: "dash", color: "#00e5ff", dash: [6, 3], label: "distance (shift-drag)" });
      return out;
    }

    return { drawTrails, drawCompare, drawMeasure, legendEntries };
  }

  window.sslParts = Object.assign(window.sslParts || {}, { makeLayers, OUTCOME_COLOR, TRAIL_SECONDS });
})();
