// The page of `saltation serve`: shows the frames the server sends (PNG, binary WebSocket
// messages), the status (JSON text messages) as words, numbers and plots, and sends the controls
// as JSON text messages ({"cmd":"theta","value":0.02}, ...). The token in the page's URL gives
// control; without it the page only watches (when the server allows watchers).
// window.saltation is what the browser tests read: frames received, the last status, errors.
"use strict";

(function () {
  const $ = (id) => document.getElementById(id);
  const token = new URLSearchParams(location.search).get("token") || "";
  const state = {
    connected: false,
    control: false,
    frames: 0,         // frames received and drawn
    frameIndex: -1,    // the server's index of the frame shown
    status: null,      // the last status
    errors: [],        // errors the server answered
    answers: [],       // the other answers (ok, snapshot, print)
    lastFrame: null,   // the PNG shown (a Blob), for the snapshot download
    history: [],       // [t, q, airborne]
  };
  window.saltation = state;

  const frame = $("frame");
  const ctx = frame.getContext("2d");
  let ws = null;
  let pendingStatus = null;  // the status sent just before the frame that comes next
  let touched = {};          // control id -> time of the last local change (no overwrite)

  function send(obj) {
    if (!ws || ws.readyState !== WebSocket.OPEN) return false;
    ws.send(JSON.stringify(obj));
    return true;
  }
  state.send = send;

  let errorUntil = 0;  // an error stays on the message line for 5 s, over the session's messages
  function say(text, error) {
    if (!error && performance.now() < errorUntil) return;
    if (error) errorUntil = performance.now() + 5000;
    const m = $("message");
    m.textContent = text || "";
    m.style.color = error ? "#b00020" : "";
  }

  function connect() {
    const url = (location.protocol === "https:" ? "wss://" : "ws://") + location.host + "/ws" +
                (token ? "?token=" + encodeURIComponent(token) : "");
    ws = new WebSocket(url);
    ws.binaryType = "blob";
    ws.onopen = () => { state.connected = true; };
    ws.onclose = (e) => {
      state.connected = false;
      $("status").textContent = "disconnected" + (e.reason ? ": " + e.reason : "") +
                                " (the session ended, or the URL lacks the token)";
    };
    ws.onmessage = (e) => {
      if (typeof e.data === "string") onText(e.data);
      else onFrame(e.data);
    };
  }

  function onText(text) {
    let m;
    try { m = JSON.parse(text); } catch (err) { return; }
    if (m.hello) {
      state.control = m.control;
      document.body.classList.toggle("watcher", !m.control);
      if (!m.control) say("watching: the controls need the URL with the token");
    } else if (m.error) {
      state.errors.push(m.error);
      say(m.error, true);
    } else if (m.ok) {
      state.answers.push(m);
      if (m.message) say(m.message);
    } else if (m.frame !== undefined) {
      pendingStatus = m;
      showStatus(m);
    }
  }

  function onFrame(blob) {
    const s = pendingStatus;
    createImageBitmap(blob).then((bitmap) => {
      // Decodes can finish out of order: never draw a frame older than the one shown.
      if (s && s.frame < state.frameIndex) { bitmap.close(); return; }
      if (frame.width !== bitmap.width || frame.height !== bitmap.height) {
        frame.width = bitmap.width;
        frame.height = bitmap.height;
      }
      ctx.drawImage(bitmap, 0, 0);
      bitmap.close();
      state.lastFrame = blob;
      state.frames += 1;
      if (s) state.frameIndex = s.frame;
    });
  }

  const recent = (id) => touched[id] && performance.now() - touched[id] < 1500;

  function fmt(x, digits) { return Number(x).toFixed(digits); }

  function showStatus(s) {
    state.status = s;
    $("status").textContent = s.status;
    $("numbers").textContent =
      "t = " + fmt(s.t, 3) + " s   \u03b8 = " + fmt(s.theta, 4) + "   u* = " + fmt(s.u_star, 3) +
      " m/s   q\u0303 = " + fmt(s.q, 4) + "   in the air: " + s.airborne +
      "   frame " + s.frame + (s.recording ? "   \u25cf REC " + s.frames_recorded : "");
    if (s.message) say(s.message);
    else if (s.caption) say("\u00bb " + s.caption);
    if (!recent("theta")) {
      $("theta").value = s.theta;
      if (document.activeElement !== $("theta-typed")) $("theta-typed").value = fmt(s.theta, 4);
    }
    if (!recent("lift")) $("lift").checked = s.effects.lift;
    if (!recent("feedback")) $("feedback").checked = s.effects.feedback;
    if (!recent("perturbation")) $("perturbation").checked = s.effects.perturbation;
    if (!recent("color-by")) $("color-by").value = s.color_by;
    if (!recent("color-lock")) $("color-lock").checked = s.color_locked;
    if (!recent("overlays"))
      for (const box of document.querySelectorAll("input[name=overlay]"))
        box.checked = s.overlays.includes(box.value);
    $("pause").textContent = s.paused ? "Resume" : "Pause";
    $("pause").classList.toggle("on", s.paused);
    $("record").textContent = s.recording ? "Stop recording" : "Record";
    $("record").classList.toggle("on", s.recording);
    $("lesson-status").textContent = s.lesson
      ? "playing " + s.lesson.name + ", line " + s.lesson.line + " (" + s.lesson.next + " of " +
        s.lesson.commands + " commands)"
      : "";
    const h = state.history;
    if (h.length && s.t < h[h.length - 1][0]) h.length = 0;
    if (!h.length || s.t > h[h.length - 1][0]) h.push([s.t, s.q, s.airborne]);
    if (h.length > 1500) h.splice(0, h.length - 1500);
    plots(s);
  }

  // ---- Plots ----

  function axes(c, x0, x1, y0, y1, xlabel, ylabel, logy) {
    const g = c.getContext("2d");
    const W = c.width, H = c.height, L = 48, R = 8, T = 8, B = 30;
    g.clearRect(0, 0, W, H);
    g.strokeStyle = "#888";
    g.lineWidth = 1;
    g.strokeRect(L, T, W - L - R, H - T - B);
    g.fillStyle = "#333";
    g.font = "12px DejaVu Sans, sans-serif";
    g.textAlign = "center";
    g.fillText(xlabel, L + (W - L - R) / 2, H - 4);
    g.fillText(fmt(x0, x1 - x0 < 1 ? 2 : 1), L, H - B + 14);
    g.textAlign = "right";
    g.fillText(fmt(x1, x1 - x0 < 1 ? 2 : 1), W - R, H - B + 14);
    g.textAlign = "right";
    const yl = (v) => (logy ? v.toPrecision(2) : (Math.abs(y1 - y0) < 1 ? fmt(v, 3) : fmt(v, 0)));
    g.fillText(yl(y1), L - 4, T + 10);
    g.fillText(yl(y0), L - 4, H - B);
    g.save();
    g.translate(12, T + (H - T - B) / 2);
    g.rotate(-Math.PI / 2);
    g.textAlign = "center";
    g.fillText(ylabel, 0, 0);
    g.restore();
    const ly = (v) => (logy ? Math.log(v) : v);
    return {
      g,
      x: (v) => L + (W - L - R) * (v - x0) / (x1 - x0 || 1),
      y: (v) => H - B - (H - T - B) * (ly(v) - ly(y0)) / (ly(y1) - ly(y0) || 1),
    };
  }

  function line(a, points, color, dashed) {
    const g = a.g;
    g.strokeStyle = color;
    g.lineWidth = 2;
    g.setLineDash(dashed ? [6, 4] : []);
    g.beginPath();
    points.forEach(([x, y], i) => (i ? g.lineTo(a.x(x), a.y(y)) : g.moveTo(a.x(x), a.y(y))));
    g.stroke();
    g.setLineDash([]);
  }

  function series(id, k, label, color) {
    const h = state.history;
    if (h.length < 2) return;
    const t0 = h[0][0], t1 = h[h.length - 1][0];
    let hi = 0;
    for (const p of h) hi = Math.max(hi, p[k]);
    const a = axes($(id), t0, t1, 0, hi > 0 ? hi * 1.1 : 1, "t (s)", label, false);
    line(a, h.map((p) => [p[0], p[k]]), color, false);
  }

  function plots(s) {
    series("plot-q", 1, "q\u0303", "#b5651d");
    series("plot-air", 2, "airborne", "#1f6fb2");
    const p = s.profile || [];
    if (p.length > 1) {
      let umax = 0;
      for (const r of p) umax = Math.max(umax, r[1], r[2]);
      const a = axes($("plot-wind"), 0, umax > 0 ? umax * 1.05 : 1, p[0][0], p[p.length - 1][0],
                     "u (m/s)", "z above bed (D)", true);
      line(a, p.map((r) => [r[2], r[0]]), "#777", true);
      line(a, p.map((r) => [r[1], r[0]]), "#1f6fb2", false);
    }
  }

  // ---- Controls ----

  function touch(id) { touched[id] = performance.now(); }
  let thetaTimer = null;
  function sendTheta(value) {
    const v = Number(value);
    if (!Number.isFinite(v)) { say("\u03b8: type a number", true); return; }
    touch("theta");
    send({ cmd: "theta", value: v });
  }
  $("theta").addEventListener("input", (e) => {
    touch("theta");
    $("theta-typed").value = fmt(e.target.value, 4);
    if (!thetaTimer) thetaTimer = setTimeout(() => { thetaTimer = null; sendTheta($("theta").value); }, 60);
  });
  $("theta").addEventListener("change", (e) => sendTheta(e.target.value));
  $("theta-typed").addEventListener("change", (e) => sendTheta(e.target.value));
  $("perturb").addEventListener("click", () => send({ cmd: "perturb" }));
  for (const id of ["lift", "feedback", "perturbation"])
    $(id).addEventListener("change", (e) => { touch(id); send({ cmd: id, on: e.target.checked }); });
  $("pause").addEventListener("click", () => send({ cmd: "pause", on: !(state.status && state.status.paused) }));
  $("step").addEventListener("click", () => send({ cmd: "step" }));
  $("speed").addEventListener("change", (e) => send({ cmd: "speed", value: Number(e.target.value) }));
  $("color-by").addEventListener("change", (e) => { touch("color-by"); send({ cmd: "color_by", value: e.target.value }); });
  $("color-lock").addEventListener("change", (e) => { touch("color-lock"); send({ cmd: "color_lock", on: e.target.checked }); });
  for (const box of document.querySelectorAll("input[name=overlay]"))
    box.addEventListener("change", () => {
      touch("overlays");
      const on = [...document.querySelectorAll("input[name=overlay]:checked")].map((b) => b.value);
      send({ cmd: "overlays", value: on });
    });
  $("zoom-in").addEventListener("click", () => send({ cmd: "zoom", factor: 1.5 }));
  $("zoom-out").addEventListener("click", () => send({ cmd: "zoom", factor: 1 / 1.5 }));
  $("zoom-reset").addEventListener("click", () => send({ cmd: "view_reset" }));
  $("pan-left").addEventListener("click", () => send({ cmd: "pan", dx: -1 }));
  $("pan-right").addEventListener("click", () => send({ cmd: "pan", dx: 1 }));
  $("record").addEventListener("click", () => send({ cmd: "record", on: !(state.status && state.status.recording) }));
  $("lesson-play").addEventListener("click", () => send({ cmd: "lesson", name: $("lesson").value }));
  $("lesson-stop").addEventListener("click", () => send({ cmd: "lesson_stop" }));
  $("caption").addEventListener("change", (e) => send({ cmd: "caption", text: e.target.value }));
  $("snapshot").addEventListener("click", () => {
    send({ cmd: "snapshot" });  // the session's copy, in its output folder
    if (!state.lastFrame) return;
    const a = document.createElement("a");
    a.href = URL.createObjectURL(state.lastFrame);
    const t = state.status ? fmt(state.status.t, 3) : "0";
    a.download = "saltation-t" + t + "s.png";
    document.body.appendChild(a);
    a.click();
    a.remove();
  });

  connect();
})();
