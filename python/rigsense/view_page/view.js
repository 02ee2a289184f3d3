// The live view's page: server-sent events from rigsense.view -> one pane per sensor (the
// runner's thumbnail with the scene projected into it), the 3-D room (room.js, three.js) and the
// primitives table. Everything it shows is also summarised in #view-state (JSON) and the body's
// data-runner / data-server attributes, so a script or a headless browser can check the page.

// Bones of report 001's 10 upper-body joints (world/skeleton.hpp's order).
export const BONES = [[0, 1], [0, 2], [2, 3], [3, 4], [4, 5], [0, 6], [6, 7], [7, 8], [8, 9]];
const COLOURS = ["#4cf", "#f94", "#9f6", "#f6c", "#ff5", "#8af"];
export const personColour = (id) => COLOURS[((id % COLOURS.length) + COLOURS.length) % COLOURS.length];

const view = {
  server: "connecting",   // connecting | connected | lost (the view server's event stream)
  runner: "waiting",      // waiting | connected | lost (the runner, as the view server hears it)
  runnerInfo: null,
  events: 0,
  serverLosses: 0,
  panes: {},              // sensor -> {frames, width, height, timestamp_s, overlays, loaded}
  primitives: {valid: 0, total: 0},
  scene: null,            // room.js's summary
  three: null,            // true: three.js loaded; false: missing; string: why it failed
  errors: [],
};
window.rigsenseView = view;

let latestScene = null;
let roomSceneSeq = -1;    // the scene the room last drew (the server's scene_seq)
let room = null;          // room.js's Room, once three.js has loaded
const paneElements = {};  // sensor -> {root, img, canvas, header}

function setStatus() {
  document.body.dataset.runner = view.runner;
  document.body.dataset.server = view.server;
  const el = document.getElementById("status");
  const r = view.runnerInfo;
  if (view.server === "lost") {
    el.textContent = "view server lost: reconnecting...";
  } else if (view.server === "connecting") {
    el.textContent = "connecting to the view server...";
  } else if (view.runner === "lost") {
    el.textContent = `runner lost: nothing from ${r.endpoint} for ${r.last_message_age_s.toFixed(1)} s; reconnecting...`;
  } else if (view.runner === "waiting") {
    el.textContent = `waiting for the runner at ${r ? r.endpoint : "?"}...`;
  } else {
    el.textContent = `runner connected (${r.endpoint}), ${r.messages} messages`;
    // primitives but, after a few updates, no scene: the runner's preview is off
    if (!latestScene && view.events > 8) el.textContent += ' - no preview stream: add "preview" to the runner\'s config';
  }
}

function writeState() {
  document.getElementById("view-state").textContent = JSON.stringify(view);
}

function ensurePane(sensor, kind) {
  if (paneElements[sensor]) return paneElements[sensor];
  const root = document.createElement("div");
  root.className = "pane";
  root.dataset.sensor = sensor;
  root.innerHTML = `<div class="label"></div><div class="frame"><div class="empty">no frame yet</div></div>`;
  root.querySelector(".label").textContent = kind ? `${sensor} (${kind})` : sensor;
  const panes = document.getElementById("panes");
  // panes in the rig's order: cameras and Kinects as the rig file lists them
  panes.appendChild(root);
  const p = {root, img: null, canvas: null, header: null};
  paneElements[sensor] = p;
  view.panes[sensor] = {frames: 0, width: 0, height: 0, timestamp_s: null, overlays: 0, loaded: 0};
  return p;
}

function showFrame(sensor, frame) {
  const p = ensurePane(sensor);
  if (!p.img) {
    const box = p.root.querySelector(".frame");
    box.innerHTML = "";
    p.img = document.createElement("img");
    p.canvas = document.createElement("canvas");
    box.appendChild(p.img);
    box.appendChild(p.canvas);
    p.img.addEventListener("load", () => {
      view.panes[sensor].loaded++;
      view.panes[sensor].width = p.img.naturalWidth;
      view.panes[sensor].height = p.img.naturalHeight;
      drawOverlay(sensor);
      writeState();
    });
  }
  p.header = frame.header;
  const s = view.panes[sensor];
  s.frames++;
  s.timestamp_s = frame.header.timestamp_s;
  p.img.src = "data:image/jpeg;base64," + frame.jpeg_base64;
}

