// SPDX-License-Identifier: MIT
// kiip live's browser view: a Foxglove WebSocket client (foxglove.websocket.v1, JSON
// channels) drawing the markers coloured by fit quality, the actor's joints and limbs, the
// retargeted character beside it, the calibration steps and report, and a plot of the last
// seconds of per-joint residual and latency. World: Foxglove's (z up, metres).
// window.kiipView exposes counters and the scene for tests.
import * as THREE from "./three.module.js";

const view = document.getElementById("view");
const $ = (id) => document.getElementById(id);
const state = {
  frames: 0, messages: 0, markers: 0, joints: 0, characterJoints: 0, connected: false,
  status: null, webgl: false, arrivals: [],
};
window.kiipView = state;

// ---- the scene ----
let renderer = null;
try {
  renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
  state.webgl = true;
} catch (e) {
  console.error(`WebGL unavailable: ${e.message}`);
}
const scene = new THREE.Scene();
scene.background = new THREE.Color(0x15171c);
state.scene = scene;
const camera = new THREE.PerspectiveCamera(45, 1, 0.05, 100);
camera.up.set(0, 0, 1);
camera.position.set(0.6, -3.4, 1.5);
const target = new THREE.Vector3(0.6, 0, 0.9);
camera.lookAt(target);
scene.add(new THREE.HemisphereLight(0xffffff, 0x334455, 2.0));
const grid = new THREE.GridHelper(8, 16, 0x445566, 0x2a2f38);
grid.rotation.x = Math.PI / 2;  // onto the floor (z up)
scene.add(grid);

const sphere = new THREE.SphereGeometry(0.5, 12, 8);
function spheres(count, name) {
  const mesh = new THREE.InstancedMesh(sphere, new THREE.MeshBasicMaterial({ color: 0xffffff }), count);
  mesh.name = name;
  mesh.count = 0;
  mesh.frustumCulled = false;
  scene.add(mesh);
  return mesh;
}
function lines(capacity, color, name) {
  const geometry = new THREE.BufferGeometry();
  geometry.setAttribute("position", new THREE.BufferAttribute(new Float32Array(capacity * 3), 3));
  geometry.setDrawRange(0, 0);
  const segments = new THREE.LineSegments(geometry, new THREE.LineBasicMaterial({ color }));
  segments.name = name;
  segments.frustumCulled = false;
  scene.add(segments);
  return segments;
}
const markerMesh = spheres(256, "markers");
const jointMesh = spheres(64, "actor joints");
const characterMesh = spheres(256, "character joints");
const actorLines = lines(256, 0xe6e6f2, "actor limbs");
const characterLines = lines(1024, 0xbf99ff, "character bones");

const matrix = new THREE.Matrix4();
const color = new THREE.Color();
function setSpheres(mesh, list, scale = 1.5) {
  mesh.count = Math.min(list.length, mesh.instanceMatrix.count);
  for (let i = 0; i < mesh.count; ++i) {
    const s = list[i];
    const p = s.pose.position;
    const d = s.size.x * scale;
    matrix.makeScale(d, d, d).setPosition(p.x, p.y, p.z);
    mesh.setMatrixAt(i, matrix);
    // Foxglove colours are sRGB values: shown as sent.
    mesh.setColorAt(i, color.setRGB(s.color.r, s.color.g, s.color.b, THREE.SRGBColorSpace));
  }
  mesh.instanceMatrix.needsUpdate = true;
  if (mesh.instanceColor) mesh.instanceColor.needsUpdate = true;
}
function setLines(segments, entityLines) {
  const array = segments.geometry.attributes.position.array;
  let n = 0;
  for (const line of entityLines)
    for (const p of line.points) {
      if (n * 3 + 2 >= array.length) break;
      array[n * 3] = p.x; array[n * 3 + 1] = p.y; array[n * 3 + 2] = p.z;
      ++n;
    }
  segments.geometry.setDrawRange(0, n);
  segments.geometry.attributes.position.needsUpdate = true;
}

// ---- the plot: last 10 s of per-joint residual (mm) and latency (ms) ----
const plot = $("plot");
const history = [];  // {t, residual: [...], latency}
const plotSeconds = 10;
function drawPlot() {
  const w = (plot.width = plot.clientWidth), h = (plot.height = plot.clientHeight);
  const g = plot.getContext("2d");
  g.fillStyle = "#111318"; g.fillRect(0, 0, w, h);
  g.font = "11px system-ui"; g.fillStyle = "#99a";
  g.fillText("per-joint residual (mm, thin, left scale 0-5)   latency frame in -> out (ms, white, right scale 0-5)", 8, 13);
  if (history.length < 2) return;
  const t1 = history[history.length - 1].t, t0 = t1 - plotSeconds;
  const x = (t) => ((t - t0) / plotSeconds) * w;
  const y = (v) => h - 4 - Math.min(v / 5, 1) * (h - 22);
  const joints = history[history.length - 1].residual.length;
  for (let j = 0; j < joints; ++j) {
    g.strokeStyle = `hsl(${(j * 360) / joints}, 70%, 60%)`; g.lineWidth = 1; g.beginPath();
    let pen = false;
    for (const s of history) {
      const v = s.residual[j];
      if (v === null || v === undefined) { pen = false; continue; }
      pen ? g.lineTo(x(s.t), y(v)) : g.moveTo(x(s.t), y(v));
      pen = true;
    }
    g.stroke();
  }
  g.strokeStyle = "#fff"; g.lineWidth = 2; g.beginPath();
  history.forEach((s, i) => (i ? g.lineTo(x(s.t), y(s.latency)) : g.moveTo(x(s.t), y(s.latency))));
  g.stroke();
}

