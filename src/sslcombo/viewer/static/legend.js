// The legend: one row per thing drawn on the field (a swatch as it is drawn, and its meaning),
// grouped by overlay; only the overlays that are on are listed. The rows come from app.js
// (legendEntries), the shapes' colours and labels from the frame shown.
"use strict";

(function () {
  const ROW = 17, SW = 26;

  function drawSwatch(ctx, e, x, y) {
    const cy = y + ROW / 2;
    ctx.save();
    ctx.strokeStyle = e.color; ctx.fillStyle = e.color; ctx.lineWidth = e.width || 2;
    if (e.swatch === "fill") {
      ctx.globalAlpha = e.alpha || 1; ctx.fillRect(x, y + 3, SW, ROW - 6);
    } else if (e.swatch === "line" || e.swatch === "dash") {
      if (e.swatch === "dash") ctx.setLineDash(e.dash || [5, 3]);
      ctx.beginPath(); ctx.moveTo(x, cy); ctx.lineTo(x + SW, cy); ctx.stroke();
    } else if (e.swatch === "dot") {
      ctx.beginPath(); ctx.arc(x + SW / 2, cy, e.r || 4, 0, 2 * Math.PI); ctx.fill();
    } else if (e.swatch === "ring") {
      ctx.beginPath(); ctx.arc(x + SW / 2, cy, e.r || 6, 0, 2 * Math.PI); ctx.stroke();
    } else if (e.swatch === "cross") {
      const r = 4; ctx.beginPath();
      ctx.moveTo(x + SW / 2 - r, cy - r); ctx.lineTo(x + SW / 2 + r, cy + r);
      ctx.moveTo(x + SW / 2 + r, cy - r); ctx.lineTo(x + SW / 2 - r, cy + r); ctx.stroke();
    } else if (e.swatch === "gradient") {
      const g = ctx.createLinearGradient(x, 0, x + SW, 0);
      g.addColorStop(0, e.from); g.addColorStop(1, e.color);
      ctx.fillStyle = g; ctx.fillRect(x, y + 3, SW, ROW - 6);
    } else if (e.swatch === "text") {
      ctx.font = "bold 11px sans-serif"; ctx.textBaseline = "middle"; ctx.fillText(e.text, x + 2, cy);
    } else if (e.swatch === "box") {
      ctx.fillStyle = "rgba(0,0,0,0.55)"; ctx.fillRect(x, y + 3, SW, ROW - 6);
      ctx.fillStyle = "#fff"; ctx.font = "9px sans-serif"; ctx.textBaseline = "middle"; ctx.fillText("abc", x + 4, cy);
    }
    ctx.restore();
  }

  // entries: [{group, swatch, color, label, ...}] -> draws them; returns [{group, label, y, h, sx, sw}]
  let lastKey = null, lastRows = [];
  function drawLegend(canvas, entries) {
    const dpr = window.devicePixelRatio || 1;
    const key = JSON.stringify(entries) + dpr + canvas.getBoundingClientRect().width;
    if (key === lastKey) return lastRows;  // unchanged: the frame's shapes are mostly the same
    lastKey = key;
    const width = canvas.getBoundingClientRect().width || 236;
    let groups = 0, last = null;
    for (const e of entries) if (e.group !== last) { groups++; last = e.group; }
    const height = entries.length * ROW + groups * 14 + 4;
    canvas.style.height = `${height}px`;
    if (canvas.width !== Math.round(width * dpr) || canvas.height !== Math.round(height * dpr)) {
      canvas.width = Math.round(width * dpr); canvas.height = Math.round(height * dpr);
    }
    const ctx = canvas.getContext("2d");
    ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    ctx.clearRect(0, 0, width, height);
    ctx.fillStyle = "#2f7a34"; // the swatches sit on grass, as on the field
    const rows = [];
    let y = 0;
    last = null;
    for (const e of entries) {
      if (e.group !== last) {
        ctx.fillStyle = "#9aa"; ctx.font = "10px sans-serif"; ctx.textBaseline = "top";
        ctx.fillText(e.group, 0, y + 2);
        y += 14; last = e.group;
      }
      ctx.fillStyle = "#2f7a34"; ctx.fillRect(0, y + 1, SW + 6, ROW - 2);
      drawSwatch(ctx, e, 3, y);
      ctx.fillStyle = "#ddd"; ctx.font = "11px sans-serif"; ctx.textBaseline = "middle";
      let text = e.label;
      while (text.length > 4 && ctx.measureText(text).width > width - SW - 12) text = text.slice(0, -2) + "…";
      ctx.fillText(text, SW + 10, y + ROW / 2);
      rows.push({ group: e.group, label: e.label, y, h: ROW, sx: 3, sw: SW });
      y += ROW;
    }
    lastRows = rows;
    return rows;
  }

  // a label without its numbers ("meet t=1.18s (in 0.17s)" -> "meet"), for the legend's rows
  function legendLabel(label) {
    if (!label) return "";
    const cut = label.search(/[0-9=(]/);
    return (cut > 0 ? label.slice(0, cut) : label).replace(/[\s:]+$/, "").trim();
  }

  window.sslParts = Object.assign(window.sslParts || {}, { drawLegend, legendLabel, LEGEND_ROW: ROW });
})();
