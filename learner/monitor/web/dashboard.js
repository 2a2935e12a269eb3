// srmt_monitor's page: polls /api/state once a second; draws the learner's curves (one point
// per update, x = agent-steps) with uPlot and the workers' table from the snapshot. Each chart's
// element carries data-points (its point count), which the browser test reads.
"use strict";
(function () {
  const POLL_MS = 1000;
  const curve = [];  // every point the learner published, in order

  function compact(v) {
    if (v == null || !isFinite(v)) return "-";
    const a = Math.abs(v);
    if (a >= 1e9) return (v / 1e9).toFixed(a >= 1e10 ? 0 : 1).replace(/\.0$/, "") + "G";
    if (a >= 1e6) return (v / 1e6).toFixed(a >= 1e7 ? 0 : 1).replace(/\.0$/, "") + "M";
    if (a >= 1e3) return (v / 1e3).toFixed(a >= 1e4 ? 0 : 1).replace(/\.0$/, "") + "k";
    if (a === 0) return "0";
    if (a < 1e-3) return v.toExponential(0);
    return String(+v.toPrecision(3));
  }
  // uPlot passes null for the log axis ticks it leaves unlabelled.
  const ticks = (u, splits) => splits.map((v) => (v == null ? "" : compact(v)));

  // A chart: its series are metric names of the learner's update line.
  const specs = [
    { id: "chart-rate", title: "Training throughput", y: "agent-steps/s (run mean)",
      series: [["agent_steps_per_s", "agent-steps/s", "#1f77b4"]] },
    { id: "chart-success", title: "Episodes (window mean)", y: "CSR, ISR",
      y2: ["tp", "throughput (goals/step)"],
      series: [["csr", "CSR", "#2ca02c"], ["isr", "ISR", "#9467bd"],
               ["avg_throughput", "throughput", "#8c564b", "tp"]] },
    { id: "chart-loss", title: "PPO loss", y: "loss",
      series: [["loss", "loss", "#d62728"], ["policy_loss", "policy", "#ff7f0e"],
               ["value_loss", "value", "#17becf"]] },
    { id: "chart-kl", title: "KL and learning rate", y: "KL", y2: ["lr", "learning rate", "log"],
      series: [["kl", "KL", "#e377c2"], ["lr", "lr", "#7f7f7f", "lr"]] },
  ];

  function makeChart(spec) {
    const el = document.getElementById(spec.id);
    const axes = [
      { label: "agent-steps", values: ticks },
      { label: spec.y, values: ticks, size: 60 },
    ];
    const scales = { x: { time: false } };
    if (spec.y2) {  // [scale, label, "log"?]: a second y axis on the right
      const [scale, label, log] = spec.y2;
      scales[scale] = log ? { distr: 3 } : {};
      axes.push({ scale, side: 1, label, values: ticks, size: 60, grid: { show: false } });
    }
    const series = [{ label: "agent-steps", value: (u, v) => compact(v) }];
    for (const [, label, stroke, scale] of spec.series) {
      series.push({ label, stroke, width: 1.5, scale: scale || "y", spanGaps: true,
                    value: (u, v) => compact(v) });
    }
    const opts = { title: spec.title, width: Math.max(480, el.clientWidth), height: 260,
                   scales, axes, series, legend: { live: true } };
    const data = [[]].concat(spec.series.map(() => []));
    return { spec, el, plot: new uPlot(opts, data, el) };
  }
  const charts = specs.map(makeChart);

  let drawn = -1;  // curve points the charts show; a poll without new points redraws nothing
  function redraw() {
    if (curve.length === drawn) return;
    drawn = curve.length;
    for (const c of charts) {
      const xs = [], ys = c.spec.series.map(() => []);
      for (const p of curve) {
        if (p.agent_steps == null) continue;
        xs.push(p.agent_steps);
        c.spec.series.forEach(([name, , , scale], i) => {
          let v = p[name];
          if (v == null || !isFinite(v) || (scale === "lr" && v <= 0)) v = null;
          ys[i].push(v);
        });
      }
      c.plot.setData([xs].concat(ys));
      c.el.dataset.points = String(xs.length);
    }
  }

  function text(id, v) { document.getElementById(id).textContent = v; }

  function counter(p, name) {
    const v = p && p.counters ? p.counters[name] : undefined;
    return v == null ? null : v;
  }

  function ago(s) { return s < 0 ? "never" : s.toFixed(1) + " s ago"; }

  function showSnapshot(s) {
    if (!s) return;
    text("experiment", s.experiment || "");
    const l = s.learner;
    if (l) {
      text("learner-state", (l.state || "?") + " (" + l.liveliness + ")");
      const v = l.values || {};
      const version = counter(l, "weights_version");
      text("weights-version", version == null ? "-" : "v" + version);
      text("agent-steps", compact(v.agent_steps));
      text("episodes", compact(v.episodes));
      text("policy-lag", (v.policy_lag_mean == null ? "-" : v.policy_lag_mean.toFixed(2)) + " / " +
                         (v.policy_lag_max == null ? "-" : v.policy_lag_max.toFixed(0)));
    }
    text("fleet-rate", compact(s.agent_steps_per_s));
    text("live-workers", String(s.live_workers));
    const body = document.querySelector("#workers tbody");
    const rows = s.workers.map((w) => {
      const tr = document.createElement("tr");
      tr.dataset.pid = String(w.pid);
      const cells = [counter(w, "worker_id"), w.host + ":" + w.pid, counter(w, "num_envs"),
                     w.alive ? compact(w.steps_per_s) : "0", compact(counter(w, "agent_steps")),
                     counter(w, "weights_version"), ago(w.last_seen_s_ago), w.liveliness];
      cells.forEach((c, i) => {
        const td = document.createElement("td");
        td.textContent = c == null ? "-" : String(c);
        if (i === cells.length - 1) td.className = w.liveliness === "DEAD" ? "dead" : w.liveliness;
        tr.appendChild(td);
      });
      return tr;
    });
    body.replaceChildren(...rows);
    document.getElementById("no-workers").hidden = rows.length > 0;
    document.getElementById("others").textContent = s.others
      .map((o) => o.role + " " + o.host + ":" + o.pid + " " + o.state + " (" + o.liveliness + ")")
      .join(" | ");
  }

  let serverId = null;  // a restarted monitor has another: its curve starts over
  async function poll() {
    const status = document.getElementById("connection");
    try {
      // A reply carries at most a few thousand points: ask until the curve is complete.
      let j;
      for (let tries = 0; tries < 1000; ++tries) {
        const r = await fetch("/api/state?since=" + curve.length, { cache: "no-store" });
        if (!r.ok) throw new Error("HTTP " + r.status);
        j = await r.json();
        if (j.server_id !== serverId) {
          serverId = j.server_id;
          if (curve.length > 0) { curve.length = 0; drawn = -1; continue; }
        }
        if (j.curve_from === curve.length) for (const p of j.curve) curve.push(p);
        if (curve.length >= j.curve_total || j.curve.length === 0) break;
      }
      showSnapshot(j.snapshot);
      redraw();
      status.textContent = "live (" + new Date().toLocaleTimeString() + ")";
      status.className = "ok";
    } catch (e) {
      status.textContent = "monitor unreachable: " + e.message;
      status.className = "stale";
    }
    setTimeout(poll, POLL_MS);
  }

  window.addEventListener("resize", () => {
    for (const c of charts) c.plot.setSize({ width: Math.max(480, c.el.clientWidth), height: 260 });
  });
  poll();
})();
