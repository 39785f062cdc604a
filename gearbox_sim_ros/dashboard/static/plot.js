// Small canvas plots for the gearbox dashboard (no library, nothing fetched).
// drawPlot(canvas, spec): axes with round-number ticks, series as lines or
// min/max bands, and vertical frequency marks with labels.
"use strict";

const PLOT_COLORS = {
  axis: "#8a94a6", grid: "#2a3140", text: "#c9d1de", line: "#4fc3f7",
  band: "rgba(79,195,247,0.55)", gmf: "#ffb74d", sideband: "rgba(255,183,77,0.45)",
  f_r1: "#e57373", f_r2: "#ba68c8", shaft1_bpfo: "#81c784", shaft1_bpfi: "#4db6ac",
  shaft1_ftf: "#fff176",
};

function niceStep(span, count) {
  const raw = span / Math.max(1, count);
  const mag = Math.pow(10, Math.floor(Math.log10(raw)));
  const norm = raw / mag;
  const step = norm < 1.5 ? 1 : norm < 3 ? 2 : norm < 7 ? 5 : 10;
  return step * mag;
}

function formatTick(v, step) {
  if (Math.abs(v) < 1e-6 * step) return "0";
  const digits = Math.max(0, -Math.floor(Math.log10(step) + 1e-9));
  if (Math.abs(v) >= 1e4 || Math.abs(v) < 1e-3) return v.toExponential(1);
  return v.toFixed(Math.min(6, digits));
}

function fitCanvas(canvas) {
  const ratio = window.devicePixelRatio || 1;
  const w = canvas.clientWidth, h = canvas.clientHeight;
  if (canvas.width !== Math.round(w * ratio) || canvas.height !== Math.round(h * ratio)) {
    canvas.width = Math.round(w * ratio);
    canvas.height = Math.round(h * ratio);
  }
  const ctx = canvas.getContext("2d");
  ctx.setTransform(ratio, 0, 0, ratio, 0, 0);
  return { ctx, w, h };
}

