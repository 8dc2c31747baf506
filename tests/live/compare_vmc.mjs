// SPDX-License-Identifier: MIT
// Decodes the VMC bundles a receiver got (vmc_receiver.mjs) as the VMC spec defines them and
// checks them against the character BVH that `kiip solve --character` wrote for the same
// take: each humanoid bone's rotation relative to its humanoid parent (Hips: relative to the
// root) must match to TOLERANCE (max element of the rotation matrices), and the bundles must
// arrive at the take's rate within 1 %.
//   node compare_vmc.mjs BUNDLES.jsonl CHAR.bvh ROLES.txt RATE TOLERANCE MIN_BUNDLES
// ROLES.txt: `kiip info CHAR.bvh`'s mapping file (role: bone name lines).
import { readFileSync } from "node:fs";

const [bundlesPath, bvhPath, rolesPath, rateText, tolText, minText] = process.argv.slice(2);
const rate = Number(rateText);

// Kiip's roles -> Unity HumanBodyBones (written from Unity's HumanBodyBones list).
const unityName = {
  hips: "Hips", spine: "Spine", chest: "Chest", neck: "Neck", head: "Head",
  clavicle_l: "LeftShoulder", shoulder_l: "LeftUpperArm", elbow_l: "LeftLowerArm", wrist_l: "LeftHand",
  clavicle_r: "RightShoulder", shoulder_r: "RightUpperArm", elbow_r: "RightLowerArm", wrist_r: "RightHand",
  hip_l: "LeftUpperLeg", knee_l: "LeftLowerLeg", ankle_l: "LeftFoot", toe_l: "LeftToes",
  hip_r: "RightUpperLeg", knee_r: "RightLowerLeg", ankle_r: "RightFoot", toe_r: "RightToes",
};

// ---- the BVH, in double precision ----
const tokens = readFileSync(bvhPath, "utf8").split(/\s+/).filter((t) => t.length);
const joints = [];  // {name, parent, channels}
let at = 0;
const stack = [];
let motionAt = -1;
while (at < tokens.length) {
  const t = tokens[at++];
  if (t === "ROOT" || t === "JOINT") {
    joints.push({ name: tokens[at++], parent: stack.length ? stack[stack.length - 1] : -1, channels: [] });
  } else if (t === "End") {
    at++;  // "Site"
    stack.push(-2);
    at++;  // "{"
    continue;
  } else if (t === "{") {
    stack.push(joints.length - 1);
  } else if (t === "}") {
    stack.pop();
  } else if (t === "CHANNELS") {
    const n = Number(tokens[at++]);
    joints[joints.length - 1].channels = tokens.slice(at, at + n);
    at += n;
  } else if (t === "OFFSET") {
    at += 3;
  } else if (t === "MOTION") {
    motionAt = at;
    break;
  }
}
// End Sites pushed -2 and their "}" popped it; fix parents that saw -2 (none: End Sites have no joints).
at = motionAt;
if (tokens[at++] !== "Frames:") throw new Error("BVH: no Frames:");
const frameCount = Number(tokens[at++]);
at += 2;  // "Frame" "Time:"
at += 1;  // the frame time
const channelCount = joints.reduce((n, j) => n + j.channels.length, 0);

const mul = (a, b) => {
  const r = new Array(9).fill(0);
  for (let i = 0; i < 3; ++i) for (let j = 0; j < 3; ++j) for (let k = 0; k < 3; ++k) r[3 * i + j] += a[3 * i + k] * b[3 * k + j];
  return r;
};
const transpose = (a) => [a[0], a[3], a[6], a[1], a[4], a[7], a[2], a[5], a[8]];
const axis = (name, deg) => {
  const r = (deg * Math.PI) / 180, c = Math.cos(r), s = Math.sin(r);
  if (name[0] === "X") return [1, 0, 0, 0, c, -s, 0, s, c];
  if (name[0] === "Y") return [c, 0, s, 0, 1, 0, -s, 0, c];
  return [c, -s, 0, s, c, 0, 0, 0, 1];
};
const worldOfFrame = (k) => {
  let i = at + k * channelCount;
  const world = [];
  for (let j = 0; j < joints.length; ++j) {
    let local = [1, 0, 0, 0, 1, 0, 0, 0, 1];
    for (const ch of joints[j].channels) {
      const v = Number(tokens[i++]);
      if (ch.endsWith("rotation")) local = mul(local, axis(ch, v));
    }
    world.push(joints[j].parent >= 0 ? mul(world[joints[j].parent], local) : local);
  }
  return world;
};

