// SPDX-License-Identifier: MIT
// Opens kiip live's page in headless Chromium (playwright-core driving Debian's chromium):
// the page must connect, receive frames, hold the skeleton in its three.js scene graph, and
// its rendered canvas must show the actor's joints (orange pixels) and limbs; the
// screenshot is written to OUT.png.
//   node browser_check.mjs URL OUT.png CHROMIUM [with-character]
import { chromium } from "playwright-core";

const [url, out, executable, withCharacter] = process.argv.slice(2);
const browser = await chromium.launch({
  executablePath: executable,
  args: ["--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--ignore-gpu-blocklist"],
});
let failed = null;
try {
  const page = await browser.newPage({ viewport: { width: 1280, height: 720 } });
  page.on("console", (m) => { if (m.type() === "error") console.error(`page: ${m.text()}`); });
  page.on("pageerror", (e) => console.error(`page error: ${e.message}`));
  await page.goto(url);
  await page.waitForFunction(
    (character) => window.kiipView && window.kiipView.frames > 60 && window.kiipView.joints >= 16 &&
      (!character || window.kiipView.characterJoints > 10) && window.kiipView.status,
    withCharacter === "with-character", { timeout: 30000 });
  await page.waitForTimeout(700);
  const seen = await page.evaluate(() => {
    const v = window.kiipView;
    const meshes = {};
    v.scene.traverse((o) => { if (o.name) meshes[o.name] = o.isInstancedMesh ? o.count : o.geometry?.drawRange?.count; });
    // Count the actor's orange joint pixels and light limb pixels in the rendered canvas.
    let orange = 0, light = 0;
    const canvas = document.querySelector("#view canvas");
    if (canvas) {
      const c = document.createElement("canvas");
      c.width = canvas.width; c.height = canvas.height;
      const g = c.getContext("2d");
      g.drawImage(canvas, 0, 0);
      const d = g.getImageData(0, 0, c.width, c.height).data;
      for (let i = 0; i < d.length; i += 4) {
        const [r, gr, b] = [d[i], d[i + 1], d[i + 2]];
        if (r > 200 && gr > 100 && gr < 180 && b < 70) ++orange;  // the joints: (1, 0.55, 0.1)
        if (r > 190 && gr > 190 && b > 190) ++light;
      }
    }
    return { frames: v.frames, messages: v.messages, markers: v.markers, joints: v.joints,
             characterJoints: v.characterJoints, webgl: v.webgl, phase: v.status.phase, meshes, orange, light };
  });
  console.log(JSON.stringify(seen));
  await page.screenshot({ path: out });
  if (!seen.webgl) failed = "no WebGL in headless Chromium";
  else if (seen.meshes["actor joints"] < 16 || seen.meshes["actor limbs"] < 30) failed = "the scene graph lacks the skeleton";
  else if (seen.meshes["markers"] < 50) failed = "the scene graph lacks the markers";
  else if (seen.orange < 100) failed = `only ${seen.orange} orange joint pixels rendered`;
  else if (seen.light < 100) failed = `only ${seen.light} light limb pixels rendered`;
} catch (e) {
  failed = e.message;
}
await browser.close();
if (failed) { console.error(`FAILED: ${failed}`); process.exit(1); }