// --- overlays: the scene's 3-D contents projected into each sensor --------------------------------

function sensorOf(scene, id) {
  return scene && scene.rig ? scene.rig.sensors.find((s) => s.id === id) : null;
}

/// world point -> thumbnail pixel (pinhole, no distortion: a thumbnail is too small to tell), or null
function project(sensor, scale, x) {
  if (!x) return null;
  const R = sensor.world_from_sensor.R, t = sensor.world_from_sensor.t, K = sensor.intrinsics;
  const d = [x[0] - t[0], x[1] - t[1], x[2] - t[2]];
  // sensor_from_world = R^T (x - t)
  const c = [0, 1, 2].map((i) => R[0][i] * d[0] + R[1][i] * d[1] + R[2][i] * d[2]);
  if (c[2] <= 0.05) return null;
  return [(K.fx * c[0] / c[2] + K.cx) * scale, (K.fy * c[1] / c[2] + K.cy) * scale];
}

function along(origin, direction, metres) {
  return origin && direction ? origin.map((v, i) => v + metres * direction[i]) : null;
}

function drawOverlay(sensor) {
  const p = paneElements[sensor];
  if (!p || !p.img || !p.img.naturalWidth) return;
  const w = p.img.naturalWidth, h = p.img.naturalHeight;
  p.canvas.width = w;
  p.canvas.height = h;
  const g = p.canvas.getContext("2d");
  g.clearRect(0, 0, w, h);
  const scene = latestScene, cal = sensorOf(scene, sensor);
  let drawn = 0;
  p.root.classList.toggle("selected", !!(scene && scene.landmarks && scene.landmarks.sensor === sensor));
  if (!scene || !cal || !p.header) {
    view.panes[sensor].overlays = 0;
    return;
  }
  const scale = p.header.scale;
  const line = (a, b, colour, width = 2) => {
    if (!a || !b) return;
    g.strokeStyle = colour;
    g.lineWidth = width;
    g.beginPath();
    g.moveTo(a[0], a[1]);
    g.lineTo(b[0], b[1]);
    g.stroke();
    drawn++;
  };
  const dot = (a, colour, r = 3) => {
    if (!a) return;
    g.fillStyle = colour;
    g.beginPath();
    g.arc(a[0], a[1], r, 0, 2 * Math.PI);
    g.fill();
    drawn++;
  };
  const text = (a, s, colour) => {
    if (!a) return;
    g.font = "bold 12px sans-serif";
    g.fillStyle = "rgba(0,0,0,.6)";
    g.fillRect(a[0] + 4, a[1] - 12, g.measureText(s).width + 4, 14);
    g.fillStyle = colour;
    g.fillText(s, a[0] + 6, a[1]);
  };
  for (const person of scene.people || []) {
    const colour = personColour(person.id);
    const px = person.joints.map((j) => project(cal, scale, j));
    for (const [a, b] of BONES) line(px[a], px[b], colour);
    px.forEach((q) => dot(q, colour, 2.5));
    text(px[1], `${person.is_child ? "child " : ""}${person.id}`, colour);
  }
  for (const f of scene.faces || []) {
    const c = project(cal, scale, f);
    if (c) {
      g.strokeStyle = "#fc3";
      g.lineWidth = 1.5;
      g.strokeRect(c[0] - 10, c[1] - 12, 20, 24);
      drawn++;
    }
  }
  for (const [ray, colour] of [[scene.head_gaze, "#fc3"], [scene.eye_gaze, "#3ff"]]) {
    if (ray) line(project(cal, scale, ray.origin), project(cal, scale, along(ray.origin, ray.direction, 0.4)), colour);
  }
  if (scene.eyes) [scene.eyes.left, scene.eyes.right].forEach((e) => dot(project(cal, scale, e), "#3ff", 2));
  if (scene.landmarks && scene.landmarks.sensor === sensor) {
    for (const q of scene.landmarks.points_px) dot([q[0] * scale, q[1] * scale], "#f3f", 1.3);
  }
  for (const o of scene.objects || []) {
    const c = project(cal, scale, o.position);
    dot(c, "#f44", 5);
    text(c, `#${o.id}`, "#f88");
  }
  view.panes[sensor].overlays = drawn;
}

