// SPDX-License-Identifier: MIT
// A VMC receiver (a "Marionette") for kiip live's tests, on the npm `osc` package: receives
// OSC bundles on UDP, and writes one JSON line per bundle: its arrival time (ms), the
// /VMC/Ext/T time, /VMC/Ext/OK's arguments and every /VMC/Ext/Bone/Pos (name -> p, q as sent,
// Unity's left-handed frame). Ends 1.5 s after the last bundle (or after 60 s without any).
//   node vmc_receiver.mjs PORT OUT.jsonl
import osc from "osc";
import { createWriteStream } from "node:fs";
import dgram from "node:dgram";

const [portText, out] = process.argv.slice(2);
const file = createWriteStream(out);
// Our own socket, with room for bursts while node's event loop is busy.
const socket = dgram.createSocket({ type: "udp4", recvBufferSize: 8 << 20 });
socket.bind(Number(portText), "127.0.0.1");
const port = new osc.UDPPort({ socket, metadata: true });
let last = 0, bundles = 0;
port.on("bundle", (bundle) => {
  const record = { arrival: performance.now(), bones: {} };
  for (const p of bundle.packets) {
    const v = (p.args ?? []).map((a) => a.value);
    if (p.address === "/VMC/Ext/T") record.t = v[0];
    else if (p.address === "/VMC/Ext/OK") record.ok = v;
    else if (p.address === "/VMC/Ext/Root/Pos") record.root = v;
    else if (p.address === "/VMC/Ext/Bone/Pos") record.bones[v[0]] = v.slice(1);
  }
  file.write(JSON.stringify(record) + "\n");
  last = performance.now();
  ++bundles;
});
port.on("error", (e) => console.error(`osc: ${e.message}`));
port.on("ready", () => console.error(`listening on ${portText}`));
port.open();
const started = performance.now();
setInterval(() => {
  const now = performance.now();
  if ((bundles > 0 && now - last > 1500) || (bundles === 0 && now - started > 60000)) {
    file.end(() => { console.log(JSON.stringify({ bundles })); process.exit(0); });
  }
}, 100);
