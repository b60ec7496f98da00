// smallsize view: draws the field, robots, ball, referee state and heading errors.
// World frame as SSL-Vision's (m, rad; x right, y up on screen); no dependencies.
"use strict";

const ROBOT_RADIUS_M = 0.09;
const BALL_RADIUS_M = 0.0215;
const ARROW_M = 0.16;
const PLOT_WINDOW_S = 10;
const STALE_S = 1.0;
const PLOT_PERIOD_MS = 100;                        // the plot is redrawn at most at 10 Hz
const TEAM_COLORS = { blue: "#2f7fe0", yellow: "#f0d000" };

const view = {
  mode: null, field: null, frame: null, recording: null, index: 0,
  playing: false, speed: 1, playTime: 0, lastTick: null, frames: 0,
  ageS: null, history: new Map(), transform: null, connected: false,
  dirty: true,                                     // draw at the next animation frame
  plotDirty: true, lastPlotMs: -Infinity,
};

const $ = (id) => document.getElementById(id);
const fieldCanvas = $("field");
const plotCanvas = $("plot");

// ------------------------------------------------------------------ transform

function computeTransform() {
  const f = view.field;
  const w = fieldCanvas.clientWidth, h = fieldCanvas.clientHeight;
  const halfX = f ? f.length_m / 2 + Math.max(f.boundary_width_m, f.goal_depth_m) : 5;
  const halfY = f ? f.width_m / 2 + f.boundary_width_m : 3.5;
  const scale = Math.min(w / (2 * halfX), h / (2 * halfY));
  return { scale, cx: w / 2, cy: h / 2 };
}

/** World (m) → canvas CSS pixels. */
function worldToPixel(x, y) {
  const t = view.transform || computeTransform();
  return [t.cx + x * t.scale, t.cy - y * t.scale];
}

function resizeCanvas(canvas) {
  const dpr = window.devicePixelRatio || 1;
  const w = Math.max(1, Math.round(canvas.clientWidth * dpr));
  const h = Math.max(1, Math.round(canvas.clientHeight * dpr));
  if (canvas.width !== w || canvas.height !== h) { canvas.width = w; canvas.height = h; }
  const ctx = canvas.getContext("2d");
  ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
  return ctx;
}

// ------------------------------------------------------------------ drawing

function drawField(ctx) {
  const f = view.field, t = view.transform;
  ctx.fillStyle = "#1f6b2c";
  ctx.fillRect(0, 0, fieldCanvas.clientWidth, fieldCanvas.clientHeight);
  if (!f) return;
  ctx.strokeStyle = "#f2f2f2";
  ctx.lineCap = "butt";
  for (const [x1, y1, x2, y2, thick] of f.lines) {
    const [a, b] = worldToPixel(x1, y1), [c, d] = worldToPixel(x2, y2);
    ctx.lineWidth = Math.max(1, thick * t.scale);
    ctx.beginPath(); ctx.moveTo(a, b); ctx.lineTo(c, d); ctx.stroke();
  }
  for (const [cx, cy, r, a1, a2, thick] of f.arcs) {
    const [px, py] = worldToPixel(cx, cy);
    ctx.lineWidth = Math.max(1, thick * t.scale);
    // canvas angles run clockwise on screen: negate the world's counter-clockwise angles
    ctx.beginPath(); ctx.arc(px, py, r * t.scale, -a1, -a2, true); ctx.stroke();
  }
  ctx.strokeStyle = "#202020";
  ctx.lineWidth = Math.max(2, 0.02 * t.scale);
  for (const side of [-1, 1]) {           // goals: the mouth on the goal line, depth outside
    const gx = side * f.length_m / 2, hw = f.goal_width_m / 2, d = side * f.goal_depth_m;
    const pts = [[gx, -hw], [gx + d, -hw], [gx + d, hw], [gx, hw]].map(([x, y]) => worldToPixel(x, y));
    ctx.beginPath(); ctx.moveTo(...pts[0]);
    for (const p of pts.slice(1)) ctx.lineTo(...p);
    ctx.stroke();
  }
}

