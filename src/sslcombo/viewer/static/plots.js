// The plots under the field, against the same time as the timeline: the markers (kicks, touches,
// goals, phase changes), the ball's speed, each robot's speed against its limit, the ball's distance
// to B's and C's kickers, and the play's and the tactics' states. A white line is the frame shown.
// Data: the server's "series" message (sslcombo/viewer/series.py).
"use strict";

(function () {
  const ROLE_COLOR = { A: "#8fd3ff", B: "#ff9f43", C: "#d68cff" };
  const MARK_COLOR = { kick: "#ffd166", touch: "#9ad0ff", goal: "#5be37a", out: "#ff6b6b", phase: "#b0b0b0" };
  const MARK_LETTER = { kick: "K", touch: "T", goal: "G", out: "O", phase: "|" };
  const STATE_COLORS = ["#3d6fb6", "#b65f3d", "#4f9a56", "#8c5fb6", "#b6a23d", "#3da6b6", "#b63d7c", "#6b6b6b"];
  const LEFT = 84, RIGHT = 10, STATE_ROW = 12;

  function rows(h, nStates) {
    // {name, y0, y1} of each strip, in CSS pixels
    const out = [], gap = 4, states = Math.max(1, nStates) * STATE_ROW;
    let y = 2;
    const add = (name, hh) => { out.push({ name, y0: y, y1: y + hh }); y += hh + gap; };
    add("markers", 18);
    const each = Math.max(30, Math.floor((h - y - states - 3 * gap - 2) / 3));
    add("ball", each);
    add("speeds", each);
    add("kicker", each);
    add("states", states);
    return out;
  }

  function stateColor(name) {
    let hsh = 0;
    for (const c of name) hsh = (hsh * 31 + c.charCodeAt(0)) >>> 0;
    return STATE_COLORS[hsh % STATE_COLORS.length];
  }

  class Plots {
    constructor(canvas) {
      this.canvas = canvas;
      this.ctx = canvas.getContext("2d");
      this.series = null;
      this.layout = null;
    }

    setSeries(s) { this.series = s; this.cacheKey = null; }

    x(t) {
      const L = this.layout;
      if (!L || !this.series || !this.series.t.length) return LEFT;
      const t0 = this.series.t[0], t1 = this.series.t[this.series.t.length - 1];
      return LEFT + (t - t0) / Math.max(1e-9, t1 - t0) * (L.w - LEFT - RIGHT);
    }

    timeAt(cssX) {
      const L = this.layout, s = this.series;
      if (!L || !s || !s.t.length) return null;
      const t0 = s.t[0], t1 = s.t[s.t.length - 1];
      return t0 + Math.min(1, Math.max(0, (cssX - LEFT) / (L.w - LEFT - RIGHT))) * (t1 - t0);
    }

    // CSS pixel of value v at time t in the strip called `name` (for tests and tools)
    pointOf(name, t, v) {
      const row = this.layout && this.layout.rows.find((r) => r.name === name);
      if (!row) return null;
      const y = row.top ? row.y1 - Math.min(v, row.top) / row.top * (row.y1 - row.y0 - 2) - 1 : (row.y0 + row.y1) / 2;
      return [this.x(t), y];
    }

    markerNear(cssX) {
      if (!this.series) return null;
      let best = null, bd = 6;
      for (const m of this.series.markers) { const d = Math.abs(this.x(m.t) - cssX); if (d < bd) { bd = d; best = m; } }
      return best;
    }

    // the plots are drawn once per series and size into an offscreen canvas; each frame copies
    // it and draws the cursor (a 60 Hz stream must not redraw every line every frame)
    draw(t) {
      const c = this.canvas, dpr = window.devicePixelRatio || 1;
      const r = c.getBoundingClientRect();
      const w = Math.max(1, Math.round(r.width * dpr)), h = Math.max(1, Math.round(r.height * dpr));
      if (c.width !== w || c.height !== h) { c.width = w; c.height = h; }
      const key = `${w}x${h}`;
      if (this.cacheKey !== key || !this.cache) {
        this.cache = this.cache || document.createElement("canvas");
        this.cache.width = w; this.cache.height = h;
        this.ctx = this.cache.getContext("2d");
        this.drawStatic(r.width, r.height, dpr);
        this.cacheKey = key;
      }
      const ctx = c.getContext("2d");
      ctx.setTransform(1, 0, 0, 1, 0, 0);
      ctx.drawImage(this.cache, 0, 0);
      if (t !== null && t !== undefined && this.series && this.series.t.length) {
        ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
        const x = this.x(t);
        ctx.strokeStyle = "#ffffff"; ctx.lineWidth = 1.5; ctx.setLineDash([]);
        ctx.beginPath(); ctx.moveTo(x, 0); ctx.lineTo(x, r.height); ctx.stroke();
      }
    }

    drawStatic(W, H, dpr) {
      const ctx = this.ctx;
      ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
      this.layout = { w: W, h: H, rows: rows(H, this.series ? Object.keys(this.series.states).length : 1) };
      ctx.fillStyle = "#15171a"; ctx.fillRect(0, 0, W, H);
      const s = this.series;
      ctx.font = "10px sans-serif"; ctx.textBaseline = "middle";
      if (!s || !s.t.length) {
        ctx.fillStyle = "#889"; ctx.fillText("plots appear when the whole episode is loaded", LEFT, H / 2);
        return;
      }
      for (const row of this.layout.rows) {
        if (row.name === "markers") this.drawMarkers(row);
        else if (row.name === "ball") this.drawLines(row, "ball [m/s]", [{ v: s.ball_speed, color: "#ff7a00" }]);
        else if (row.name === "speeds") this.drawSpeeds(row);
        else if (row.name === "kicker") {
          const lines = Object.entries(s.kicker_distance).map(([role, v]) => ({ v, color: ROLE_COLOR[role], label: role }));
          this.drawLines(row, "ball to kicker [m]", lines, 2.0);
        } else if (row.name === "states") this.drawStates(row);
      }
    }

    frame(row, label) {
      const ctx = this.ctx;
      ctx.fillStyle = "#1d2024"; ctx.fillRect(LEFT, row.y0, this.layout.w - LEFT - RIGHT, row.y1 - row.y0);
      ctx.fillStyle = "#aab"; ctx.textAlign = "right";
      ctx.fillText(label, LEFT - 4, (row.y0 + row.y1) / 2);
      ctx.textAlign = "left";
    }

    drawMarkers(row) {
      const ctx = this.ctx, s = this.series;
      this.frame(row, "markers");
      const placer = new window.sslParts.LabelPlacer(ctx, { x: LEFT, y: row.y0, w: this.layout.w - LEFT - RIGHT, h: row.y1 - row.y0 });
      for (const m of s.markers) {
        const x = this.x(m.t);
        ctx.strokeStyle = MARK_COLOR[m.kind] || "#fff"; ctx.lineWidth = m.kind === "phase" ? 1 : 2;
        ctx.beginPath(); ctx.moveTo(x, row.y0); ctx.lineTo(x, row.y1); ctx.stroke();
        // faint guide down through the plots
        ctx.save(); ctx.globalAlpha = 0.25; ctx.beginPath(); ctx.moveTo(x, row.y1); ctx.lineTo(x, this.layout.h); ctx.stroke(); ctx.restore();
      }
      for (const m of s.markers) {
        if (m.kind === "phase") continue;
        placer.place(m.label, this.x(m.t), row.y0, { dx: 3, dy: 2, font: "10px sans-serif", fill: MARK_COLOR[m.kind], height: 13 });
      }
    }

    scaleOf(lines, fixedMax) {
      let mx = 0;
      for (const l of lines) for (const v of l.v) if (v !== null && v > mx) mx = v;
      return fixedMax ? Math.min(fixedMax, Math.max(mx, 0.1)) : Math.max(0.5, mx * 1.1);
    }

    drawLines(row, label, lines, fixedMax, extra) {
      const ctx = this.ctx, s = this.series;
      this.frame(row, label);
      const top = extra && extra.top ? Math.max(this.scaleOf(lines, fixedMax), extra.top * 1.15) : this.scaleOf(lines, fixedMax);
      const y = (v) => row.y1 - Math.min(v, top) / top * (row.y1 - row.y0 - 2) - 1;
      row.top = top;
      ctx.fillStyle = "#778"; ctx.textAlign = "left";
      ctx.fillText(top.toFixed(1), LEFT + 2, row.y0 + 6);
      if (extra && extra.before) extra.before(y);
      for (const l of lines) {
        ctx.strokeStyle = l.color; ctx.lineWidth = l.width || 1.5; ctx.setLineDash(l.dash || []);
        ctx.globalAlpha = l.alpha || 1;
        ctx.beginPath();
        let on = false;
        l.v.forEach((v, i) => {
          if (v === null) { on = false; return; }
          const px = this.x(s.t[i]), py = y(v);
          if (on) ctx.lineTo(px, py); else { ctx.moveTo(px, py); on = true; }
        });
        ctx.stroke();
        ctx.globalAlpha = 1; ctx.setLineDash([]);
      }
      // the key of the lines, at the right end
      let kx = this.layout.w - RIGHT - 4;
      ctx.textAlign = "right";
      for (const l of [...lines].reverse()) {
        if (!l.label) continue;
        ctx.fillStyle = l.color; ctx.fillText(l.label, kx, row.y0 + 7);
        kx -= ctx.measureText(l.label).width + 8;
      }
      ctx.textAlign = "left";
    }

    drawSpeeds(row) {
      const s = this.series, roles = s.roles || {};
      const lines = [];
      for (const [key, v] of Object.entries(s.speeds)) {
        const role = roles[key];
        if (role) lines.push({ v, color: ROLE_COLOR[role] || "#8fd3ff", label: role });
        else lines.push({ v, color: key.startsWith("yellow") ? "#ffd600" : "#6f93ff", alpha: 0.6, width: 1, label: key.startsWith("yellow") ? "opp" : "" });
      }
      const limit = s.limits.blue;
      this.drawLines(row, "speed [m/s]", lines, null, {
        top: limit,
        before: (y) => {
          const ctx = this.ctx;
          ctx.strokeStyle = "#ff5050"; ctx.lineWidth = 1; ctx.setLineDash([5, 3]);
          ctx.beginPath(); ctx.moveTo(LEFT, y(limit)); ctx.lineTo(this.layout.w - RIGHT, y(limit)); ctx.stroke();
          ctx.setLineDash([]);
          ctx.fillStyle = "#ff7070"; ctx.fillText(`limit ${limit.toFixed(1)}`, LEFT + 30, y(limit) - 6);
        },
      });
    }

    drawStates(row) {
      const ctx = this.ctx, s = this.series;
      this.frame(row, "");
      const names = Object.keys(s.states);
      const hh = (row.y1 - row.y0) / Math.max(1, names.length);
      names.forEach((name, k) => {
        const y0 = row.y0 + k * hh;
        ctx.fillStyle = "#aab"; ctx.textAlign = "right";
        ctx.fillText(name, LEFT - 4, y0 + hh / 2);
        ctx.textAlign = "left";
        for (const [a, b, v] of s.states[name]) {
          const x0 = this.x(s.t[a]), x1 = this.x(s.t[Math.min(b + 1, s.t.length - 1)]);
          ctx.fillStyle = stateColor(v); ctx.fillRect(x0, y0 + 1, Math.max(1, x1 - x0), hh - 2);
          if (x1 - x0 > ctx.measureText(v).width + 4) {
            ctx.fillStyle = "#fff"; ctx.fillText(v, x0 + 2, y0 + hh / 2);
          }
        }
      });
    }
  }

  // index of the next (dir > 0) or previous marker strictly after / before frame index `at`
  function jumpTarget(markers, at, dir) {
    if (!markers || !markers.length) return null;
    if (dir > 0) { for (const m of markers) if (m.index > at) return m; return null; }
    for (let i = markers.length - 1; i >= 0; i--) if (markers[i].index < at) return markers[i];
    return null;
  }

  window.sslParts = Object.assign(window.sslParts || {}, { Plots, jumpTarget, ROLE_COLOR, MARK_COLOR, MARK_LETTER });
})();
