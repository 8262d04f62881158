// Label placement for the viewer's canvases: each label goes to the first of a ring of candidate
// spots around its anchor that overlaps no label placed before it and no obstacle (robot bodies);
// a label that fits nowhere is drawn at its first spot if it must be shown, else left out (and
// counted). Labels placed away from their anchor get a thin leader line back to it.
"use strict";

(function () {
  function overlaps(a, b) {
    return a.x < b.x + b.w && b.x < a.x + a.w && a.y < b.y + b.h && b.y < a.y + a.h;
  }

  class LabelPlacer {
    constructor(ctx, bounds) {
      this.ctx = ctx;
      this.bounds = bounds; // {x, y, w, h}: labels stay inside
      this.placed = [];     // {text, x, y, w, h, ax, ay}: x, y is the top left of the text box
      this.obstacles = [];  // {x, y, w, h}
      this.hidden = 0;
    }

    block(x, y, w, h) { this.obstacles.push({ x, y, w, h }); }

    blockDisc(cx, cy, r) { this.block(cx - r, cy - r, 2 * r, 2 * r); }

    free(box) {
      const b = this.bounds;
      if (box.x < b.x || box.y < b.y || box.x + box.w > b.x + b.w || box.y + box.h > b.y + b.h) return false;
      for (const p of this.placed) if (overlaps(box, p)) return false;
      for (const o of this.obstacles) if (overlaps(box, o)) return false;
      return true;
    }

    // place text near (ax, ay); opts: {dx, dy: preferred offset of the box's top left from the anchor,
    // must: draw even where it overlaps, font, fill, stroke (outline colour), back (box colour)}
    place(text, ax, ay, opts = {}) {
      const ctx = this.ctx;
      if (opts.font) ctx.font = opts.font;
      const m = ctx.measureText(text);
      const h = opts.height || Math.ceil((m.actualBoundingBoxAscent || 9) + (m.actualBoundingBoxDescent || 3)) + 2;
      const w = Math.ceil(m.width) + 4;
      const dx = opts.dx !== undefined ? opts.dx : 6, dy = opts.dy !== undefined ? opts.dy : -h - 2;
      const cands = [[dx, dy]];
      for (const r of [1, 2, 3]) {
        const s = r * (h + 2);
        cands.push([dx, dy + s], [dx, dy - s], [-w - 6, dy], [-w - 6, dy + s], [-w - 6, dy - s],
          [-w / 2, dy - s], [-w / 2, dy + s + h]);
      }
      let box = null;
      for (const [ox, oy] of cands) {
        const b = { x: ax + ox, y: ay + oy, w, h };
        if (this.free(b)) { box = b; break; }
      }
      if (!box) {
        if (!opts.must) { this.hidden++; return null; }
        box = { x: ax + dx, y: ay + dy, w, h };
      }
      const far = Math.hypot(box.x + w / 2 - ax, box.y + h / 2 - ay) > Math.max(18, w / 2 + h);
      ctx.save();
      if (far) {
        ctx.strokeStyle = opts.fill || "#fff"; ctx.globalAlpha = 0.5; ctx.lineWidth = 1; ctx.setLineDash([]);
        const nx = Math.min(Math.max(ax, box.x), box.x + w), ny = Math.min(Math.max(ay, box.y), box.y + h);
        ctx.beginPath(); ctx.moveTo(ax, ay); ctx.lineTo(nx, ny); ctx.stroke();
        ctx.globalAlpha = 1;
      }
      if (opts.back) { ctx.fillStyle = opts.back; ctx.fillRect(box.x, box.y, w, h); }
      ctx.textBaseline = "top"; ctx.textAlign = "left";
      if (opts.stroke) { ctx.strokeStyle = opts.stroke; ctx.lineWidth = 3; ctx.strokeText(text, box.x + 2, box.y + 1); }
      ctx.fillStyle = opts.fill || "#fff";
      ctx.fillText(text, box.x + 2, box.y + 1);
      ctx.restore();
      const placed = { text, ...box, ax, ay };
      this.placed.push(placed);
      return placed;
    }
  }

  window.sslParts = Object.assign(window.sslParts || {}, { LabelPlacer, overlaps });
})();