function arrow(ctx, x, y, theta, color, dashed, width) {   // from the robot's edge outwards
  const c = Math.cos(theta), s0 = Math.sin(theta);
  const [px, py] = worldToPixel(x + ROBOT_RADIUS_M * c, y + ROBOT_RADIUS_M * s0);
  const [qx, qy] = worldToPixel(x + (ROBOT_RADIUS_M + ARROW_M) * c, y + (ROBOT_RADIUS_M + ARROW_M) * s0);
  ctx.strokeStyle = color; ctx.lineWidth = width;
  ctx.setLineDash(dashed ? [4, 3] : []);
  ctx.beginPath(); ctx.moveTo(px, py); ctx.lineTo(qx, qy); ctx.stroke();
  ctx.setLineDash([]);
  const a = Math.atan2(qy - py, qx - px), s = 6;
  ctx.fillStyle = color; ctx.beginPath(); ctx.moveTo(qx, qy);
  ctx.lineTo(qx - s * Math.cos(a - 0.45), qy - s * Math.sin(a - 0.45));
  ctx.lineTo(qx - s * Math.cos(a + 0.45), qy - s * Math.sin(a + 0.45));
  ctx.closePath(); ctx.fill();
}

function drawFrame(ctx) {
  const fr = view.frame, t = view.transform;
  if (!fr) return;
  const r = Math.max(3, ROBOT_RADIUS_M * t.scale);
  for (const rb of fr.robots) {
    const [px, py] = worldToPixel(rb.x, rb.y);
    ctx.fillStyle = TEAM_COLORS[rb.team] || "#999";
    ctx.strokeStyle = "#111"; ctx.lineWidth = 1.5;
    ctx.beginPath(); ctx.arc(px, py, r, 0, 2 * Math.PI); ctx.fill(); ctx.stroke();
    if (rb.th !== null) arrow(ctx, rb.x, rb.y, rb.th, "#ffffff", false, 3);
    if (rb.est !== null) arrow(ctx, rb.x, rb.y, rb.est, "#ff3df2", true, 1.5);
    ctx.fillStyle = rb.team === "yellow" ? "#111" : "#fff";
    ctx.font = `bold ${Math.max(9, Math.round(r * 1.1))}px system-ui`;
    ctx.textAlign = "center"; ctx.textBaseline = "middle";
    ctx.fillText(String(rb.id), px, py);
  }
  for (const [bx, by] of fr.balls) {
    const [px, py] = worldToPixel(bx, by);
    ctx.fillStyle = "#ff8c00"; ctx.strokeStyle = "#000"; ctx.lineWidth = 1;
    ctx.beginPath(); ctx.arc(px, py, Math.max(3, BALL_RADIUS_M * t.scale), 0, 2 * Math.PI);
    ctx.fill(); ctx.stroke();
  }
}

function robotColor(team, id) {
  const hue = team === "blue" ? 200 + 12 * id : 40 + 8 * id;
  return `hsl(${hue % 360}, 85%, ${team === "blue" ? 60 : 55}%)`;
}

function drawPlot() {
  const ctx = resizeCanvas(plotCanvas);
  const w = plotCanvas.clientWidth, h = plotCanvas.clientHeight;
  ctx.fillStyle = "#1e2022"; ctx.fillRect(0, 0, w, h);
  const now = view.frame ? view.frame.t_s : 0;
  let top = 2;
  for (const pts of view.history.values()) for (const [, e] of pts) top = Math.max(top, e);
  top = Math.ceil(top);
  ctx.strokeStyle = "#444"; ctx.lineWidth = 1; ctx.fillStyle = "#999"; ctx.font = "11px system-ui";
  for (const frac of [0, 0.5, 1]) {
    const y = h - 14 - frac * (h - 24);
    ctx.beginPath(); ctx.moveTo(28, y); ctx.lineTo(w, y); ctx.stroke();
    ctx.fillText((frac * top).toFixed(1), 2, y + 4);
  }
  const legend = [];
  for (const [key, pts] of view.history) {
    const [team, id] = key.split("/");
    ctx.strokeStyle = robotColor(team, Number(id)); ctx.lineWidth = 1.5; ctx.beginPath();
    pts.forEach(([ts, e], i) => {
      const x = 28 + (w - 28) * (1 - (now - ts) / PLOT_WINDOW_S);
      const y = h - 14 - (e / top) * (h - 24);
      if (i === 0) ctx.moveTo(x, y); else ctx.lineTo(x, y);
    });
    ctx.stroke();
    if (pts.length) legend.push(`${key} ${pts[pts.length - 1][1].toFixed(2)}°`);
  }
  $("plot-legend").textContent = legend.length ? legend.join("   ")
    : "no believed headings in this source";
}

function pushHistory(frame) {
  for (const rb of frame.robots) {
    if (rb.err === null || rb.err === undefined) continue;
    const key = `${rb.team}/${rb.id}`;
    if (!view.history.has(key)) view.history.set(key, []);
    const pts = view.history.get(key);
    if (pts.length && pts[pts.length - 1][0] > frame.t_s) pts.length = 0;  // time went back
    pts.push([frame.t_s, Math.abs(rb.err) * 180 / Math.PI]);
    while (pts.length && pts[0][0] < frame.t_s - PLOT_WINDOW_S) pts.shift();
  }
}

