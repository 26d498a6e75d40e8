// ilogmr studio page: draws the scene from the bridge's frames, sends the pointer path while teaching.
// Plain JS, no library. Robot frame [m] <-> canvas pixels: px = (x - X0) * S, py = (Y1 - y) * S
// (published on the canvas as data-x0, data-y1, data-scale for tests and tools).
"use strict";
(function () {
  const X0 = -0.80, Y1 = 1.38, S = 360;
  const LINKS = [0.55, 0.45, 0.35];
  const WS_MIN = [-0.75, 0.15], WS_MAX = [0.75, 1.30];
  const MODES = ["IDLE", "TEACH", "REPRODUCE", "LOADING"];
  const FRAMINGS = ["start", "robot", "object", "4th"];
  const canvas = document.getElementById("scene");
  const ctx = canvas.getContext("2d");
  canvas.dataset.x0 = X0; canvas.dataset.y1 = Y1; canvas.dataset.scale = S;
  const $ = (id) => document.getElementById(id);

  const studio = { frames: 0, frame: null, demos: [], connected: false, trace: [], teachPath: [],
                   traceEpisode: null, weightsShown: null, drawn: 0,
                   demoPath: [], demoPaths: [] };
  window.studio = studio;
  let ws = null, drag = null, stroking = false;

  const toPx = (p) => [(p[0] - X0) * S, (Y1 - p[1]) * S];
  function toRobot(ev) {
    const r = canvas.getBoundingClientRect();
    return [X0 + (ev.clientX - r.left - canvas.clientLeft) / S, Y1 - (ev.clientY - r.top - canvas.clientTop) / S];
  }
  const dist = (a, b) => Math.hypot(a[0] - b[0], a[1] - b[1]);
  function send(m) { if (ws && ws.readyState === 1) ws.send(JSON.stringify(m)); }

  function connect() {
    ws = new WebSocket("ws://" + location.host + "/ws");
    ws.onopen = () => { studio.connected = true; };
    ws.onclose = () => { studio.connected = false; stroking = false; setTimeout(connect, 1000); };
    ws.onmessage = (e) => {
      const m = JSON.parse(e.data);
      if (m.type === "frame") onFrame(m);
      else if (m.type === "demos") onDemos(m);
    };
  }

  function onFrame(f) {
    studio.frames++;
    studio.frame = f;
    const s = f.state, st = f.status;
    if (s) {
      if (studio.traceEpisode !== s.episode) { studio.trace = []; studio.traceEpisode = s.episode; }
      if (st && st.mode === 2) {
        const last = studio.trace[studio.trace.length - 1];
        if (!last || dist(last, s.hand) > 0.002) studio.trace.push(s.hand.slice());
        if (studio.trace.length > 5000) studio.trace.shift();
      }
    }
    if (s && (f.stroke === "run" || f.stroke === "finish")) studio.demoPath.push(s.hand.slice());
    if (!f.stroke && studio.demoPath.length) {  // this session's demonstrations, drawn faintly
      studio.demoPaths.push(studio.demoPath);
      if (studio.demoPaths.length > 12) studio.demoPaths.shift();
      studio.demoPath = [];
    }
    if (!f.stroke && !stroking) studio.teachPath = [];
    updatePanels(f);
  }

  function onDemos(m) {
    studio.demos = m.demos;
    const tb = document.querySelector("#demos tbody");
    tb.innerHTML = "";
    for (const d of m.demos) {
      const tr = document.createElement("tr");
      tr.innerHTML = "<td>" + d.id + "</td><td>" + d.samples + "</td><td>" + d.duration.toFixed(2) + " s</td>";
      const td = document.createElement("td");
      const b = document.createElement("button");
      b.textContent = "delete"; b.className = "delete"; b.dataset.id = d.id;
      b.onclick = () => send({ type: "delete", id: d.id });
      td.appendChild(b); tr.appendChild(td); tb.appendChild(tr);
    }
    $("demos-error").textContent = m.error || "";
  }

  function updatePanels(f) {
    const st = f.status;
    const banners = f.banners.slice();
    if (!studio.connected) banners.push("the studio bridge is not reachable");
    $("banners").innerHTML = banners.map((b) => "<div class=\"banner\">" + b + "</div>").join("");
    $("message").textContent = f.message || "";
    const btn = $("reproduce");
    btn.classList.toggle("on", !!st && st.mode === 2);
    $("mode").textContent = "mode: " + (st ? MODES[st.mode] || st.mode : "no controller") +
      (f.stroke ? " · teaching (" + f.stroke + ")" : "");
    if (st) {
      const w = st.weights;
      let html = "";
      for (let i = 0; i < w.length; i++) {
        html += "<div class=\"wrow\"><span class=\"label\">" + FRAMINGS[i] + "</span><span class=\"bar\">" +
          "<span class=\"fill\" style=\"width:" + (100 * Math.max(0, Math.min(1, w[i]))).toFixed(1) + "%\"></span></span>" +
          "<span class=\"val\">" + w[i].toFixed(2) + "</span></div>";
      }
      $("weights").innerHTML = html;
      if (st.mode === 2 && w.some((x) => x > 0)) studio.weightsShown = w.slice();
    }
    const b = f.bridge;
    const rows = [];
    if (st) {
      rows.push(["tick compute", st.tick_us + " µs (p99 " + st.tick_p99_us + " µs)"], ["overruns", st.overruns],
                ["stale", st.stale ? "STALE" : "no"], ["rejected (controller)", st.rejected],
                ["store size", st.store_size + " samples, " + st.demos + " demos"],
                ["prediction failures", st.prediction_failures]);
    }
    rows.push(["rejected (studio)", b.rejected_messages + " messages, " + b.rejected_origin + " origin"],
              ["frames", studio.frames + " received, " + b.frames_skipped + " skipped"]);
    document.querySelector("#status tbody").innerHTML =
      rows.map((r) => "<tr><td>" + r[0] + "</td><td>" + r[1] + "</td></tr>").join("");
  }

  function circle(p, r, fill, stroke) {
    const q = toPx(p);
    ctx.beginPath(); ctx.arc(q[0], q[1], r, 0, 2 * Math.PI);
    if (fill) { ctx.fillStyle = fill; ctx.fill(); }
    if (stroke) { ctx.strokeStyle = stroke; ctx.lineWidth = 2; ctx.stroke(); }
  }
  function polyline(pts, color, width) {
    if (pts.length < 2) return;
    ctx.beginPath();
    pts.forEach((p, i) => { const q = toPx(p); if (i) ctx.lineTo(q[0], q[1]); else ctx.moveTo(q[0], q[1]); });
    ctx.strokeStyle = color; ctx.lineWidth = width; ctx.stroke();
  }

  function draw() {
    requestAnimationFrame(draw);
    studio.drawn++;
    ctx.clearRect(0, 0, canvas.width, canvas.height);
    const a = toPx([WS_MIN[0], WS_MAX[1]]), b = toPx([WS_MAX[0], WS_MIN[1]]);
    ctx.strokeStyle = "#999"; ctx.setLineDash([6, 4]); ctx.lineWidth = 1;
    ctx.strokeRect(a[0], a[1], b[0] - a[0], b[1] - a[1]); ctx.setLineDash([]);
    const f = studio.frame;
    if (!f || !f.state) return;
    const s = f.state;
    const object = drag && drag.what === "object" ? drag.p : s.object;
    const start = drag && drag.what === "start" ? drag.p : s.start;
    // arm: base at the origin, q0 absolute, q1 and q2 relative
    let p = [0, 0], ang = 0;
    const pts = [p];
    for (let i = 0; i < s.joints.length; i++) {
      ang += s.joints[i];
      p = [p[0] + LINKS[i] * Math.cos(ang), p[1] + LINKS[i] * Math.sin(ang)];
      pts.push(p);
    }
    polyline(pts, "#888", 8);
    pts.forEach((q) => circle(q, 5, "#555"));
    circle(start, 10, null, "#2a2");
    circle(object, 12, "#e80", "#a50");
    studio.demoPaths.forEach((d) => polyline(d, "rgba(50,110,200,0.3)", 2));
    polyline(studio.demoPath, "rgba(50,110,200,0.6)", 2);
    polyline(studio.trace, "#d22", 2);
    polyline(studio.teachPath, "#37c", 2);
    if (f.cov && f.status && f.status.mode === 2) drawEllipse(s.hand, f.cov);
    circle(s.hand, 9, "#37c", "#124");
  }

  // The command's covariance Cov[v|x] [m^2/s^2] as its 2-sigma ellipse, times 0.5 s, at the hand.
  function drawEllipse(c, cov) {
    const a = cov[0], bb = cov[1], d = cov[3];
    const tr = (a + d) / 2, det = Math.sqrt(Math.max(0, ((a - d) / 2) ** 2 + bb * bb));
    const l1 = Math.max(0, tr + det), l2 = Math.max(0, tr - det);
    const th = Math.atan2(l1 - a, bb || 1e-12);
    const q = toPx(c);
    ctx.beginPath();
    ctx.ellipse(q[0], q[1], Math.max(1, 2 * Math.sqrt(l1) * 0.5 * S), Math.max(1, 2 * Math.sqrt(l2) * 0.5 * S),
                -(bb === 0 ? (a >= d ? 0 : Math.PI / 2) : th), 0, 2 * Math.PI);
    ctx.strokeStyle = "rgba(120,0,160,0.8)"; ctx.lineWidth = 1.5; ctx.stroke();
  }

  canvas.addEventListener("pointerdown", (ev) => {
    const f = studio.frame;
    if (!f || !f.state || ev.button !== 0) return;
    const p = toRobot(ev), s = f.state;
    canvas.setPointerCapture(ev.pointerId);
    if (ev.shiftKey && dist(p, s.start) < 0.06) drag = { what: "start", p };
    else if (dist(p, s.object) < 0.05) drag = { what: "object", p };
    else if (dist(p, s.hand) < 0.06) {
      stroking = true; studio.teachPath = [p];
      send({ type: "stroke_begin", x: p[0], y: p[1] });
    }
    ev.preventDefault();
  });
  canvas.addEventListener("pointermove", (ev) => {
    const evs = ev.getCoalescedEvents ? ev.getCoalescedEvents() : [ev];
    const p = toRobot(evs.length ? evs[evs.length - 1] : ev);
    if (drag) drag.p = p;
    else if (stroking) { studio.teachPath.push(p); send({ type: "stroke_move", x: p[0], y: p[1] }); }
  });
  function release(ev) {
    const f = studio.frame;
    if (drag && f && f.state) {
      const p = toRobot(ev);
      const object = drag.what === "object" ? p : f.state.object;
      const start = drag.what === "start" ? p : f.state.start;
      send({ type: "scene", object: object, start: start });
    }
    if (stroking) send({ type: "stroke_end" });
    drag = null; stroking = false;
  }
  canvas.addEventListener("pointerup", release);
  canvas.addEventListener("pointercancel", () => { if (stroking) send({ type: "cancel" }); stroking = false; drag = null; });

  function toggleReproduce() {
    const st = studio.frame && studio.frame.status;
    send({ type: "reproduce", on: !(st && st.mode === 2) });
  }
  $("reproduce").addEventListener("click", toggleReproduce);
  // Buttons give up the focus once clicked: a focused one would also take Space as a click (toggling twice,
  // or deleting a demonstration).
  document.addEventListener("click", (ev) => { if (ev.target.tagName === "BUTTON") ev.target.blur(); }, true);
  document.addEventListener("keydown", (ev) => {
    if (ev.key === "Escape") { send({ type: "cancel" }); stroking = false; drag = null; }
    else if (ev.key === " " || ev.code === "Space") { ev.preventDefault(); toggleReproduce(); }
  });

  connect();
  requestAnimationFrame(draw);
})();