// spec: {x: [min, max], y: [min, max] (optional: from the data), xLabel, yLabel,
//        series: [{kind: "line", x0, dx, y} | {kind: "band", x0, dx, lo, hi} |
//                 {kind: "xy", x: [], y: [], color}],
//        marks: [{hz, label, kind}], title}
function drawPlot(canvas, spec) {
  const { ctx, w, h } = fitCanvas(canvas);
  const pad = { l: 58, r: 10, t: 18, b: 30 };
  ctx.clearRect(0, 0, w, h);
  ctx.font = "11px sans-serif";
  let [ymin, ymax] = spec.y || [Infinity, -Infinity];
  if (!spec.y) {
    for (const s of spec.series) {
      const arrays = s.kind === "band" ? [s.lo, s.hi] : [s.y];
      for (const a of arrays) for (let i = 0; i < a.length; i++) {
        const v = a[i];
        if (v === null || !isFinite(v)) continue;
        if (v < ymin) ymin = v;
        if (v > ymax) ymax = v;
      }
    }
    if (!isFinite(ymin)) { ymin = 0; ymax = 1; }
    if (ymax - ymin < 1e-12) { ymax += 0.5 * (Math.abs(ymax) || 1); ymin -= 0.5 * (Math.abs(ymin) || 1); }
    const m = 0.05 * (ymax - ymin);
    ymin -= m; ymax += m;
  }
  const [xmin, xmax] = spec.x;
  const px = (x) => pad.l + (x - xmin) / (xmax - xmin) * (w - pad.l - pad.r);
  const py = (y) => h - pad.b - (y - ymin) / (ymax - ymin) * (h - pad.t - pad.b);

  // grid and ticks
  ctx.strokeStyle = PLOT_COLORS.grid; ctx.fillStyle = PLOT_COLORS.text; ctx.lineWidth = 1;
  const xs = niceStep(xmax - xmin, Math.max(2, (w - pad.l) / 90));
  ctx.textAlign = "center"; ctx.textBaseline = "top";
  for (let x = Math.ceil(xmin / xs) * xs; x <= xmax + 1e-9 * xs; x += xs) {
    ctx.beginPath(); ctx.moveTo(px(x), pad.t); ctx.lineTo(px(x), h - pad.b); ctx.stroke();
    ctx.fillText(formatTick(x, xs), px(x), h - pad.b + 3);
  }
  const ys = niceStep(ymax - ymin, Math.max(2, (h - pad.t - pad.b) / 35));
  ctx.textAlign = "right"; ctx.textBaseline = "middle";
  for (let y = Math.ceil(ymin / ys) * ys; y <= ymax + 1e-9 * ys; y += ys) {
    ctx.beginPath(); ctx.moveTo(pad.l, py(y)); ctx.lineTo(w - pad.r, py(y)); ctx.stroke();
    ctx.fillText(formatTick(y, ys), pad.l - 4, py(y));
  }
  ctx.strokeStyle = PLOT_COLORS.axis;
  ctx.strokeRect(pad.l, pad.t, w - pad.l - pad.r, h - pad.t - pad.b);
  ctx.textAlign = "left"; ctx.textBaseline = "top";
  if (spec.title) ctx.fillText(spec.title, pad.l, 2);
  ctx.textAlign = "right";
  if (spec.xLabel) ctx.fillText(spec.xLabel, w - pad.r, h - 13);
  ctx.save();
  ctx.translate(10, pad.t + (h - pad.t - pad.b) / 2); ctx.rotate(-Math.PI / 2);
  ctx.textAlign = "center"; if (spec.yLabel) ctx.fillText(spec.yLabel, 0, 0);
  ctx.restore();

  ctx.save();
  ctx.beginPath(); ctx.rect(pad.l, pad.t, w - pad.l - pad.r, h - pad.t - pad.b); ctx.clip();
  // marks under the data
  let labelRow = 0;
  for (const mk of spec.marks || []) {
    if (mk.hz < xmin || mk.hz > xmax) continue;
    const color = PLOT_COLORS[mk.kind] || PLOT_COLORS.gmf;
    ctx.strokeStyle = color; ctx.setLineDash(mk.kind === "sideband" ? [2, 3] : [5, 3]);
    ctx.beginPath(); ctx.moveTo(px(mk.hz), pad.t); ctx.lineTo(px(mk.hz), h - pad.b); ctx.stroke();
    ctx.setLineDash([]);
    if (mk.kind !== "sideband") {
      ctx.fillStyle = color; ctx.textAlign = "left"; ctx.textBaseline = "top";
      ctx.fillText(mk.label, px(mk.hz) + 2, pad.t + 2 + 12 * (labelRow++ % 3));
    }
  }
  for (const s of spec.series) {
    if (s.kind === "band") {
      ctx.fillStyle = PLOT_COLORS.band; ctx.strokeStyle = PLOT_COLORS.line;
      ctx.beginPath();
      for (let i = 0; i < s.hi.length; i++) {
        const x = px(s.x0 + i * s.dx);
        ctx.moveTo(x, py(s.hi[i])); ctx.lineTo(x, py(s.lo[i]) + 0.5);
      }
      ctx.stroke();
    } else {
      ctx.strokeStyle = s.color || PLOT_COLORS.line; ctx.lineWidth = 1.2;
      ctx.beginPath();
      let pen = false;
      const n = s.kind === "xy" ? s.x.length : s.y.length;
      for (let i = 0; i < n; i++) {
        const v = s.y[i];
        if (v === null || !isFinite(v)) { pen = false; continue; }
        const x = px(s.kind === "xy" ? s.x[i] : s.x0 + i * s.dx);
        if (pen) ctx.lineTo(x, py(v)); else { ctx.moveTo(x, py(v)); pen = true; }
      }
      ctx.stroke(); ctx.lineWidth = 1;
    }
  }
  ctx.restore();
}

// The fault-state timeline: one coloured segment per state, labelled.
function drawTimeline(canvas, timeline, nowNs) {
  const { ctx, w, h } = fitCanvas(canvas);
  ctx.clearRect(0, 0, w, h);
  ctx.font = "11px sans-serif";
  if (!timeline.length) return;
  const t0 = timeline[0].stamp_ns, t1 = Math.max(nowNs, t0 + 1e9);
  const px = (t) => 8 + (t - t0) / (t1 - t0) * (w - 16);
  const palette = ["#4caf50", "#ff9800", "#f44336", "#9c27b0", "#2196f3", "#ffeb3b"];
  for (let i = 0; i < timeline.length; i++) {
    const a = timeline[i], b = timeline[i + 1];
    const x0 = px(a.stamp_ns), x1 = b ? px(b.stamp_ns) : px(t1);
    ctx.fillStyle = a.label === "healthy" ? "#2e7d32" : palette[(a.id % 5) + 1];
    ctx.fillRect(x0, 6, Math.max(2, x1 - x0), 18);
    ctx.fillStyle = PLOT_COLORS.text; ctx.textBaseline = "top"; ctx.textAlign = "left";
    ctx.fillText(`#${a.id} ${a.label}`.slice(0, Math.max(4, Math.floor((x1 - x0) / 6))), x0 + 2, 28);
  }
  ctx.fillStyle = PLOT_COLORS.axis; ctx.textAlign = "right";
  ctx.fillText(`${((t1 - t0) / 1e9).toFixed(1)} s`, w - 8, h - 12);
}