function rebuildHistory(index) {                     // log mode: the 10 s up to the frame
  view.history = new Map();
  const frames = view.recording.frames, t = frames[index].t_s;
  let i = index;
  while (i > 0 && frames[i - 1].t_s >= t - PLOT_WINDOW_S) i--;
  for (; i <= index; i++) pushHistory(frames[i]);
}

function fmtTime(s) {
  if (s === null || s === undefined) return "–";
  const sign = s < 0 ? "−" : "", a = Math.abs(s);
  return `${sign}${Math.floor(a / 60)}:${(a % 60).toFixed(1).padStart(4, "0")}`;
}

function showReferee(ref) {
  if (!ref) return;
  $("blue-name").textContent = ref.blue.name || "Blue";
  $("yellow-name").textContent = ref.yellow.name || "Yellow";
  $("score").textContent = `${ref.blue.score} : ${ref.yellow.score}`;
  $("stage").textContent = ref.stage;
  $("command").textContent = ref.command;
  $("time-left").textContent = fmtTime(ref.time_left_s);
  $("next-command").textContent = ref.next_command || "–";
  $("cards").textContent = `yellow ${ref.blue.yellow_cards}/${ref.yellow.yellow_cards}, ` +
    `red ${ref.blue.red_cards}/${ref.yellow.red_cards}`;
  const list = $("game-events");
  const text = ref.events.join("|");
  if (list.dataset.text !== text) {
    list.dataset.text = text;
    list.replaceChildren(...ref.events.slice().reverse().map((e) => {
      const li = document.createElement("li"); li.textContent = e; return li;
    }));
  }
}

function showStatus() {
  const el = $("status");
  if (view.mode === "log") {
    const n = view.recording ? view.recording.frames.length : 0;
    el.textContent = `log: frame ${view.index + 1} / ${n}`;
    el.classList.remove("stale");
    return;
  }
  if (!view.connected) { el.textContent = "disconnected: retrying…"; el.classList.add("stale"); return; }
  if (view.ageS === null || view.frame === null) { el.textContent = "live: waiting for vision…"; el.classList.add("stale"); return; }
  const stale = view.ageS > STALE_S;
  el.textContent = stale ? `live: no data for ${view.ageS.toFixed(1)} s` : `live: ${view.frames} frames`;
  el.classList.toggle("stale", stale);
}

function render(now) {
  const ctx = resizeCanvas(fieldCanvas);
  view.transform = computeTransform();
  drawField(ctx);
  drawFrame(ctx);
  if (view.plotDirty || now - view.lastPlotMs >= PLOT_PERIOD_MS) {
    drawPlot(); view.plotDirty = false; view.lastPlotMs = now;
  }
  showStatus();
}

// ------------------------------------------------------------------ log transport

function seek(index) {
  const frames = view.recording.frames;
  view.index = Math.max(0, Math.min(frames.length - 1, index));
  view.frame = frames[view.index];
  view.playTime = view.frame.t_s;
  $("timeline").value = String(view.index);
  $("clock").textContent = `${(view.frame.t_s - frames[0].t_s).toFixed(2)} s`;
  showReferee(view.frame.referee);
  rebuildHistory(view.index);
  view.dirty = true; view.plotDirty = true;
}

function indexAt(t) {                                 // last frame with t_s <= t
  const frames = view.recording.frames;
  let lo = 0, hi = frames.length - 1;
  while (lo < hi) { const mid = (lo + hi + 1) >> 1; if (frames[mid].t_s <= t) lo = mid; else hi = mid - 1; }
  return lo;
}

function setPlaying(on) {
  view.playing = on;
  $("play").textContent = on ? "⏸" : "▶";
  view.lastTick = null;
}

function tick(now) {                                 // draws only when something changed
  if (view.mode === "log" && view.playing && view.recording) {
    if (view.lastTick !== null) {
      view.playTime += (now - view.lastTick) / 1000 * view.speed;
      const frames = view.recording.frames;
      const i = indexAt(view.playTime);
      if (i !== view.index) {
        const t = view.playTime;
        for (let k = view.index + 1; k <= i; k++) pushHistory(frames[k]);
        view.index = i; view.frame = frames[i];
        $("timeline").value = String(i);
        $("clock").textContent = `${(view.frame.t_s - frames[0].t_s).toFixed(2)} s`;
        showReferee(view.frame.referee);
        view.playTime = t;
      }
      if (i >= frames.length - 1) setPlaying(false);
    }
    view.lastTick = now;
    view.dirty = true;
  }
  if (view.dirty) { view.dirty = false; render(now); }
  requestAnimationFrame(tick);
}

