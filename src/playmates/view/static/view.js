// playmates view: the page. One WebSocket (/ws) brings everything at once, then only what
// changed (src/playmates/view/state.py); each part of a robot's card is redrawn when its data
// moved. Plain JavaScript and SVG: the machines this runs on reach no CDN.
"use strict";

const STATE_COLOURS = {
  observe: "#8ecae6", approach: "#219ebc", act: "#fb8500", observe_outcome: "#e9c46a",
  return: "#90be6d", update: "#577590", observe_partner: "#b5838d", wait_turn: "#bbbbbb",
  done: "#2a9d8f", failed: "#e63946",
};
const STRATEGY_COLOURS = {
  "random": "#999", "goal-directed": "#6d597a", "novelty": "#b56576", "stimulus-enhancement": "#e76f51",
  "emulation": "#f4a261", "blind-mimicking": "#2a9d8f", "goal-mimicking": "#264653",
  "blind-imitation": "#457b9d", "goal-imitation": "#1d3557",
};
const BLOB_COLOURS = { green: "#39d353", pink: "#ff5fb0" };
const SOUND_WINDOW = 30;   // s of sound level shown
const LOG_ROWS = 300;

const view = {           // the page's model, and what tests and benchmarks read
  robots: [], data: {}, updates: 0, lastUpdate: null, simTime: 0, connected: false,
  received: [],          // per interaction shown: {robot, sequence, t (stamp), rx (view got it), sent (update
                         // built), arrived (at the page), shown (drawn)}; wall-clock s, or ms for the page's
};
window.playmatesView = view;