// ---- the humanoid bones: first joint per role, nearest humanoid ancestor ----
const jointIndex = new Map(joints.map((j, i) => [j.name, i]));
const humanOfJoint = new Map();
const used = new Set();
const rolesText = readFileSync(rolesPath, "utf8").split("\n");
const roleOfJoint = new Map();
for (const line of rolesText) {
  const m = line.match(/^([a-z_]+): (.+)$/);
  if (!m || !(m[1] in unityName)) continue;
  const j = jointIndex.get(m[2].trim());
  if (j === undefined) continue;
  if (!roleOfJoint.has(j)) roleOfJoint.set(j, m[1]);
}
for (let j = 0; j < joints.length; ++j) {
  const role = roleOfJoint.get(j);
  if (!role || used.has(role)) continue;
  used.add(role);
  humanOfJoint.set(j, unityName[role]);
}
const bones = [];
for (const [j, name] of humanOfJoint) {
  let p = joints[j].parent;
  while (p >= 0 && !humanOfJoint.has(p)) p = joints[p].parent;
  bones.push({ name, joint: j, parent: p });
}

// ---- the VMC side: Unity (left-handed, x mirrored) back to Kiip's right-handed frame ----
const fromUnity = (q) => {
  const [x, y, z, w] = [q[0], -q[1], -q[2], q[3]];
  return [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w),
          2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w),
          2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)];
};

const records = readFileSync(bundlesPath, "utf8").trim().split("\n").map((l) => JSON.parse(l));
let worst = 0, compared = 0, withBones = 0;
for (const r of records) {
  if (!r.ok || r.ok.length !== 4) throw new Error("/VMC/Ext/OK must carry loaded, calibration state, mode, tracking");
  if (Object.keys(r.bones).length === 0) continue;
  ++withBones;
  const k = Math.round(r.t * rate);
  if (k < 0 || k >= frameCount) throw new Error(`bundle time ${r.t} is outside the BVH`);
  const world = worldOfFrame(k);
  for (const b of bones) {
    const got = r.bones[b.name];
    if (!got) throw new Error(`bundle at ${r.t}: no ${b.name}`);
    const expected = b.parent >= 0 ? mul(transpose(world[b.parent]), world[b.joint]) : world[b.joint];
    const decoded = fromUnity(got.slice(3, 7));
    for (let e = 0; e < 9; ++e) worst = Math.max(worst, Math.abs(decoded[e] - expected[e]));
    ++compared;
  }
}
const n = records.length;
const measured = n > 1 ? (n - 1) / ((records[n - 1].arrival - records[0].arrival) / 1000) : 0;
console.log(`${n} bundles (${withBones} with bones; ${bones.length} humanoid bones: ${bones.map((b) => b.name).join(" ")}); ` +
            `rate ${measured.toFixed(3)} Hz; ${compared} bone rotations, max element difference ${worst.toExponential(3)}`);
if (n < Number(minText)) { console.error(`only ${n} bundles, expected at least ${minText}`); process.exit(1); }
if (Math.abs(measured / rate - 1) > 0.01) { console.error(`bundle rate ${measured} Hz is not ${rate} Hz within 1 %`); process.exit(1); }
if (!(worst <= Number(tolText))) { console.error(`rotation difference ${worst} above ${tolText}`); process.exit(1); }