// --- primitives table -----------------------------------------------------------------------------

function fmt(v) {
  if (v === null || v === undefined) return "-";
  return Math.abs(v) >= 100 ? v.toFixed(0) : v.toFixed(3).replace(/\.?0+$/, "");
}

function showPrimitives(primitives) {
  const body = document.querySelector("#primitives tbody");
  const topics = Object.keys(primitives).sort((a, b) => {
    const sa = a.startsWith("/sensory") ? 0 : 1, sb = b.startsWith("/sensory") ? 0 : 1;
    return sa - sb || a.localeCompare(b);
  });
  let valid = 0;
  const rows = topics.map((topic) => {
    const m = primitives[topic];
    if (m.state === 1) valid++;
    const name = topic.replace(/^\/[^/]+\//, "").replace(/:o$/, "");
    const vec = (m.vector || []).slice(0, 12).map(fmt).join(" ") + ((m.vector || []).length > 12 ? " ..." : "");
    const note = m.state === 1 ? (m.text || "") : (m.note || "no data");
    return `<tr class="${m.state === 1 ? "valid" : "invalid"}" data-topic="${topic}"><td>${name}</td>` +
           `<td class="value">${m.state === 1 ? vec : ""}<br><small>${escape(note)}</small></td></tr>`;
  });
  body.innerHTML = rows.join("");
  view.primitives = {valid, total: topics.length};
}

function escape(s) {
  return String(s).replace(/[&<>"]/g, (c) => ({"&": "&amp;", "<": "&lt;", ">": "&gt;", '"': "&quot;"}[c]));
}

// --- the event stream ------------------------------------------------------------------------------

function onState(state) {
  view.events++;
  view.server = "connected";
  view.runnerInfo = state.runner;
  view.runner = state.runner.state;
  if (state.scene) {
    latestScene = state.scene;
    for (const s of state.scene.rig.sensors) ensurePane(s.id, s.kind);
  }
  for (const [sensor, frame] of Object.entries(state.frames || {})) {
    if (frame.jpeg_base64) showFrame(sensor, frame);
    else if (paneElements[sensor]) paneElements[sensor].header = frame.header;
  }
  for (const sensor of Object.keys(paneElements)) drawOverlay(sensor);
  showPrimitives(state.primitives || {});
  if (room && latestScene && state.scene_seq !== roomSceneSeq) {
    view.scene = room.update(latestScene);
    roomSceneSeq = state.scene_seq;
  }
  document.getElementById("clock").textContent =
      latestScene ? `data time ${latestScene.timestamp_s.toFixed(2)} s` : "";
  setStatus();
  writeState();
}

function connect() {
  const source = new EventSource("/events");
  source.onmessage = (e) => {
    try {
      onState(JSON.parse(e.data));
    } catch (err) {
      view.errors.push(String(err));
      writeState();
    }
  };
  source.onerror = () => {
    // EventSource retries by itself (the server asks for every second); say so meanwhile
    if (view.server !== "lost") view.serverLosses++;
    view.server = "lost";
    setStatus();
    writeState();
  };
}

async function loadRoom() {
  const note = document.getElementById("room-note");
  try {
    const config = await (await fetch("/config.json")).json();
    if (!config.three) {
      view.three = false;
      note.textContent = "3-D view unavailable: three.js is not installed (scripts/fetch-web-assets)";
      return;
    }
    const {Room} = await import("./room.js");
    room = new Room(document.getElementById("room"));
    view.three = true;
    note.textContent = "world frame; drag to turn, scroll to zoom";
    if (latestScene) view.scene = room.update(latestScene);
  } catch (err) {
    view.three = `failed: ${err}`;
    note.textContent = `3-D view failed: ${err}`;
  }
  writeState();
}

loadRoom().then(connect);
setStatus();
writeState();
