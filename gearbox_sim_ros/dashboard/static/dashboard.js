// The gearbox dashboard page: receives frames (server-sent events) and draws
// them; sends control requests. Only this server is ever contacted.
"use strict";

const params = new URLSearchParams(location.search);
const TOKEN = params.get("token") || "";
const TRENDS = {
  rms: "RMS (m/s²)", kurtosis: "kurtosis", crest_factor: "crest factor",
  fm4: "FM4 (needs tacho)", f_r1_envelope: "envelope @ f_r1 (m/s²)",
};

// What the tests read: frames received, and the latest frame.
const dash = { frames: 0, lastFrame: null, controls: [], lastResult: null };
window.gearboxDashboard = dash;

const $ = (id) => document.getElementById(id);
let stream = null;

function decode(b64) {
  const bin = atob(b64);
  const bytes = new Uint8Array(bin.length);
  for (let i = 0; i < bin.length; i++) bytes[i] = bin.charCodeAt(i);
  return new Float32Array(bytes.buffer);
}

dash.waveform = () => {
  const f = dash.lastFrame;
  return f && f.waveform ? Array.from(decode(f.waveform.max)) : [];
};

async function post(path, body) {
  const headers = { "Content-Type": "application/json", "X-Gearbox-Dashboard": "1" };
  if (TOKEN) headers["X-Gearbox-Token"] = TOKEN;
  const response = await fetch(path, {
    method: "POST", headers, body: JSON.stringify({ ns: $("ns").value, ...body }),
  });
  const result = await response.json();
  dash.lastResult = result;
  return result;
}

function showResult(result, okText) {
  const el = $("result");
  if (result.ok) {
    el.className = "result ok";
    el.textContent = okText || result.message || "applied";
  } else {
    el.className = "result error";
    el.textContent = "rejected: " + (result.reasons || []).join("; ");
  }
}

// ------------------------------------------------------------ controls

function step(c) {
  if (c.integer) return 1;
  const span = c.high - c.low;
  return span > 0 ? Math.pow(10, Math.floor(Math.log10(span)) - 2) : 0.01;
}

function buildControls(controls) {
  const form = $("params");
  form.textContent = "";
  for (const c of controls) {
    const row = document.createElement("div");
    row.className = "param";
    row.dataset.name = c.name;
    const unit = c.unit ? ` [${c.unit}]` : "";
    const label = document.createElement("label");
    label.htmlFor = `p-${c.name}`;
    label.textContent = `${c.name}${unit}`;
    label.title = c.description;
    const range = document.createElement("input");
    range.type = "range"; range.id = `r-${c.name}`;
    range.min = c.low; range.max = c.high; range.step = step(c);
    const number = document.createElement("input");
    number.type = "number"; number.id = `p-${c.name}`; number.step = "any";
    number.title = `${c.low} … ${c.high}${unit}: ${c.description}`;
    const text = document.createElement("span");
    text.className = "range-text";
    text.textContent = `${c.low} … ${c.high}${unit}`;
    if (c.value !== null && c.value !== undefined) { range.value = c.value; number.value = c.value; }
    range.addEventListener("input", () => { number.value = range.value; row.classList.add("edited"); });
    number.addEventListener("input", () => { range.value = number.value; row.classList.add("edited"); });
    row.append(label, range, number, text);
    form.append(row);
  }
}

function updateControlValues(values) {
  for (const row of $("params").children) {
    const name = row.dataset.name;
    if (row.classList.contains("edited") || !(name in values)) continue;
    $(`p-${name}`).value = values[name];
    $(`r-${name}`).value = values[name];
  }
}

async function loadControls() {
  const ns = $("ns").value;
  const r = await fetch(`/api/controls?ns=${encodeURIComponent(ns)}`);
  const body = await r.json();
  dash.controls = body.controls;
  if (!$("params").children.length) buildControls(body.controls);
  else updateControlValues(Object.fromEntries(body.controls.map((c) => [c.name, c.value])));
  if (body.error) { $("result").className = "result error"; $("result").textContent = body.error; }
}

function edits() {
  const values = {};
  for (const row of $("params").querySelectorAll(".param.edited")) {
    const name = row.dataset.name;
    const control = dash.controls.find((c) => c.name === name);
    const v = Number($(`p-${name}`).value);
    values[name] = control && control.integer ? Math.round(v) : v;
  }
  return values;
}

async function apply() {
  const values = edits();
  if (!Object.keys(values).length) { showResult({ ok: true }, "nothing edited"); return; }
  const result = await post("/api/set", { values });
  showResult(result, "applied together: " + Object.entries(values).map(([k, v]) => `${k}=${v}`).join(", "));
  if (result.ok) {
    for (const row of $("params").querySelectorAll(".param.edited")) row.classList.remove("edited");
  }
  if (result.values) updateControlValues(result.values);
}

function revert() {
  for (const row of $("params").querySelectorAll(".param.edited")) row.classList.remove("edited");
  loadControls();
}

// ------------------------------------------------------------ drawing

