// tonus-viz dashboard: a Foxglove WebSocket client (subprotocol foxglove.websocket.v1) of the
// derived JSON channels /tonus/viz/dashboard and /tonus/viz/log, drawn on canvases. Its state
// is kept in window.tonusViz (read by the browser test, tests/viz/).
"use strict";
(function () {
  const kMaxPoints = 6000;  // samples kept per plot (~2 min at the posture rate)
  const state = {
    connected: false, subscribed: false, channels: {}, samples: 0, logs: 0, drawn: 0,
    last: null, received: [], errors: [], stats: null,
  };
  window.tonusViz = state;
  const series = { t: [], p: [], kxx: [], kyy: [], dxx: [], dyy: [], mode: [] };
  const logLines = [];
  const $ = (id) => document.getElementById(id);
  const fmt = (v, d) => (v === null || v === undefined || !isFinite(v) ? "-" : v.toFixed(d));

  function connect() {
    const ws = new WebSocket("ws://" + location.host + "/", ["foxglove.websocket.v1"]);
    ws.binaryType = "arraybuffer";
    const subs = {};  // subscription id -> topic
    ws.onopen = () => { state.connected = true; $("connection").textContent = "connected"; $("connection").className = "ok"; };
    ws.onclose = () => {
      state.connected = false; state.subscribed = false;
      $("connection").textContent = "disconnected (retrying)"; $("connection").className = "bad";
      setTimeout(connect, 1000);
    };
    ws.onmessage = (event) => {
      if (typeof event.data === "string") {
        const m = JSON.parse(event.data);
        if (m.op === "advertise") {
          const wanted = [];
          for (const c of m.channels) {
            state.channels[c.topic] = c.id;
            if (c.topic === "/tonus/viz/dashboard" || c.topic === "/tonus/viz/log") {
              const id = Object.keys(subs).length + 1;
              subs[id] = c.topic;
              wanted.push({ id: id, channelId: c.id });
            }
          }
          if (wanted.length) {
            ws.send(JSON.stringify({ op: "subscribe", subscriptions: wanted }));
            state.subscribed = true;
          }
        } else if (m.op === "status") {
          state.errors.push(m.message);
        }
        return;
      }
      const view = new DataView(event.data);
      if (view.getUint8(0) !== 0x01) return;  // only message data
      const topic = subs[view.getUint32(1, true)];
      const text = new TextDecoder().decode(new Uint8Array(event.data, 13));
      const msg = JSON.parse(text);
      if (topic === "/tonus/viz/dashboard") onDashboard(msg);
      else if (topic === "/tonus/viz/log") onLog(msg);
    };
  }

  function push(name, v) {
    const a = series[name];
    a.push(v);
    if (a.length > kMaxPoints) a.shift();
  }

  function onDashboard(m) {
    state.samples += 1;
    state.last = m;
    const kxx = m.k[0], kyy = m.k[4];
    state.received.push({ stamp_ns: m.stamp_ns, p: m.p, kxx: kxx, kyy: kyy });
    if (state.received.length > 20000) state.received.shift();
    // Invalid estimates (e.g. near the singular start posture: 1e5 N/m) are gaps in the plot.
    push("t", m.t_s); push("p", m.p); push("kxx", m.valid ? kxx : null); push("kyy", m.valid ? kyy : null);
    push("dxx", m.d_d ? m.d_d[0] : null); push("dyy", m.d_d ? m.d_d[4] : null);
    push("mode", m.mode);
    dirty = true;
  }

  function onLog(m) {
    state.logs += 1;
    const t = new Date(m.timestamp.sec * 1000 + m.timestamp.nsec / 1e6);
    const level = ["?", "debug", "info", "WARN", "ERROR", "FATAL"][m.level] || "?";
    logLines.push(t.toISOString().substr(11, 12) + " " + level + " " + m.message);
    if (logLines.length > 200) logLines.shift();
    const el = $("log");
    el.textContent = logLines.join("\n");
    el.scrollTop = el.scrollHeight;
  }

  function plot(id, names, colours, fixed) {
    const c = $(id), g = c.getContext("2d"), w = c.width, h = c.height;
    g.clearRect(0, 0, w, h);
    const t = series.t;
    if (t.length < 2) return;
    let lo = Infinity, hi = -Infinity;
    for (const n of names) for (const v of series[n]) if (v !== null && isFinite(v)) { lo = Math.min(lo, v); hi = Math.max(hi, v); }
    if (fixed) { lo = fixed[0]; hi = fixed[1]; }
    if (!isFinite(lo)) return;
    if (hi - lo < 1e-9) { hi += 1; lo -= 1; }
    const t0 = t[0], t1 = t[t.length - 1] > t0 ? t[t.length - 1] : t0 + 1;
    const x = (v) => 40 + (w - 50) * (v - t0) / (t1 - t0);
    const y = (v) => h - 14 - (h - 24) * (v - lo) / (hi - lo);
    g.strokeStyle = "#334"; g.fillStyle = "#889"; g.font = "10px sans-serif";
    g.beginPath(); g.moveTo(40, y(lo)); g.lineTo(w - 10, y(lo)); g.moveTo(40, y(hi)); g.lineTo(w - 10, y(hi)); g.stroke();
    g.fillText(hi.toPrecision(3), 2, y(hi) + 4); g.fillText(lo.toPrecision(3), 2, y(lo) + 4);
    g.fillText(t0.toFixed(1) + " s", 40, h - 2); g.fillText(t1.toFixed(1) + " s", w - 50, h - 2);
    names.forEach((n, i) => {
      g.strokeStyle = colours[i]; g.lineWidth = 1.5; g.beginPath();
      let pen = false;
      series[n].forEach((v, k) => {
        if (v === null || !isFinite(v)) { pen = false; return; }
        if (pen) g.lineTo(x(t[k]), y(v)); else g.moveTo(x(t[k]), y(v));
        pen = true;
      });
      g.stroke();
    });
  }

  function topView() {
    const c = $("top"), g = c.getContext("2d"), w = c.width, h = c.height;
    g.clearRect(0, 0, w, h);
    const s = 400;  // px per m; shoulder at (w/2, h*0.8), +y (forward) up on the screen
    const X = (x) => w / 2 + s * x, Y = (y) => h * 0.8 - s * y;
    g.strokeStyle = "#445"; g.beginPath(); g.moveTo(X(-0.05), Y(0)); g.lineTo(X(0.05), Y(0));
    g.moveTo(X(0), Y(-0.05)); g.lineTo(X(0), Y(0.05)); g.stroke();
    const m = state.last;
    if (!m) return;
    const pts = m.skeleton;
    g.strokeStyle = "#ddd"; g.lineWidth = 4; g.beginPath();
    pts.forEach((p, i) => (i ? g.lineTo(X(p[0]), Y(p[1])) : g.moveTo(X(p[0]), Y(p[1]))));
    g.stroke();
    g.fillStyle = "#fd5";
    for (const p of pts) { g.beginPath(); g.arc(X(p[0]), Y(p[1]), 5, 0, 2 * Math.PI); g.fill(); }
    const palm = pts[3], e = m.ellipse;
    const t = Math.max(0, Math.min(1, m.p || 0));
    g.strokeStyle = "rgb(" + Math.round(255 * (0.2 + 0.8 * t)) + "," + Math.round(255 * (0.5 - 0.3 * t)) + "," + Math.round(255 * (1 - 0.9 * t)) + ")";
    g.lineWidth = 2.5; g.beginPath();
    // Canvas y points down: the angle from +x towards +y is negated on screen.
    g.ellipse(X(palm[0]), Y(palm[1]), Math.max(1, s * e.major), Math.max(1, s * e.minor), -e.angle_rad, 0, 2 * Math.PI);
    g.stroke();
  }

  let dirty = false;
  function draw() {
    if (dirty) {
      dirty = false;
      topView();
      plot("plot_p", ["p"], ["#6cf"]);
      plot("plot_k", ["kxx", "kyy"], ["#6cf", "#f93"]);
      plot("plot_d", ["dxx", "dyy"], ["#6cf", "#f93"]);
      plot("plot_mode", ["mode"], ["#fc5"], [-0.2, 1.2]);
      const m = state.last;
      $("p").textContent = fmt(m.p, 3); $("kxx").textContent = fmt(m.k[0], 1); $("kyy").textContent = fmt(m.k[4], 1);
      $("mode").textContent = m.mode === 0 ? "adaptive" : m.mode === 1 ? "fallback" : "-";
      $("mode").className = m.mode === 0 ? "ok" : "warn";
      $("reason").textContent = m.reason || "\u00a0";
      for (const b of m.armbands) {
        const i = b.armband;
        $("link" + i).textContent = b.link; $("link" + i).className = b.link === "streaming" ? "ok" : "bad";
        $("emg" + i).textContent = fmt(b.emg_hz, 0); $("imu" + i).textContent = fmt(b.imu_hz, 0);
        $("bat" + i).textContent = b.battery === null ? "-" : b.battery + " %";
        $("rssi" + i).textContent = b.rssi === null ? "-" : b.rssi + " dBm";
      }
      $("samples").textContent = state.samples;
      $("dropped").textContent = m.dropped;
      state.drawn = state.samples;  // every sample received so far is in the plots now
    }
    requestAnimationFrame(draw);
  }

  function pollStats() {
    fetch("/stats").then((r) => r.json()).then((s) => {
      state.stats = s; $("clients").textContent = s.clients;
    }).catch(() => {}).finally(() => setTimeout(pollStats, 2000));
  }

  connect();
  requestAnimationFrame(draw);
  pollStats();
})();
