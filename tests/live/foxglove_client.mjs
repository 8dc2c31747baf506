// SPDX-License-Identifier: MIT
// A Foxglove WebSocket client for kiip live's tests, built on @foxglove/ws-protocol's
// FoxgloveClient (not on Kiip's code). Modes:
//   joints URL OUT.csv RATE   subscribe /actor/joints; write frame,joint,x,y,z (metres, as
//                             received) and print {"frames","rate"} measured on arrival
//   all URL                   subscribe every channel; print messages per topic
//   stall URL                 subscribe every channel, then stop reading the socket
// Every mode ends when the server closes the connection.
import wsProtocol from "@foxglove/ws-protocol";  // CommonJS: no named exports

import WebSocket from "ws";
import { writeFileSync } from "node:fs";

const { FoxgloveClient } = wsProtocol;

const [mode, url, out, rateText] = process.argv.slice(2);
const ws = new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]);
const client = new FoxgloveClient({ ws });
const decoder = new TextDecoder();
const topicOf = new Map();   // subscription id -> topic
const counts = {};
const rows = ["frame,joint,x,y,z"];
const arrivals = [];          // ms, one per /actor/joints message
let seenFrames = new Set();
let subscribedProtocol = "";

client.on("open", () => { subscribedProtocol = ws.protocol; });
client.on("error", (e) => { console.error(`client error: ${e.message ?? e}`); });
client.on("advertise", (channels) => {
  for (const c of channels) {
    if (mode === "joints" && c.topic !== "/actor/joints") continue;
    if (c.encoding !== "json") throw new Error(`unexpected encoding ${c.encoding}`);
    topicOf.set(client.subscribe(c.id), c.topic);
  }
  if (mode === "stall") {
    // Stop reading after the first data: the server must skip, then drop us.
    setTimeout(() => ws._socket.pause(), 300);
  }
});
client.on("message", ({ subscriptionId, timestamp, data }) => {
  const topic = topicOf.get(subscriptionId);
  counts[topic] = (counts[topic] ?? 0) + 1;
  if (mode !== "joints") return;
  arrivals.push(performance.now());
  const message = JSON.parse(decoder.decode(data));
  const frame = Math.round(Number(timestamp) * 1e-9 * Number(rateText));
  if (seenFrames.has(frame)) throw new Error(`frame ${frame} received twice`);
  seenFrames.add(frame);
  for (const t of message.transforms) {
    if (t.parent_frame_id !== "world") throw new Error(`parent ${t.parent_frame_id}`);
    const joint = t.child_frame_id.replace(/^actor\//, "");
    const p = t.translation;
    rows.push(`${frame},${joint},${p.x},${p.y},${p.z}`);
  }
});
client.on("close", () => {
  const summary = { protocol: subscribedProtocol, counts };
  if (mode === "joints") {
    writeFileSync(out, rows.join("\n") + "\n");
    const n = arrivals.length;
    summary.frames = n;
    summary.rate = n > 1 ? (n - 1) / ((arrivals[n - 1] - arrivals[0]) / 1000) : 0;
  }
  console.log(JSON.stringify(summary));
  process.exit(0);
});
// A guard against a server that never closes: 120 s, or KIIP_CLIENT_TIMEOUT_S.
setTimeout(() => { console.error("client: timed out"); process.exit(3); },
           1000 * Number(process.env.KIIP_CLIENT_TIMEOUT_S ?? 120));