function render(f) {
  const fault = $("fault");
  if (f.fault) {
    fault.textContent = `fault #${f.fault.id}: ${f.fault.label}`;
    fault.classList.toggle("faulty", f.fault.label !== "healthy");
  }
  const d = f.diagnostics || {};
  const age = f.age_s === null ? "no data yet" : f.age_s > 1.5 ? `no data for ${f.age_s.toFixed(1)} s` : "";
  $("timing").textContent = [
    d.real_time_factor ? `RTF ${Number(d.real_time_factor).toFixed(3)}` : "",
    d.lateness_p50_ms ? `lateness p50 ${Number(d.lateness_p50_ms).toFixed(2)} ms` : "",
    d.lateness_p99_ms ? `p99 ${Number(d.lateness_p99_ms).toFixed(2)} ms` : "",
    d.late_chunks !== undefined ? `late ${d.late_chunks}` : "",
    d.skipped_chunks !== undefined ? `skipped ${d.skipped_chunks}` : "",
    age,
  ].filter(Boolean).join(" · ");
  const rec = f.recording || {};
  $("record-state").textContent = rec.message || "";

  const channelSelect = $("channel");
  if (channelSelect.options.length !== f.channels.length) {
    channelSelect.textContent = "";
    for (const c of f.channels) channelSelect.add(new Option(c, c, false, c === f.channel));
  }
  const unit = f.units[f.channels.indexOf(f.channel)] || "";
  if (f.waveform) {
    const lo = decode(f.waveform.min), hi = decode(f.waveform.max);
    const dt = f.waveform.duration / hi.length;
    drawPlot($("waveform"), {
      title: `waveform ${f.channel}, last ${f.waveform.duration.toFixed(2)} s (min/max per column)`,
      x: [-f.waveform.duration, 0], xLabel: "s", yLabel: unit,
      series: [{ kind: "band", x0: -f.waveform.duration, dx: dt, lo, hi }],
    });
  }
  // spectra and trends change less often than the waveform: redraw them only then
  const slowKey = `${f.spectra_version}|${f.channel}|${JSON.stringify((f.spectrum || {}).marks || [])}|` +
    `${(f.trends || {}).points ? f.trends.points.length + ":" + (f.trends.points.at(-1) || {}).t_ns : ""}|` +
    `${(f.timeline || []).length}`;
  const redrawSlow = slowKey !== dash.slowKey || dash.frames % 10 === 0;
  dash.slowKey = slowKey;
  if (redrawSlow) drawSlow(f, unit);
}

function drawSlow(f, unit) {
  if (f.spectrum) {
    const a = decode(f.spectrum.amp);
    const db = Array.from(a, (v) => 20 * Math.log10(Math.max(v, 1e-9)));
    const top = Math.max(...db);
    drawPlot($("spectrum"), {
      title: "amplitude spectrum (1 s, Hann), GMF harmonics and GMF ± k·f_r1 marked",
      x: [0, a.length * f.spectrum.df], y: [top - 100, top + 5], xLabel: "Hz",
      yLabel: `dB re 1 ${unit}`, marks: f.spectrum.marks,
      series: [{ kind: "line", x0: 0, dx: f.spectrum.df, y: db }],
    });
  }
  if (f.envelope) {
    const e = decode(f.envelope.amp);
    const edb = Array.from(e, (v) => 10 * Math.log10(Math.max(v, 1e-12)));  // a power: 10 log10
    const etop = Math.max(...edb);
    drawPlot($("envelope"), {
      title: "squared-envelope spectrum (1 s); f_r1, f_r2, BPFO, BPFI, FTF marked",
      x: [0, e.length * f.envelope.df], y: [etop - 60, etop + 3], xLabel: "Hz",
      yLabel: `dB re 1 (${unit})²`, marks: f.envelope.marks,
      series: [{ kind: "line", x0: 0, dx: f.envelope.df, y: edb }],
    });
  }
  const tr = f.trends || { points: [] };
  const pts = tr.points;
  const tEnd = pts.length ? pts[pts.length - 1].t_ns : 0;
  for (const [name, title] of Object.entries(TRENDS)) {
    const xs = pts.map((p) => (p.t_ns - tEnd) / 1e9);
    const ys = pts.map((p) => (name in p ? p[name] : null));
    drawPlot($(`trend-${name}`), {
      title, x: [Math.min(-10, xs.length ? xs[0] : -10), 0], xLabel: "s",
      series: [{ kind: "xy", x: xs, y: ys }],
    });
  }
  $("trend-source").textContent = tr.source === "monitor"
    ? `indicators from the monitor node (${tr.channel}, 1 s windows)`
    : `indicators computed in the dashboard (${tr.channel}, 1 s windows every 1 s); start gearbox_monitor_node to use its values`;
  drawTimeline($("timeline"), f.timeline || [], f.stamp_ns);
}

// ------------------------------------------------------------ stream

function connect() {
  if (stream) stream.close();
  const q = new URLSearchParams({ ns: $("ns").value, window: $("window").value });
  if ($("channel").value) q.set("channel", $("channel").value);
  stream = new EventSource(`/api/stream?${q}`);
  stream.addEventListener("frame", (event) => {
    const f = JSON.parse(event.data);
    dash.lastFrame = f;
    dash.frames += 1;
    render(f);
  });
}

async function start() {
  const r = await fetch("/api/simulators");
  const body = await r.json();
  for (const s of body.simulators) $("ns").add(new Option(`${s.namespace} (${s.node})`, s.namespace));
  $("ns").addEventListener("change", () => { $("params").textContent = ""; $("channel").textContent = ""; loadControls(); connect(); });
  $("channel").addEventListener("change", connect);
  $("window").addEventListener("change", connect);
  $("apply").addEventListener("click", apply);
  $("revert").addEventListener("click", revert);
  $("scenario-start").addEventListener("click", async () => {
    showResult(await post("/api/scenario", { yaml: $("scenario").value }));
  });
  $("record-start").addEventListener("click", async () => {
    showResult(await post("/api/record", { action: "start", directory: $("record-dir").value }));
  });
  $("record-stop").addEventListener("click", async () => {
    showResult(await post("/api/record", { action: "stop" }));
  });
  $("reset").addEventListener("click", async () => { showResult(await post("/api/reset", {})); loadControls(); });
  connect();
  await loadControls();
  setInterval(loadControls, 2000);
}

start();