// ---- the panel ----
function showStatus(s) {
  state.status = s;
  $("source").textContent = s.source;
  $("frame").textContent = `${s.frame} (${s.time.toFixed(2)} s) ${s.phase}`;
  $("latency").textContent = `${s.p50Ms.toFixed(2)} / ${s.p99Ms.toFixed(2)} ms`;
  $("clients").textContent = `${s.clients}`;
  $("dropped").textContent = `${s.dropped} / ${s.skipped}`;
  $("visible").textContent = `${s.markersVisible}`;
  const order = ["capturing the gym", "calibrating", "solving"];
  const now = s.phase === "waiting for the gym" ? 0 : order.indexOf(s.phase);
  document.querySelectorAll("#steps li").forEach((li, i) => {
    li.className = i < now || (s.phase === "solving" && i === now) ? "done" : i === now ? "now" : "";
  });
  if (s.phase === "capturing the gym") $("calstatus").textContent = `gym ${(s.gymProgress * 100).toFixed(0)} %`;
  else if (s.status !== undefined) $("calstatus").textContent = s.status;
  if (s.report !== undefined) $("report").textContent = s.report;
  history.push({ t: s.time, residual: s.residualMm, latency: s.latencyMs });
  while (history.length && history[0].t < s.time - plotSeconds) history.shift();
  if (history.length > 1 && history[history.length - 2].t > s.time) history.splice(0, history.length - 1);
}

// ---- the WebSocket ----
const topics = new Map();  // subscription id -> topic
let socket = null;
const decoder = new TextDecoder();
function connect() {
  socket = new WebSocket(`ws://${location.host}/`, ["foxglove.websocket.v1"]);
  socket.binaryType = "arraybuffer";
  socket.onopen = () => { state.connected = true; $("conn").textContent = "connected"; $("conn").className = "ok"; };
  socket.onclose = () => {
    state.connected = false; $("conn").textContent = "disconnected"; $("conn").className = "bad";
    setTimeout(connect, 1000);
  };
  socket.onmessage = (event) => {
    if (typeof event.data === "string") {
      const m = JSON.parse(event.data);
      if (m.op === "advertise") {
        // What the page draws; the FrameTransforms channels are for Foxglove and other clients.
        const wanted = ["/markers", "/actor/skeleton", "/character/skeleton", "/kiip/status"];
        const subscriptions = m.channels.filter((c) => wanted.includes(c.topic))
          .map((c) => { topics.set(c.id, c.topic); return { id: c.id, channelId: c.id }; });
        socket.send(JSON.stringify({ op: "subscribe", subscriptions }));
      }
      return;
    }
    const bytes = new DataView(event.data);
    if (bytes.getUint8(0) !== 1) return;
    const topic = topics.get(bytes.getUint32(1, true));
    const message = JSON.parse(decoder.decode(new Uint8Array(event.data, 13)));
    ++state.messages;
    if (topic === "/markers") {
      ++state.frames;
      state.arrivals.push(performance.now());
      if (state.arrivals.length > 480) state.arrivals.shift();
      const list = message.entities[0]?.spheres ?? [];
      state.markers = list.length;
      setSpheres(markerMesh, list);
    } else if (topic === "/actor/skeleton") {
      const e = message.entities[0];
      state.joints = e.spheres.length;
      setSpheres(jointMesh, e.spheres);
      setLines(actorLines, e.lines);
    } else if (topic === "/character/skeleton") {
      const e = message.entities[0];
      state.characterJoints = e.spheres.length;
      setSpheres(characterMesh, e.spheres);
      setLines(characterLines, e.lines);
    } else if (topic === "/kiip/status") {
      showStatus(message);
    }
  };
}
$("calibrate").onclick = () => {
  if (socket && socket.readyState === 1)
    socket.send(JSON.stringify({ op: "kiip.calibrate", seconds: Number($("seconds").value) }));
};

function resize() {
  const w = view.clientWidth, h = view.clientHeight;
  camera.aspect = w / Math.max(h, 1);
  camera.updateProjectionMatrix();
  if (renderer) renderer.setSize(w, h);
}
if (renderer) view.appendChild(renderer.domElement);
window.addEventListener("resize", resize);
resize();
function frame() {
  const a = state.arrivals;
  if (a.length > 1) $("rate").textContent = `${((a.length - 1) / ((a[a.length - 1] - a[0]) / 1000)).toFixed(1)} Hz`;
  if (renderer) renderer.render(scene, camera);
  drawPlot();
  requestAnimationFrame(frame);
}
connect();
frame();