const esc = (s) => String(s ?? "").replace(/[&<>"']/g, (c) => ({ "&": "&amp;", "<": "&lt;", ">": "&gt;", '"': "&quot;", "'": "&#39;" }[c]));
const fmt = (x, d = 2) => (x === null || x === undefined ? "–" : Number(x).toFixed(d));
const now = () => performance.timeOrigin + performance.now();
const $ = (sel, root = document) => root.querySelector(sel);

function robotData(robot) {
  if (!view.data[robot]) {
    view.data[robot] = { timeline: [], interactions: [], levels: [], sound_events: [], choices: [] };
  }
  return view.data[robot];
}

// ---- layout ------------------------------------------------------------------------------
function ensureCards(robots) {
  const main = $("#robots");
  for (const robot of robots) {
    if (view.robots.includes(robot)) continue;
    view.robots.push(robot);
    robotData(robot);
    const card = document.createElement("section");
    card.className = "robot";
    card.id = `robot-${robot}`;
    card.dataset.robot = robot;
    card.innerHTML = `
      <h2><span class="name">${esc(robot[0].toUpperCase() + robot.slice(1))}</span>
          <span class="role"></span><span class="state" style="background:#bbb">no state yet</span>
          <span class="progress"></span><span class="target"></span></h2>
      <div class="panels">
        <div class="panel"><h3>Camera and blobs</h3>
          <div class="camera"><div class="none">no camera image yet</div><img alt="" hidden><svg viewBox="0 0 320 240"></svg></div>
          <div class="caption cam-caption"></div>
          <h3>Sound level and detected events</h3><svg class="sound" width="320" height="110"></svg>
        </div>
        <div class="panel attention"><h3>Attention (the paper's Fig. 2)</h3>
          <div class="strategy">no saliencies yet</div><div class="chosen-strip"></div>
          <svg class="bars" width="100%" height="10"></svg>
        </div>
        <div class="panel wide"><h3>Behaviour timeline</h3><svg class="timeline" width="100%" height="62"></svg></div>
        <div class="panel wide"><h3>Learner's model and predictions</h3>
          <div class="stats">no model yet</div><svg class="grid" width="100%" height="10"></svg>
          <div class="caption">red: predicted to sound, blue: silent (darker: more confident) · ● its own interactions,
            ◆ the other robot's (filled: it sounded, hollow: silent) · ★ the decision</div>
          <div class="decision"></div></div>
      </div>`;
    main.appendChild(card);
  }
}

// ---- applying an update --------------------------------------------------------------------
function apply(update) {
  if (update.hello) {
    if (view.updates > 0) {  // a reconnection: everything comes again
      view.data = {};
      $("#log tbody").innerHTML = "";
    }
    ensureCards(update.hello.robots);
  }
  const changed = {};
  for (const [robot, parts] of Object.entries(update.robots || {})) {
    ensureCards([robot]);
    const d = robotData(robot);
    changed[robot] = new Set(Object.keys(parts));
    for (const [name, value] of Object.entries(parts)) {
      if (Array.isArray(value)) {
        d[name].push(...value);
        const keep = name === "levels" ? 1200 : 5000;
        if (d[name].length > keep) d[name].splice(0, d[name].length - keep);
      } else {
        if (name === "image") d.imageSeq = (d.imageSeq || 0) + 1;
        d[name] = value;
      }
    }
  }
  if (update.turn) $("#turn").textContent = `turn ${update.turn.turn}: ${update.turn.robot} → ${update.turn.next_robot}`;
  if (update.sim_time) { view.simTime = update.sim_time; $("#sim-time").textContent = update.sim_time.toFixed(1); }
  for (const [robot, parts] of Object.entries(changed)) draw(robot, parts);
  const newRecords = Object.entries(update.robots || {}).flatMap(([robot, p]) => (p.interactions || []).map((r) => [robot, r]));
  if (newRecords.length) drawLog(newRecords.map(([, r]) => r));
  const shown = now();
  for (const [robot, r] of newRecords) {
    view.received.push({ robot, sequence: r.sequence, t: r.t, rx: r.rx, sent: update.sent, arrived: view.arrived, shown });
  }
  view.updates += 1;
  view.lastUpdate = shown;
  document.body.dataset.updates = view.updates;
  $("#updates").textContent = `${view.updates} updates`;
}

function draw(robot, parts) {
  const card = $(`#robot-${robot}`);
  const d = robotData(robot);
  if (parts.has("image") || parts.has("blobs")) drawCamera(card, d);
  if (parts.has("timeline") || parts.has("interactions")) { drawHeader(card, d); drawTimeline(card, d); }
  if (parts.has("saliencies") || parts.has("choices") || parts.has("timeline")) drawAttention(card, d);
  if (parts.has("levels") || parts.has("sound_events") || parts.has("interactions")) drawSound(card, d);
  if (parts.has("predictions") || parts.has("model") || parts.has("decision") || parts.has("interactions")) drawModel(card, d, robot);
}

// ---- the parts of a card -------------------------------------------------------------------
function drawHeader(card, d) {
  const last = d.timeline[d.timeline.length - 1];
  if (!last) return;
  const badge = $(".state", card);
  badge.textContent = last.state + (last.failure ? ` [${last.failure}]` : "");
  badge.style.background = last.failure ? STATE_COLOURS.failed : (STATE_COLOURS[last.state] || "#888");
  card.dataset.state = last.state;
  $(".role", card).textContent = last.role;
  $(".progress", card).textContent = `interaction ${last.interaction}/${last.budget}`;
  $(".target", card).textContent = last.target_object ? `→ ${last.target_action} on ${last.target_object}` : "";
}

function drawCamera(card, d) {
  const img = $(".camera img", card);
  const svg = $(".camera svg", card);
  if (d.image) {
    if (img.dataset.seq !== String(d.imageSeq)) {
      img.src = `data:image/jpeg;base64,${d.image.jpeg}`;
      img.dataset.seq = String(d.imageSeq);
      img.hidden = false;
      $(".camera .none", card).hidden = true;
    }
    svg.setAttribute("viewBox", `0 0 ${d.image.width} ${d.image.height}`);
  }
  const blobs = (d.blobs && d.blobs.blobs) || [];
  svg.innerHTML = blobs.map((b) => {
    const c = BLOB_COLOURS[b.colour] || b.colour;
    const label = `${b.size_class || "?"} ${b.colour}${b.distance !== null ? ` ${b.distance.toFixed(2)} m` : ""}`;
    return `<rect class="blob" x="${b.x}" y="${b.y}" width="${b.w}" height="${b.h}" fill="none" stroke="${esc(c)}" stroke-width="2"/>` +
      (b.cx !== null ? `<circle cx="${b.cx}" cy="${b.cy}" r="2.5" fill="${esc(c)}"/>` : "") +
      `<text x="${b.x}" y="${Math.max(9, b.y - 3)}" font-size="10" fill="${esc(c)}" stroke="#000" stroke-width="0.3">${esc(label)}</text>`;
  }).join("");
  card.dataset.blobs = blobs.length;
  const parts = [];
  if (d.image) parts.push(`frame at ${d.image.t.toFixed(1)} s, ${d.image.width}x${d.image.height}`);
  if (d.blobs) parts.push(`${blobs.length} blob${blobs.length === 1 ? "" : "s"}`);
  $(".cam-caption", card).textContent = parts.join(" · ");
}

function drawAttention(card, d) {
  const s = d.saliencies;
  const strip = $(".chosen-strip", card);
  strip.innerHTML = d.choices.slice(-40).map((c) =>
    `<span title="after #${c.interaction} (${esc(c.update_source)})" style="background:${STRATEGY_COLOURS[c.chosen] || "#666"}">${c.interaction}${c.update_source === "partner" ? "p" : ""}</span>`).join("");
  if (!s) {
    const last = d.timeline[d.timeline.length - 1];
    const policy = d.interactions.length ? d.interactions[d.interactions.length - 1].strategy : "";
    if (last && last.role === "partner") {
      $(".strategy", card).textContent = `the partner demonstrates by a policy${policy ? ` (${policy})` : ""}, not by saliencies`;
    }
    return;
  }
  const who = s.switcher
    ? `<b>${esc(s.switcher)}</b> chose <b data-chosen="${esc(s.chosen)}">${esc(s.chosen)}</b>`
    : `strategy <b data-chosen="${esc(s.chosen)}">${esc(s.chosen)}</b>`;
  const strategyBox = $(".strategy", card);
  strategyBox.innerHTML = `${who} · after interaction ${s.interaction}, update from ${esc(s.update_source)}`;
  card.dataset.strategy = s.strategy;
  const rows = [];
  const groups = (list, side) => {
    const byAttr = new Map();
    for (const [attr, value, sal] of list) {
      if (!byAttr.has(attr)) byAttr.set(attr, []);
      byAttr.get(attr).push([value, sal]);
    }
    rows.push({ heading: side });
    for (const [attr, values] of byAttr) {
      const best = Math.max(...values.map(([, v]) => v ?? -1));
      rows.push({ attr });
      for (const [value, sal] of values) rows.push({ attr, value, sal, best: sal === best, prev: s.previous[`${attr}=${value}`] });
    }
  };
  groups(s.objects, "object features");
  groups(s.actions, "actions and parameters");
  const barX = 130, barW = 160, rowH = 13;
  let y = 0;
  const parts = [];
  for (const r of rows) {
    if (r.heading) { y += 4; parts.push(`<text x="0" y="${y + 10}" font-size="11" font-weight="bold" fill="#1d3557">${esc(r.heading)}</text>`); y += rowH; continue; }
    if (r.value === undefined) { parts.push(`<text x="4" y="${y + 10}" font-size="11" fill="#555">${esc(r.attr)}</text>`); y += rowH; continue; }
    const w = (r.sal ?? 0) * barW;
    const fill = r.best ? "#e76f51" : "#a8c5da";
    parts.push(`<text x="${barX - 6}" y="${y + 10}" font-size="11" text-anchor="end">${esc(r.value)}</text>`,
      `<rect x="${barX}" y="${y + 2}" width="${barW}" height="${rowH - 3}" fill="#f1f1f1"/>`,
      `<rect class="bar${r.best ? " best" : ""}" data-attr="${esc(r.attr)}" data-value="${esc(r.value)}" x="${barX}" y="${y + 2}" width="${w.toFixed(1)}" height="${rowH - 3}" fill="${fill}"/>`);
    if (r.prev !== undefined && r.prev !== null && Math.abs(r.prev - (r.sal ?? 0)) > 1e-6) {
      const px = barX + r.prev * barW;
      parts.push(`<line x1="${px.toFixed(1)}" x2="${px.toFixed(1)}" y1="${y + 1}" y2="${y + rowH}" stroke="#333" stroke-width="1.5" stroke-dasharray="2,1"/>`);
    }
    parts.push(`<text x="${barX + barW + 5}" y="${y + 10}" font-size="10" fill="#555">${fmt(r.sal)}${r.best ? " ◀" : ""}</text>`);
    y += rowH;
  }
  const svg = $(".bars", card);
  svg.setAttribute("height", y + 14);
  parts.push(`<text x="0" y="${y + 11}" font-size="10" fill="#777">bar: saliency now (orange: the value picked) · dashed: before this update</text>`);
  svg.innerHTML = parts.join("");
}

function drawSound(card, d) {
  const svg = $(".sound", card);
  const W = 320, H = 110, top = 6, bottom = 92, lo = -90, hi = 0;
  const end = Math.max(view.simTime, d.levels.length ? d.levels[d.levels.length - 1].t : 0);
  const start = end - SOUND_WINDOW;
  const x = (t) => ((t - start) / SOUND_WINDOW) * W;
  const y = (db) => top + (1 - (Math.min(hi, Math.max(lo, db)) - lo) / (hi - lo)) * (bottom - top);
  const parts = [`<rect x="0" y="${top}" width="${W}" height="${bottom - top}" fill="#fafafa" stroke="#eee"/>`];
  for (const db of [-80, -60, -40, -20]) {
    parts.push(`<line x1="0" x2="${W}" y1="${y(db)}" y2="${y(db)}" stroke="#eee"/><text x="2" y="${y(db) - 1}" font-size="8" fill="#aaa">${db} dBFS</text>`);
  }
  for (const e of d.sound_events) {
    if (e.t + (e.duration || 0) < start) continue;
    parts.push(`<rect class="event" x="${x(e.t).toFixed(1)}" y="${top}" width="${Math.max(2, ((e.duration || 0) / SOUND_WINDOW) * W).toFixed(1)}" height="${bottom - top}" fill="#d62828" opacity="0.25"/>`);
  }
  const pts = d.levels.filter((p) => p.t >= start).map((p) => `${x(p.t).toFixed(1)},${y(p.level).toFixed(1)}`);
  if (pts.length) parts.push(`<polyline points="${pts.join(" ")}" fill="none" stroke="#1d3557" stroke-width="1.2"/>`);
  for (const r of d.interactions) {
    if (r.t < start) continue;
    parts.push(`<text x="${x(r.t).toFixed(1)}" y="${bottom + 12}" font-size="10" text-anchor="middle" fill="${r.sound ? "#d62828" : "#777"}">#${r.sequence}${r.sound ? " ♪" : ""}</text>`);
  }
  const recent = d.sound_events.filter((e) => e.t >= start).length;
  parts.push(`<text x="${W - 2}" y="${top + 10}" font-size="9" text-anchor="end" fill="#d62828">${recent} event${recent === 1 ? "" : "s"} in the last ${SOUND_WINDOW} s</text>`);
  svg.innerHTML = parts.join("");
}

function drawTimeline(card, d) {
  const svg = $(".timeline", card);
  const tl = d.timeline.filter((s) => s.t > 0);
  if (!tl.length) return;
  const W = svg.clientWidth || 600, barY = 4, barH = 18;
  const t0 = tl[0].t, t1 = Math.max(view.simTime, tl[tl.length - 1].t, t0 + 1);
  const x = (t) => ((t - t0) / (t1 - t0)) * (W - 2) + 1;
  const parts = [];
  for (let i = 0; i < tl.length; i++) {
    const a = tl[i], b = tl[i + 1];
    const xa = x(a.t), xb = b ? x(b.t) : x(t1);
    parts.push(`<rect x="${xa.toFixed(1)}" y="${barY}" width="${Math.max(0.5, xb - xa).toFixed(1)}" height="${barH}" fill="${STATE_COLOURS[a.state] || "#888"}"><title>${esc(a.state)} from ${a.t.toFixed(1)} s${a.failure ? ` (${esc(a.failure)})` : ""}</title></rect>`);
    if (a.failure) parts.push(`<text x="${xa.toFixed(1)}" y="${barY + barH - 4}" font-size="10" fill="#fff">!</text>`);
  }
  for (const r of d.interactions) {
    if (r.t < t0) continue;
    parts.push(`<circle cx="${x(r.t).toFixed(1)}" cy="${barY + barH + 6}" r="3.5" fill="${r.sound ? "#d62828" : "#fff"}" stroke="#333"/>`);
  }
  const seen = Object.keys(STATE_COLOURS).filter((s) => tl.some((x) => x.state === s));
  let lx = 0;
  for (const s of seen) {
    parts.push(`<rect x="${lx}" y="${barY + barH + 14}" width="9" height="9" fill="${STATE_COLOURS[s]}"/><text x="${lx + 12}" y="${barY + barH + 22}" font-size="10">${esc(s.replace("_", " "))}</text>`);
    lx += 20 + s.length * 5.6;
  }
  parts.push(`<text x="0" y="${barY + barH + 36}" font-size="10" fill="#777">${t0.toFixed(0)}–${t1.toFixed(0)} s sim time · ● an interaction (red: it made a sound)</text>`);
  svg.innerHTML = parts.join("");
}

function shortAction(a) {
  return a.replace(/^(poke|grasp) /, (m, t) => `${t[0].toUpperCase()} `).replace(/(speed|width|distance)=/g, "").replace(/ /g, " ");
}

function drawModel(card, d, robot) {
  const m = d.model;
  $(".stats", card).innerHTML = !m ? "no model yet" : !m.trained ? "not trained yet" :
    `model v${m.version} (${esc(m.classifier)}) on ${m.examples} interactions, ${m.positives} with sound` +
    (m.test_cases ? ` · against the world's ground truth over ${m.test_cases} pairs: recall <b>${fmt(m.recall)}</b>, accuracy ${fmt(m.accuracy)}, correct decision ${fmt(m.correct_decision, 0)}` : "");
  const dec = d.decision;
  $(".decision", card).innerHTML = !dec ? "" : dec.valid
    ? `asked to make a sound: <b>${esc(dec.action)}</b> on <b>${esc(dec.object_id)}</b> (confidence ${fmt(dec.confidence)}) ★`
    : "asked to make a sound: no pair is predicted to sound yet";
  const p = d.predictions;
  const svg = $(".grid", card);
  if (!p || !p.cells.length) { svg.setAttribute("height", 10); return; }
  const cell = 22, left = 92, topPad = 74;
  const col = new Map(p.actions.map((a, i) => [a, i]));
  const row = new Map(p.objects.map((o, i) => [o, i]));
  const parts = [];
  p.actions.forEach((a, i) => {
    const cx = left + i * cell + cell / 2;
    parts.push(`<text transform="translate(${cx + 3},${topPad - 4}) rotate(-60)" font-size="9.5">${esc(shortAction(a))}</text>`);
  });
  p.objects.forEach((o, j) => parts.push(`<text x="${left - 4}" y="${topPad + j * cell + 15}" font-size="11" text-anchor="end">${esc(o)}</text>`));
  // Confidences are the classifier's scores (an SVM's decision value): only their order means
  // something here, so each group (predicted to sound or not) is shaded by its own range.
  const range = (flag) => {
    const v = p.cells.filter((c) => c[2] === flag && c[3] !== null).map((c) => c[3]);
    return v.length ? [Math.min(...v), Math.max(...v)] : [0, 1];
  };
  const ranges = { true: range(true), false: range(false) };
  for (const [o, a, sound, conf] of p.cells) {
    const cx = left + col.get(a) * cell, cy = topPad + row.get(o) * cell;
    const [lo, hi] = ranges[sound];
    const c = conf === null ? 0 : hi > lo ? (conf - lo) / (hi - lo) : 1;
    const fill = conf === null ? "#eee" : sound ? `rgba(214,40,40,${(0.35 + 0.6 * c).toFixed(2)})`
      : `rgba(69,123,157,${(0.06 + 0.3 * c).toFixed(2)})`;
    parts.push(`<rect class="cell${sound ? " sounds" : ""}" x="${cx}" y="${cy}" width="${cell - 2}" height="${cell - 2}" fill="${fill}" stroke="${sound ? "#9d0208" : "#ddd"}" stroke-width="1"><title>${esc(o)} · ${esc(a)}: ${sound ? "sound" : "no sound"} (confidence ${fmt(conf)})</title></rect>`);
  }
  const mark = (r, shape) => {
    if (!col.has(r.action) || !row.has(r.object_id)) return;
    const cx = left + col.get(r.action) * cell + (cell - 2) / 2, cy = topPad + row.get(r.object_id) * cell + (cell - 2) / 2;
    const fill = r.sound ? "#111" : "#fff";
    parts.push(shape === "own" ? `<circle cx="${cx - 4}" cy="${cy}" r="3.5" fill="${fill}" stroke="#222"/>`
      : `<rect x="${cx + 1}" y="${cy - 3}" width="6" height="6" transform="rotate(45 ${cx + 4} ${cy})" fill="${fill}" stroke="#222"/>`);
  };
  for (const [other, od] of Object.entries(view.data)) {
    for (const r of od.interactions) mark(r, other === robot ? "own" : "seen");
  }
  if (dec && dec.valid && col.has(dec.action) && row.has(dec.object_id)) {
    parts.push(`<text x="${left + col.get(dec.action) * cell + 10}" y="${topPad + row.get(dec.object_id) * cell + 9}" font-size="10" text-anchor="middle">★</text>`);
  }
  const h = topPad + p.objects.length * cell + 2;
  svg.setAttribute("height", h);
  svg.setAttribute("width", Math.max(left + p.actions.length * cell + 10, 560));
  svg.innerHTML = parts.join("");
}

function drawLog(records) {
  const body = $("#log tbody");
  const sorted = [...records].sort((a, b) => a.t - b.t);
  for (const r of sorted) {
    const tr = document.createElement("tr");
    tr.dataset.robot = r.robot;
    tr.dataset.sequence = r.sequence;
    tr.className = `new${r.sound ? " sound" : ""}`;
    const by = r.demonstration ? `${esc(r.strategy)} (${esc(r.demonstration)})`
      : r.switcher ? `${esc(r.switcher)} → <b>${esc(r.chosen)}</b>` : esc(r.strategy);
    tr.innerHTML = `<td>${r.t.toFixed(1)}</td><td>${esc(r.robot)}</td><td>${r.sequence}</td><td>${by}</td>` +
      `<td>${esc(r.object_id)}</td><td>${esc(r.action)}</td>` +
      `<td class="outcome">${r.sound ? `SOUND${r.sound_level !== null ? ` (${r.sound_level.toFixed(0)} dBFS)` : ""}` : "silence"}</td>`;
    body.insertBefore(tr, body.firstChild);
  }
  while (body.rows.length > LOG_ROWS) body.deleteRow(body.rows.length - 1);
  document.body.dataset.interactions = Object.values(view.data).reduce((n, d) => n + d.interactions.length, 0);
}

// ---- the connection --------------------------------------------------------------------------
function connect() {
  const ws = new WebSocket(`${location.protocol === "https:" ? "wss" : "ws"}://${location.host}/ws`);
  const pill = $("#connection");
  ws.onopen = () => { view.connected = true; document.body.dataset.connected = "true"; pill.textContent = "live"; pill.className = "pill on"; };
  ws.onmessage = (event) => { view.arrived = now(); apply(JSON.parse(event.data)); };
  ws.onclose = () => {
    // The page keeps showing what it had (a session's final state outlives its view); a
    // new connection starts from everything again (see apply: hello).
    view.connected = false;
    document.body.dataset.connected = "false";
    pill.textContent = "view stopped: last state shown, reconnecting…";
    pill.className = "pill off";
    setTimeout(connect, 2000);
  };
}
connect();
