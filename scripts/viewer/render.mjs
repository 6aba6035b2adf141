// Render weldmap GLB files to PNG as a viewer shows them: three.js (GLTFLoader, the file's own
// vertex colours, grid lines, weld points and connector lines) in Debian's headless Chromium,
// served on 127.0.0.1 and driven by playwright-core.
//
// Setup:  apt install chromium && (cd scripts/viewer && npm ci)
// Usage:  node scripts/viewer/render.mjs OUT.png FILE.glb [FILE.glb ...]
//           [--view x,y,z] [--up x,y,z] [--centre x,y,z --width W] [--size WxH] [--title T,...]
//           [--opacity A]  (shells see-through, to show connectors between stacked sheets)
// Several GLBs are drawn side by side in one picture, each framed alike (--centre/--width in
// the file's metres, else the whole model).

import http from "node:http";
import fs from "node:fs";
import path from "node:path";
import { chromium } from "playwright-core";

const here = path.dirname(new URL(import.meta.url).pathname);
const args = process.argv.slice(2);
const opt = (name, dflt) => {
  const k = args.indexOf(`--${name}`);
  if (k < 0) return dflt;
  const v = args[k + 1];
  args.splice(k, 2);
  return v;
};
const vec = (s) => (s ? s.split(",").map(Number) : null);
const view = vec(opt("view", "1,1,1"));
const up = vec(opt("up", "0,0,1"));
const centre = vec(opt("centre", null));
const width = Number(opt("width", "0"));
const [w, h] = opt("size", "900x600").split("x").map(Number);
const titles = (opt("title", "") || "").split(",").filter((t) => t);
const opacity = Number(opt("opacity", "1"));
const [out, ...files] = args;
if (!out || files.length === 0) {
  console.error("usage: node render.mjs OUT.png FILE.glb [FILE.glb ...] [--view x,y,z] [--centre x,y,z --width W]");
  process.exit(2);
}

const page = `<!doctype html><html><head><meta charset="utf-8">
<style>body{margin:0;background:#fff;font-family:sans-serif}
.p{display:inline-block;position:relative}.t{position:absolute;top:6px;left:10px;font-size:16px}</style>
<script type="importmap">{"imports":{"three":"/three/build/three.module.js","three/addons/":"/three/examples/jsm/"}}</script>
</head><body><script type="module">
import * as THREE from "three";
import { GLTFLoader } from "three/addons/loaders/GLTFLoader.js";
const cfg = ${JSON.stringify({ files: files.map((_, k) => `/glb/${k}`), view, up, centre, width, w, h, titles, opacity })};
const loader = new GLTFLoader();
const gltfs = await Promise.all(cfg.files.map((f) => loader.loadAsync(f)));
// one frame for every panel: the first model's box, or the given centre and width
const box = new THREE.Box3().setFromObject(gltfs[0].scene);
const c = cfg.centre ? new THREE.Vector3(...cfg.centre) : box.getCenter(new THREE.Vector3());
const size = box.getSize(new THREE.Vector3());
const span = cfg.width > 0 ? cfg.width : size.length();
const dir = new THREE.Vector3(...cfg.view).normalize();
gltfs.forEach((g, k) => {
  const div = document.createElement("div");
  div.className = "p";
  const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
  renderer.setSize(cfg.w, cfg.h);
  renderer.setClearColor(0xffffff);
  div.appendChild(renderer.domElement);
  if (cfg.titles[k]) {
    const t = document.createElement("div");
    t.className = "t";
    t.textContent = cfg.titles[k];
    div.appendChild(t);
  }
  document.body.appendChild(div);
  const scene = new THREE.Scene();
  scene.add(new THREE.AmbientLight(0xffffff, 1.6));
  const sun = new THREE.DirectionalLight(0xffffff, 1.4);
  sun.position.copy(dir).multiplyScalar(10);
  scene.add(sun);
  g.scene.traverse((o) => {
    if (o.isPoints) o.material = new THREE.PointsMaterial({ color: 0xff2a6d, size: 9, sizeAttenuation: false });
    if (o.isLineSegments && o.parent && o.parent.name === "connectors") o.material = new THREE.LineBasicMaterial({ color: 0xff2a6d });
    if (o.isMesh) {
      o.material.side = THREE.DoubleSide;
      o.material.polygonOffset = true;
      o.material.polygonOffsetFactor = 1;
      o.material.polygonOffsetUnits = 1;
      if (cfg.opacity < 1) { o.material.transparent = true; o.material.opacity = cfg.opacity; o.material.depthWrite = false; }
    }
    if ((o.isLineSegments || o.isPoints) && cfg.opacity < 1) o.material.depthTest = false;
  });
  scene.add(g.scene);
  const aspect = cfg.w / cfg.h;
  const half = span / 2;
  const cam = new THREE.OrthographicCamera(-half * aspect, half * aspect, half, -half, -100 * span, 100 * span);
  cam.up.set(...cfg.up);
  cam.position.copy(c).addScaledVector(dir, span);
  cam.lookAt(c);
  renderer.render(scene, cam);
});
window.done = true;
</script></body></html>`;

const server = http.createServer((req, res) => {
  const url = decodeURIComponent(req.url);
  let file = null;
  let type = "application/octet-stream";
  if (url === "/") {
    res.writeHead(200, { "content-type": "text/html" });
    return res.end(page);
  } else if (url.startsWith("/glb/")) {
    file = path.resolve(files[Number(url.slice(5))]);
    type = "model/gltf-binary";
  } else if (url.startsWith("/three/")) {
    file = path.join(here, "node_modules", url.slice(1));
    if (!file.startsWith(path.join(here, "node_modules"))) file = null;
    type = "text/javascript";
  }
  if (!file || !fs.existsSync(file)) {
    res.writeHead(404);
    return res.end();
  }
  res.writeHead(200, { "content-type": type });
  fs.createReadStream(file).pipe(res);
});
await new Promise((r) => server.listen(0, "127.0.0.1", r));
const port = server.address().port;
const browser = await chromium.launch({
  executablePath: process.env.CHROMIUM || "/usr/bin/chromium",
  args: ["--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--disable-background-networking",
    "--disable-component-update", "--disable-sync", "--no-first-run", "--disable-quic"],
});
try {
  const p = await browser.newPage({ viewport: { width: w * files.length, height: h } });
  const errors = [];
  p.on("pageerror", (e) => errors.push(String(e)));
  await p.goto(`http://127.0.0.1:${port}/`);
  await p.waitForFunction(() => window.done === true, null, { timeout: 60000 }).catch(() => {});
  if (errors.length) throw new Error(errors.join("; "));
  await p.screenshot({ path: out });
  console.log(`wrote ${out}`);
} finally {
  await browser.close();
  server.close();
}
