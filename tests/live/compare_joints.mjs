// SPDX-License-Identifier: MIT
// Compares the joints a Foxglove client received (frame,joint,x,y,z in metres) with
// `kiip solve --joints` of the same take (frame,time,<joint>.x,... in the file's units,
// mm). The take is a z-up C3D, whose axes are Foxglove's, so only units differ.
//   node compare_joints.mjs RECEIVED.csv SOLVE.csv TOLERANCE_M MIN_FRAMES
import { readFileSync } from "node:fs";

const [receivedPath, solvePath, tolText, minFramesText] = process.argv.slice(2);
const solve = readFileSync(solvePath, "utf8").trim().split("\n");
const header = solve[0].split(",");
const ref = new Map();
for (const line of solve.slice(1)) {
  const cells = line.split(",");
  ref.set(Number(cells[0]), cells);
}
const column = new Map();
for (let i = 2; i < header.length; i += 3) column.set(header[i].replace(/\.x$/, ""), i);
let worst = 0, compared = 0;
const frames = new Set();
for (const line of readFileSync(receivedPath, "utf8").trim().split("\n").slice(1)) {
  const [frameText, joint, x, y, z] = line.split(",");
  const row = ref.get(Number(frameText));
  const i = column.get(joint);
  if (!row || i === undefined) throw new Error(`no reference for frame ${frameText} joint ${joint}`);
  if (row[i] === "") throw new Error(`frame ${frameText} ${joint}: kiip solve has no value, live sent one`);
  const got = [Number(x), Number(y), Number(z)];
  for (let a = 0; a < 3; ++a) worst = Math.max(worst, Math.abs(got[a] - Number(row[i + a]) * 0.001));
  ++compared;
  frames.add(Number(frameText));
}
const tolerance = Number(tolText);
console.log(`compared ${compared} joint positions over ${frames.size} frames; max difference ${worst.toExponential(3)} m`);
if (frames.size < Number(minFramesText)) { console.error(`only ${frames.size} frames, expected ${minFramesText}`); process.exit(1); }
if (!(worst <= tolerance)) { console.error(`max difference ${worst} m above ${tolerance} m`); process.exit(1); }
