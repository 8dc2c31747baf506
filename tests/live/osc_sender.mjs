// SPDX-License-Identifier: MIT
// An OSC marker sender for kiip live's tests, on the npm `osc` package (not Kiip's code):
// replays a TRC take (y-up, mm) over UDP in the address scheme of docs/live.md, and misbehaves
// on purpose in between, as real senders do:
//   1. /kiip/labels in reverse column order, then FRAMES_A frames as /kiip/frame FRAME TIME x y z...
//   2. garbage: random bytes, a truncated bundle, a /kiip/frame with a string for FRAME,
//      coordinates that are not triples
//   3. silence for 1.2 s (the sender "dies")
//   4. a restart from frame 0: the rest as bundles of /kiip/marker LABEL x y z + /kiip/frame
//   node osc_sender.mjs PORT TAKE.trc FRAMES_A
import osc from "osc";
import dgram from "node:dgram";
import { readFileSync } from "node:fs";

const [portText, trcPath, framesAText] = process.argv.slice(2);
const port = Number(portText);
const lines = readFileSync(trcPath, "utf8").split("\n");
const rate = Number(lines[2].split("\t")[0]);
const labels = lines[3].split("\t").slice(2).filter((l) => l.length);
const rows = lines.slice(5).filter((l) => l.trim().length).map((l) => l.split("\t").map(Number));
const framesA = Number(framesAText);
const socket = dgram.createSocket("udp4");
const send = (buffer) => new Promise((ok) => socket.send(buffer, port, "127.0.0.1", ok));
const f = (v) => ({ type: "f", value: v });
const order = labels.map((_, i) => labels.length - 1 - i);  // announced in reverse

const sleep = (ms) => new Promise((ok) => setTimeout(ok, ms));
async function paced(count, first, sendFrame) {
  const start = performance.now();
  for (let k = 0; k < count; ++k) {
    const due = start + (k * 1000) / rate;
    const wait = due - performance.now();
    if (wait > 1) await sleep(wait);
    await sendFrame(first + k);
  }
}
const xyz = (row, m) => [row[2 + 3 * m], row[3 + 3 * m], row[4 + 3 * m]];

await send(Buffer.from(osc.writePacket({ address: "/kiip/labels", args: order.map((m) => ({ type: "s", value: labels[m] })) })));
await paced(framesA, 0, async (k) => {
  const row = rows[k];
  const args = [{ type: "i", value: k }, f(k / rate)];
  for (const m of order) for (const v of xyz(row, m)) args.push(f(v));
  await send(Buffer.from(osc.writePacket({ address: "/kiip/frame", args })));
});
// Garbage.
for (let g = 0; g < 20; ++g) await send(Buffer.from(Array.from({ length: 64 }, () => Math.floor(Math.random() * 256))));
const good = Buffer.from(osc.writePacket({ timeTag: osc.timeTag(0), packets: [{ address: "/kiip/frame", args: [{ type: "i", value: 1 }, f(0)] }] }));
await send(good.subarray(0, good.length - 6));
await send(Buffer.from(osc.writePacket({ address: "/kiip/frame", args: [{ type: "s", value: "one" }, f(0)] })));
await send(Buffer.from(osc.writePacket({ address: "/kiip/frame", args: [{ type: "i", value: 7 }, f(0), f(1), f(2)] })));
// The sender dies, then comes back from frame 0 with labelled markers in bundles.
await sleep(1200);
const framesB = rows.length - framesA;
await paced(framesB, 0, async (k) => {
  const row = rows[framesA + k];
  const packets = labels.map((label, m) => ({ address: "/kiip/marker", args: [{ type: "s", value: label }, ...xyz(row, m).map(f)] }));
  packets.push({ address: "/kiip/frame", args: [{ type: "i", value: k }, f((framesA + k) / rate)] });
  await send(Buffer.from(osc.writePacket({ timeTag: osc.timeTag(0), packets })));
});
socket.close();
console.log(JSON.stringify({ labels: labels.length, framesA, framesB, rate }));
