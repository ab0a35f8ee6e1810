// The twin's live page: connects to the dashboard's Foxglove WebSocket (foxglove.sdk.v1), subscribes to the
// twin's topics, decodes their CDR (cdr.js) and plots them with uPlot. window.__twin exposes what arrived
// (counts, arrival times, plot sizes) for the headless-browser test and the latency benchmark.
"use strict";
(async () => {
  const cfg = await (await fetch("config.json")).json();
  const ns = cfg.namespace.replace(/\/$/, "");
  const mns = (cfg.machine_namespace || "").replace(/\/$/, "");
  const T = { acc: ns + "/acceleration", cond: ns + "/condition", spec: ns + "/spectrum", diag: "/diagnostics",
    status: ns + "/dashboard/status", order: ns + "/order_spectrum", op: ns + "/operating_point/applied",
    resid: ns + "/residual", macc: mns + "/acceleration", mcond: mns + "/condition",
    life: ns + "/bearing_life", rock: ns + "/rock_estimate" };
  const twin = window.__twin = { counts: {}, latency: [], clock: [], lostSamples: 0, plots: {}, scales: {},
    errors: [], connected: false, restarts: 0 };
  const ACC_SECONDS = 2, TREND_SECONDS = 120, WATERFALL_ROWS = 60;
  const $ = (id) => document.getElementById(id);
  const nowMs = () => performance.timeOrigin + performance.now();
  const stampNs = (h) => h.stamp.sec * 1e9 + h.stamp.nanosec;

  // ------------------------------------------------------------------ plots
  const palette = ["#1565c0", "#c62828", "#2e7d32", "#6a1b9a", "#ef6c00", "#00838f", "#4e342e"];
  // opts.units: one unit per series; each unit gets its own y scale and axis (the first on the left, the
  // others on the right), so head.alpha (rad/s², ±400) never sets the range of the m/s² channels.
  function makePlot(el, title, names, opts = {}) {
    const width = Math.max(el.clientWidth - 10, 300);
    const units = opts.units || names.map(() => "y");
    const keys = [...new Set(units)];
    const scaleOf = (u) => (keys.length > 1 ? u : "y");
    const series = [{ label: opts.xlabel || "t (s)" },
      ...names.map((n, i) => ({ label: keys.length > 1 ? `${n} (${units[i]})` : n, stroke: palette[i % 7], width: 1, scale: scaleOf(units[i]) }))];
    const scales = { x: { time: false } };
    keys.forEach((u) => { scales[scaleOf(u)] = { ...(opts.y || {}) }; });
    const axes = [{}, ...keys.map((u, k) => ({ scale: scaleOf(u), size: 60, side: k === 0 ? 3 : 1,
      label: keys.length > 1 ? u : undefined, grid: { show: k === 0 } }))];
    twin.plots[title] = 0;
    twin.scales[title] = { series: Object.fromEntries(names.map((n, i) => [n, scaleOf(units[i])])), range: {}, data: {} };
    const hooks = { draw: [(u) => noteScales(u, title)] };  // after a draw: the scales of the data drawn
    return new uPlot({ width, height: opts.height || 220, series, scales, axes, hooks, legend: { live: false } },
      [[], ...names.map(() => [])], el);
  }
  // what each y scale of a plot spans, and the data on it (window.__twin.scales, for the page test)
  function noteScales(plot, title) {
    const note = twin.scales[title];
    note.data = {};
    note.sorted = plot.data[0].every((t, i, a) => i === 0 || a[i - 1] <= t);  // uPlot's x must not go back
    plot.series.forEach((s, i) => {
      if (i === 0) return;
      const finite = plot.data[i].filter((v) => v != null && isFinite(v));
      if (!finite.length) return;
      const [lo, hi] = note.data[s.scale] || [Infinity, -Infinity];
      note.data[s.scale] = [Math.min(lo, ...finite), Math.max(hi, ...finite)];
    });
    for (const key of new Set(Object.values(note.series))) note.range[key] = [plot.scales[key].min, plot.scales[key].max];
  }
  const VELOCITY_UNIT = { "m/s^2": "mm/s", "rad/s^2": "mrad/s" };
  let channels = null, accPlot = null, rmsPlot = null, velPlot = null, specPlot = null;
  const acc = { t: [], y: [] };
  const trend = { t: [], rms: [], vel: [], speed: [] };
  let lastCondT = -1, pendingCond = null;
  const waterfall = [];
  const zones = {}, levels = {};
  let expectedIndex = null;

  function setupChannels(chs) {
    channels = chs.map((c) => c.name);
    const units = chs.map((c) => c.unit);
    acc.y = channels.map(() => []);
    trend.rms = channels.map(() => []); trend.vel = channels.map(() => []);
    accPlot = makePlot($("plot-acc"), "acc", channels, { height: 260, units });
    rmsPlot = makePlot($("plot-rms"), "rms", channels, { units });
    velPlot = makePlot($("plot-vel"), "vel", channels, { units: units.map((u) => VELOCITY_UNIT[u] || u) });
    specPlot = makePlot($("plot-spec"), "spec", ["PSD (dB)"], { xlabel: "f (Hz)" });
    const sel = $("spec-channel");
    channels.forEach((n) => { const o = document.createElement("option"); o.value = o.textContent = n; sel.appendChild(o); });
    sel.onchange = () => { waterfall.length = 0; orderRows.length = 0; };
  }

  function onAcceleration(m, arrival) {
    const n = m.samples_per_channel;
    if (!n) { expectedIndex = null; return; }
    if (!channels) setupChannels(m.channels);
    if (expectedIndex !== null && m.first_sample_index > expectedIndex) twin.lostSamples += m.first_sample_index - expectedIndex;
    expectedIndex = m.first_sample_index + n;
    const t0 = stampNs(m.header) * 1e-9, dt = 1 / m.sample_rate;
    if (acc.t.length && t0 < acc.t[acc.t.length - 1]) {  // a replay looped or a new run began: time went back,
      acc.t.length = 0; acc.y.forEach((a) => { a.length = 0; }); twin.restarts += 1;  // uPlot needs sorted x
    }
    twin.latency.push({ lastSampleNs: (t0 + (n - 1) * dt) * 1e9, arrivalMs: arrival });
    if (twin.latency.length > 20000) twin.latency.splice(0, 10000);
    for (let k = 0; k < n; k += 2) acc.t.push(t0 + k * dt);  // every 2nd sample: 1024 points/s on screen
    m.channels.forEach((_, c) => { for (let k = 0; k < n; k += 2) acc.y[c].push(m.data[c * n + k]); });
    const keep = acc.t.length - Math.round(ACC_SECONDS * m.sample_rate / 2);
    if (keep > 0) { acc.t.splice(0, keep); acc.y.forEach((a) => a.splice(0, keep)); }
  }

  function onCondition(m) {
    if (!channels) return;
    const c = channels.indexOf(m.channel);
    if (c < 0) return;
    const t = stampNs(m.header) * 1e-9;
    if (t !== lastCondT) {
      if (pendingCond) { trend.t.push(pendingCond.t); trend.speed.push(pendingCond.speed); channels.forEach((_, i) => { trend.rms[i].push(pendingCond.rms[i]); trend.vel[i].push(pendingCond.vel[i]); }); }
      pendingCond = { t, speed: null, rms: channels.map(() => null), vel: channels.map(() => null) };
      lastCondT = t;
      if (trend.t.length && t < trend.t[trend.t.length - 1]) { trend.t.length = 0; trend.speed.length = 0; trend.rms.forEach((a) => a.length = 0); trend.vel.forEach((a) => a.length = 0); }
      while (trend.t.length && trend.t[0] < t - TREND_SECONDS) { trend.t.shift(); trend.speed.shift(); trend.rms.forEach((a) => a.shift()); trend.vel.forEach((a) => a.shift()); }
    }
    pendingCond.rms[c] = m.rms; pendingCond.vel[c] = m.velocity_rms;
    if (c === 0) pendingCond.speed = 60 * m.rotation_hz;
    push(twinVel[m.channel] || (twinVel[m.channel] = []), m.velocity_rms, 16 * TREND_SECONDS);
    zones[m.channel] = { zone: m.zone, v: m.velocity_rms, unit: m.velocity_unit, level: m.level };
  }

  function onSpectrum(m) {
    if (m.channel !== $("spec-channel").value) return;
    const f = [], db = [];
    for (let k = 0; k < m.psd.length; k++) { f.push(m.first_frequency_hz + k * m.resolution_hz); db.push(10 * Math.log10(Math.max(m.psd[k], 1e-30))); }
    specPlot.setData([f, db]); twin.plots.spec = f.length;
    waterfall.push(db); if (waterfall.length > WATERFALL_ROWS) waterfall.shift();
    drawWaterfall();
  }

  function drawWaterfall() {
    heatmap($("waterfall"), waterfall, 60);
    twin.plots.waterfall = waterfall.length;
  }

  function heatmap(cv, table, rangeDb) {  // rows of dB values, newest at the bottom, the top rangeDb in colour
    const ctx = cv.getContext("2d");
    if (!table.length) return;
    const bins = table[0].length, rows = table.length;
    const img = ctx.createImageData(bins, WATERFALL_ROWS);
    let lo = Infinity, hi = -Infinity;
    table.forEach((r) => r.forEach((v) => { if (isFinite(v)) { lo = Math.min(lo, v); hi = Math.max(hi, v); } }));
    lo = Math.max(lo, hi - rangeDb);
    table.forEach((r, i) => {
      const y = WATERFALL_ROWS - rows + i;
      for (let k = 0; k < bins; k++) {
        const u = Math.min(Math.max((r[k] - lo) / (hi - lo || 1), 0), 1), p = 4 * (y * bins + k);
        img.data[p] = 255 * Math.min(1, 2 * u); img.data[p + 1] = 255 * Math.max(0, 2 * u - 1); img.data[p + 2] = 255 * (1 - u) * 0.6; img.data[p + 3] = 255;
      }
    });
    cv.width = bins; cv.height = WATERFALL_ROWS; ctx.putImageData(img, 0, 0);
  }

  const LEVEL = ["OK", "WARN", "ERROR", "STALE"];
  // ------------------------------------------------------------------ twin and machine side by side
  // Pairs as in `compare --map` (TWIN=MEASURED): from the residual monitor's channel names, else every machine
  // channel that has a twin channel of the same name. The two sides run their own clocks: their last 2 s of
  // accelerations and their last TREND_SECONDS of windows are aligned at their newest sample.
  const pairs = [], machine = { acc: {}, rate: 0, vel: {}, channels: [] }, resid = {}, twinVel = {};
  let pairAccPlot = null, pairVelPlot = null, opPlot = null;
  const opEvents = [], orderRows = [];
  let orderAxis = null;
  function addPair(tw, me) {
    if (pairs.some((p) => p.twin === tw)) return;
    pairs.push({ twin: tw, machine: me });
    const o = document.createElement("option"); o.value = tw; o.textContent = `${tw} = ${me}`; $("pair").appendChild(o);
  }
  function currentPair() { return pairs.find((p) => p.twin === $("pair").value) || pairs[0]; }
  function ensurePairPlots() {
    if (pairAccPlot) return;
    pairAccPlot = makePlot($("plot-pair-acc"), "pairAcc", ["twin", "machine"], { xlabel: "t - newest (s)" });
    pairVelPlot = makePlot($("plot-pair-vel"), "pairVel", ["twin velocity RMS", "machine velocity RMS", "residual"],
      { xlabel: "t - newest (s)" });
  }
  function push(arr, v, max) { arr.push(v); if (arr.length > max) arr.splice(0, arr.length - max); }
  function onMachineAcceleration(m) {
    const n = m.samples_per_channel;
    if (!n) return;
    machine.rate = m.sample_rate;
    m.channels.forEach((ch, c) => {
      const a = machine.acc[ch.name] || (machine.acc[ch.name] = []);
      for (let k = 0; k < n; k += 2) a.push(m.data[c * n + k]);
      const keep = a.length - Math.round(ACC_SECONDS * m.sample_rate / 2);
      if (keep > 0) a.splice(0, keep);
      if (channels && channels.includes(ch.name)) addPair(ch.name, ch.name);
    });
  }
  function onMachineCondition(m) { push(machine.vel[m.channel] || (machine.vel[m.channel] = []), m.velocity_rms, 16 * TREND_SECONDS); }
  function onResidual(m) {
    const [tw, me] = m.channel.split("=");
    if (tw && me) addPair(tw, me);
    const r = resid[tw] || (resid[tw] = { v: [], level: 0 });
    push(r.v, m.velocity_rms, 16 * TREND_SECONDS); r.level = m.level;
  }
  function alignedTail(arrays, step) {  // the common tail of every array, x = seconds before the newest value
    const n = Math.min(...arrays.map((a) => a.length));
    const x = []; for (let k = 0; k < n; k++) x.push((k - n + 1) * step);
    return [x, ...arrays.map((a) => a.slice(a.length - n))];
  }
  function drawPair() {
    const p = currentPair();
    if (!p || !channels) return;
    ensurePairPlots();
    const c = channels.indexOf(p.twin), ma = machine.acc[p.machine];
    if (c >= 0 && ma && ma.length) {
      const data = alignedTail([acc.y[c], ma], 2 / (machine.rate || 2048));
      pairAccPlot.setData(data); twin.plots.pairAcc = data[0].length;
    }
    const tv = twinVel[p.twin] || [], mv = machine.vel[p.machine] || [];
    if (tv.length && mv.length) {
      const rv = resid[p.twin] ? resid[p.twin].v : [];
      const data = alignedTail([tv, mv], 1 / 16);
      const n = data[0].length, r = rv.slice(Math.max(rv.length - n, 0));
      data.push([...Array(n - r.length).fill(null), ...r]);
      pairVelPlot.setData(data); twin.plots.pairVel = n;
    }
    const level = resid[p.twin] ? resid[p.twin].level : null;
    const badge = $("pair-level");
    badge.className = "badge" + (level === null ? "" : " lvl-" + level);
    badge.dataset.level = level === null ? "" : level;
    badge.textContent = level === null ? "no residual (residual_monitor)" : "residual " + LEVEL[level];
  }

  // ------------------------------------------------------------------ operating point over time
  function onOperatingPoint(m) {
    if (!m.accepted) return;
    const t = stampNs(m.header) * 1e-9;
    while (opEvents.length && opEvents[opEvents.length - 1].t >= t) opEvents.pop();  // a replay restarted
    opEvents.push({ t, start: speedAt(t), speed: m.speed_rpm, ramp: m.ramp_s, rock: m.rock_f });
  }
  function speedAt(t) {
    let e = null;
    for (const ev of opEvents) if (ev.t <= t) e = ev;
    if (!e) return opEvents.length ? opEvents[0].start : null;
    return e.ramp > 0 && t < e.t + e.ramp ? e.start + (e.speed - e.start) * (t - e.t) / e.ramp : e.speed;
  }
  function rockAt(t) { let r = null; for (const ev of opEvents) if (ev.t <= t) r = ev.rock; return r; }
  function drawOperatingPoint() {
    if (!trend.t.length) return;
    if (!opPlot) opPlot = makePlot($("plot-op"), "op", ["set point (r/min)", "measured (r/min)", "rock f (-)"]);
    const set = trend.t.map(speedAt), rock = trend.t.map(rockAt);
    opPlot.setData([trend.t, set, trend.speed, rock]);
    twin.plots.op = trend.t.length; twin.plots.opEvents = opEvents.length;
  }

  // ------------------------------------------------------------------ bearing life and rock (load_estimator)
  const fmtH = (h) => !isFinite(h) ? "∞" : h >= 1e5 ? h.toExponential(2) : h.toFixed(0);
  function onBearingLife(m) {
    const rows = m.bearing.map((b, k) => ({ bearing: b, p_kn: m.equivalent_load_n[k] / 1e3, l10_h: m.l10_h[k],
      damage: m.damage[k], rate: m.damage_per_cutting_hour[k], projected_h: m.projected_life_h[k] }));
    twin.life = { rows, cutting_h: m.cutting_time_h, t: stampNs(m.header) * 1e-9 };
    const body = $("life").querySelector("tbody"); body.innerHTML = "";
    for (const r of rows) {
      const tr = document.createElement("tr"); tr.dataset.bearing = r.bearing;
      tr.innerHTML = `<td>${r.bearing}</td><td>${r.p_kn.toFixed(1)}</td><td>${fmtH(r.l10_h)}</td>` +
        `<td>${r.damage.toExponential(2)}</td><td>${r.rate.toExponential(2)}</td><td>${fmtH(r.projected_h)}</td>`;
      body.appendChild(tr);
    }
    $("life-time").textContent = (m.cutting_time_h * 3600).toFixed(0);
  }
  function onRock(m) {
    const k = m.class_probability.indexOf(Math.max(...m.class_probability));
    twin.rock = { f: m.rock_f, std: m.rock_f_std, label: m.class_labels[k], p: m.class_probability[k] };
    $("rock").textContent = `f = ${m.rock_f.toFixed(1)} ± ${m.rock_f_std.toFixed(1)}, ${m.class_labels[k]} ` +
      `(p = ${m.class_probability[k].toFixed(2)})`;
  }

  // ------------------------------------------------------------------ order map
  function onOrderSpectrum(m) {
    if (m.channel !== $("spec-channel").value) return;
    orderAxis = { first: m.first_frequency_hz, step: m.resolution_hz, n: m.psd.length };
    const row = []; for (let k = 0; k < m.psd.length; k++) row.push(20 * Math.log10(Math.max(m.psd[k], 1e-12)));
    orderRows.push(row); if (orderRows.length > WATERFALL_ROWS) orderRows.shift();
    const top = row.indexOf(Math.max(...row.slice(1)));  // the strongest order (DC left out), for scripts and tests
    twin.orderPeaks = (twin.orderPeaks || []).concat([orderAxis.first + top * orderAxis.step]).slice(-WATERFALL_ROWS);
    heatmap($("ordermap"), orderRows, 50);
    twin.plots.orderMap = orderRows.length;
    $("order-axis").textContent = `orders ${orderAxis.first} to ${(orderAxis.first + (orderAxis.n - 1) * orderAxis.step).toFixed(1)} ` +
      `(step ${orderAxis.step}) left to right; newest row at the bottom; a head order is a vertical line at any speed`;
  }

  function onDiagnostics(m) {
    for (const s of m.status) {
      const level = typeof s.level === "number" ? s.level : Number(s.level);
      if ((levels[s.name] === undefined && level > 0) || (levels[s.name] !== undefined && levels[s.name] !== level)) {
        const li = document.createElement("li");
        li.innerHTML = `<span class="badge lvl-${level}">${LEVEL[level]}</span> ${stampNs(m.header) / 1e9 | 0} s ${s.name}: ${s.message}`;
        $("alarms").prepend(li);
      }
      levels[s.name] = level;
    }
  }

  function onStatus(s) {
    if (s.real_time_factor != null) $("rtf").textContent = s.real_time_factor.toFixed(3);
    $("lost-ros").textContent = s.lost_samples;
  }

  // ------------------------------------------------------------------ redraw, throttled
  function redraw() {
    if (accPlot && acc.t.length) { accPlot.setData([acc.t, ...acc.y]); twin.plots.acc = acc.t.length; }
    if (rmsPlot && trend.t.length) {
      rmsPlot.setData([trend.t, ...trend.rms]); velPlot.setData([trend.t, ...trend.vel]);
      twin.plots.rms = twin.plots.vel = trend.t.length;
    }
    const z = $("zones"); z.innerHTML = "";
    for (const [name, v] of Object.entries(zones)) {
      const b = document.createElement("span");
      // background: the ISO zone (a convention); an alarm level above OK (the monitor's thresholds, e.g. set
      // relative to a healthy run) adds its name and a ring in its colour, so a zone-D channel still shows it
      b.className = "badge " + (v.zone ? "zone-" + v.zone : "lvl-" + v.level) + (v.level > 0 ? " alarm-" + v.level : "");
      b.dataset.channel = name; b.dataset.level = v.level;
      b.textContent = `${name} ${v.zone || "–"} ${v.v.toFixed(1)} ${v.unit}` + (v.level > 0 ? ` ${LEVEL[v.level]}` : "");
      z.appendChild(b);
    }
    $("lost-page").textContent = twin.lostSamples;
    drawPair();
    drawOperatingPoint();
  }
  setInterval(redraw, 250);

  // ------------------------------------------------------------------ Foxglove WebSocket protocol
  const ws = new WebSocket(`ws://${location.hostname}:${cfg.ws_port}`, ["foxglove.sdk.v1"]);
  ws.binaryType = "arraybuffer";
  const decoders = {}, topicOf = {};
  let nextSub = 1;
  const handlers = { [T.acc]: onAcceleration, [T.cond]: onCondition, [T.spec]: onSpectrum, [T.diag]: onDiagnostics,
    [T.order]: onOrderSpectrum, [T.op]: onOperatingPoint, [T.resid]: onResidual, [T.life]: onBearingLife,
    [T.rock]: onRock };
  if (mns) Object.assign(handlers, { [T.macc]: onMachineAcceleration, [T.mcond]: onMachineCondition });
  ws.onopen = () => { twin.connected = true; $("conn").textContent = "connected"; };
  ws.onclose = () => { twin.connected = false; $("conn").textContent = "disconnected"; };
  ws.onmessage = (ev) => {
    const arrival = nowMs();
    if (typeof ev.data === "string") {
      const op = JSON.parse(ev.data);
      if (op.op === "advertise") {
        const subs = [];
        for (const ch of op.channels) {
          if (!(ch.topic in handlers) && ch.topic !== T.status) continue;
          try {
            decoders[ch.id] = ch.encoding === "json" ? (b) => JSON.parse(new TextDecoder().decode(b)) : CDR.makeDecoder(ch.schemaName, ch.schema);
          } catch (e) { twin.errors.push(String(e)); continue; }
          const id = nextSub++; topicOf[id] = { topic: ch.topic, channel: ch.id }; subs.push({ id, channelId: ch.id });
        }
        if (subs.length) ws.send(JSON.stringify({ op: "subscribe", subscriptions: subs }));
      }
      return;
    }
    const view = new DataView(ev.data);
    const kind = view.getUint8(0);
    if (kind === 2) {  // server time = sim time (/clock)
      const t = Number(view.getBigUint64(1, true));
      $("simtime").textContent = (t / 1e9).toFixed(2);
      twin.clock.push({ simNs: t, arrivalMs: arrival });
      if (twin.clock.length > 20000) twin.clock.splice(0, 10000);
      return;
    }
    if (kind !== 1) return;
    const sub = topicOf[view.getUint32(1, true)];
    if (!sub) return;
    try {
      const msg = decoders[sub.channel](new Uint8Array(ev.data, 13));
      twin.counts[sub.topic] = (twin.counts[sub.topic] || 0) + 1;
      if (sub.topic === T.status) onStatus(msg); else handlers[sub.topic](msg, arrival);
    } catch (e) { if (twin.errors.length < 20) twin.errors.push(sub.topic + ": " + e); }
  };
})();