function jumpEvent(direction) {
  const events = view.recording.events;
  const found = direction > 0 ? events.find((e) => e.index > view.index)
    : [...events].reverse().find((e) => e.index < view.index);
  if (found) seek(found.index);
}

function setupTransport(rec) {
  document.body.classList.remove("live");
  $("transport").hidden = false;
  const tl = $("timeline");
  tl.max = String(rec.frames.length - 1);
  tl.addEventListener("input", () => seek(Number(tl.value)));
  $("play").addEventListener("click", () => {
    if (!view.playing && view.index >= rec.frames.length - 1) seek(0);
    setPlaying(!view.playing);
  });
  $("step-back").addEventListener("click", () => { setPlaying(false); seek(view.index - 1); });
  $("step-forward").addEventListener("click", () => { setPlaying(false); seek(view.index + 1); });
  $("speed").addEventListener("change", (e) => { view.speed = Number(e.target.value); });
  const sel = $("events");
  for (const ev of rec.events) {
    const o = document.createElement("option");
    o.value = String(ev.index);
    o.textContent = `${(ev.t_s - rec.frames[0].t_s).toFixed(1)} s  ${ev.kind}: ${ev.text}`;
    sel.appendChild(o);
  }
  sel.addEventListener("change", () => { if (sel.value !== "") seek(Number(sel.value)); });
  $("prev-event").addEventListener("click", () => jumpEvent(-1));
  $("next-event").addEventListener("click", () => jumpEvent(1));
  document.addEventListener("keydown", (e) => {
    if (e.target.tagName === "INPUT" && e.target.type !== "range") return;
    if (e.key === " ") { e.preventDefault(); $("play").click(); }
    else if (e.key === "ArrowLeft") { e.preventDefault(); $("step-back").click(); }
    else if (e.key === "ArrowRight") { e.preventDefault(); $("step-forward").click(); }
  });
}

async function loadRecording() {
  const res = await fetch("/recording.json");
  const rec = await res.json();
  view.recording = rec;
  view.field = rec.field;
  setupTransport(rec);
  seek(0);
}

// ------------------------------------------------------------------ live stream

function connect() {
  const ws = new WebSocket(`${location.protocol === "https:" ? "wss" : "ws"}://${location.host}/ws`);
  ws.onopen = () => { view.connected = true; view.dirty = true; };
  ws.onmessage = (event) => {
    const msg = JSON.parse(event.data);
    if (msg.type === "hello") {
      if (msg.mode === "log" && view.mode !== "log") { view.mode = "log"; loadRecording(); }
      else if (msg.mode === "live") view.mode = "live";
    } else if (view.mode !== "live") {
      return;
    } else if (msg.type === "field") {
      view.field = msg.field;
    } else if (msg.type === "frame") {
      view.frame = msg; view.frames += 1; view.ageS = 0;
      pushHistory(msg);
      showReferee(msg.referee);
    } else if (msg.type === "status") {
      view.ageS = msg.age_s;
    }
    view.dirty = true;
  };
  ws.onclose = () => { view.connected = false; view.dirty = true; if (view.mode !== "log") setTimeout(connect, 1000); };
}

// ------------------------------------------------------------------ for tests and tools

window.viewerDebug = {
  worldToPixel,
  /** Every drawn robot with its pixel position (canvas CSS px) and the canvas's page offset. */
  robots() {
    const box = fieldCanvas.getBoundingClientRect();
    view.transform = computeTransform();           // the canvas as it is laid out now
    return (view.frame ? view.frame.robots : []).map((r) => {
      const [px, py] = worldToPixel(r.x, r.y);
      return { team: r.team, id: r.id, x: r.x, y: r.y, px, py, pageX: box.left + px, pageY: box.top + py };
    });
  },
  state() {
    return { mode: view.mode, frames: view.frames, index: view.index, ageS: view.ageS,
      frameNumber: view.frame ? view.frame.frame : null, t: view.frame ? view.frame.t_s : null,
      hasField: view.field !== null, connected: view.connected,
      recordingFrames: view.recording ? view.recording.frames.length : 0,
      events: view.recording ? view.recording.events.length : 0,
      plotted: view.history.size };
  },
  referee() { return $("referee").innerText; },
  seek(i) { setPlaying(false); seek(i); },
};

window.addEventListener("resize", () => { view.dirty = true; });
document.body.classList.add("live");
connect();
requestAnimationFrame(tick);
