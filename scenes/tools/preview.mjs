// A crude preview of a generated scene (development check, not the renderer): direct light only
// from emissive triangles and punctual lights, ideal mirrors, glass treated as clear.
// Shows each diffuse back face tinted magenta, so a wrongly oriented wall is easy to spot.
// Usage: node scenes/tools/preview.mjs scene.gltf out.png [cameraIndex] [width] [height]
import fs from "node:fs";
import zlib from "node:zlib";
import { loadScene, sub, addv, mul, dot, norm, rotate } from "./scenelib.mjs";

const [file, outFile, camArg = "0", wArg = "160", hArg = ""] = process.argv.slice(2);
const { doc, mats, tris, intersect } = loadScene(file);
// Back faces seen from the camera (directly or via mirrors), by material; DEBUG_BACK=1 prints each hit point.
let backHits = 0;
const backNames = {};

// Emitters and punctual lights.
const emitters = tris.filter((t) => Math.max(...mats[t.mat].emission) > 0);
const emitterPower = emitters.map((t) => t.area * Math.max(...mats[t.mat].emission));
const totalEmit = emitterPower.reduce((a, b) => a + b, 0);
const cdf = []; { let acc = 0; for (const p of emitterPower) { acc += p / totalEmit; cdf.push(acc); } }
const punctual = [];
const lightDefs = (doc.extensions && doc.extensions.KHR_lights_punctual) ? doc.extensions.KHR_lights_punctual.lights : [];
for (const node of doc.nodes) {
  const l = node.extensions && node.extensions.KHR_lights_punctual;
  if (!l) continue;
  const def = lightDefs[l.light];
  const q = node.rotation || [0, 0, 0, 1];
  punctual.push({ def, pos: node.translation || [0, 0, 0], dir: rotate(q, [0, 0, -1]),
                  I: def.color.map((c) => c * def.intensity / 683) });
}
let seed = 12345;
const rnd = () => { seed = (seed * 1103515245 + 12345) & 0x7fffffff; return seed / 0x80000000; };

function direct(p, n, albedo) {
  const out = [0, 0, 0];
  const N = 12;
  if (emitters.length) {
    for (let s = 0; s < N; s++) {
      const r = rnd();
      let i = cdf.findIndex((c) => c >= r); if (i < 0) i = emitters.length - 1;
      const t = emitters[i];
      let a = rnd(), b = rnd(); if (a + b > 1) { a = 1 - a; b = 1 - b; }
      const x = addv(t.v0, addv(mul(t.e1, a), mul(t.e2, b)));
      const dv = sub(x, p); const d2 = dot(dv, dv); const d = Math.sqrt(d2); const w = mul(dv, 1 / d);
      const cx = dot(n, w); let cl = -dot(t.n, w);
      if (mats[t.mat].doubleSided) cl = Math.abs(cl);
      if (cx <= 0 || cl <= 0) continue;
      if (intersect(addv(p, mul(n, 1e-4)), w, d * (1 - 1e-4), true)) continue;
      const pdf = (emitterPower[i] / totalEmit) / t.area;
      const L = mats[t.mat].emission;
      for (let c = 0; c < 3; c++) out[c] += L[c] * cx * cl / d2 / pdf / N;
    }
  }
  for (const l of punctual) {
    let w, dist, I = l.I, E;
    if (l.def.type === "directional") { w = mul(l.dir, -1); dist = 1e4; }
    else { const dv = sub(l.pos, p); dist = Math.hypot(...dv); w = mul(dv, 1 / dist); }
    const cx = dot(n, w); if (cx <= 0) continue;
    if (l.def.type === "spot") {
      const cosA = dot(mul(w, -1), l.dir);
      if (cosA < Math.cos(l.def.spot.outerConeAngle)) continue;
    }
    if (intersect(addv(p, mul(n, 1e-4)), w, dist, true)) continue;
    const f = l.def.type === "directional" ? cx : cx / (dist * dist);
    for (let c = 0; c < 3; c++) out[c] += I[c] * f;
  }
  return out.map((e, c) => e * albedo[c] / Math.PI);
}

function radiance(o, d, depth) {
  const h = intersect(o, d, 1e9, false);
  if (!h) return [0, 0.3, 0.3];  // cyan: ray escaped the scene
  const t = h.tri, m = mats[t.mat];
  const p = addv(o, mul(d, h.t));
  const front = dot(t.n, d) < 0;
  if (m.kind === "mirror" && depth < 6) {
    const r = sub(d, mul(t.n, 2 * dot(d, t.n)));
    return radiance(p, r, depth + 1).map((x, c) => x * m.color[c]);
  }
  if (m.kind === "glass" && depth < 12) return radiance(addv(p, mul(d, 1e-4)), d, depth + 1).map((x) => 0.92 * x);
  const n = front ? t.n : mul(t.n, -1);
  let col = direct(p, n, m.color);
  if (front || m.doubleSided) col = col.map((x, c) => x + m.emission[c]);
  col = col.map((x, c) => x + 0.03 * m.color[c]);  // faint ambient so unlit geometry stays readable
  if (!front) {
    const key = m.name + (depth ? " (via specular)" : "");
    backHits++;
    backNames[key] = (backNames[key] || 0) + 1;
    if (process.env.DEBUG_BACK) console.log("back face", key, p.map((v) => v.toFixed(3)).join(","));
  }
  if (!front) col = [col[0] * 0.5 + 0.25, col[1] * 0.2, col[2] * 0.5 + 0.25];
  return col;
}

// Camera.
const camNodes = doc.nodes.filter((n) => n.camera !== undefined);
const camNode = camNodes[Number(camArg)];
const cam = doc.cameras[camNode.camera].perspective;
const W = Number(wArg), H = hArg ? Number(hArg) : Math.round(W / (cam.aspectRatio || 1.5));
const q = camNode.rotation || [0, 0, 0, 1];
const eye = camNode.translation || [0, 0, 0];
const fwd = rotate(q, [0, 0, -1]), up = rotate(q, [0, 1, 0]), right = rotate(q, [1, 0, 0]);
const th = Math.tan(cam.yfov / 2), tw = th * W / H;
const img = new Float64Array(W * H * 3);
let litPixels = 0;
for (let y = 0; y < H; y++)
  for (let x = 0; x < W; x++) {
    const sx = ((x + 0.5) / W * 2 - 1) * tw, sy = (1 - (y + 0.5) / H * 2) * th;
    const d = norm(addv(fwd, addv(mul(right, sx), mul(up, sy))));
    const c = radiance(eye, d, 0);
    for (let k = 0; k < 3; k++) img[3 * (y * W + x) + k] = c[k];
    if (Math.max(...c) > 0.05) litPixels++;
  }
const lum = [];
for (let i = 0; i < W * H; i++) lum.push(img[3 * i] + img[3 * i + 1] + img[3 * i + 2]);
lum.sort((a, b) => a - b);
const exposure = 0.8 * 3 / Math.max(lum[Math.floor(0.9 * lum.length)], 1e-6);
const srgb = (v) => { v = Math.min(Math.max(v, 0), 1); return Math.round(255 * (v <= 0.0031308 ? 12.92 * v : 1.055 * v ** (1 / 2.4) - 0.055)); };
const raw = Buffer.alloc(H * (1 + 3 * W));
for (let y = 0; y < H; y++) {
  raw[y * (1 + 3 * W)] = 0;
  for (let x = 0; x < W * 3; x++) raw[y * (1 + 3 * W) + 1 + x] = srgb(img[3 * y * W + x] * exposure);
}
function chunk(type, data) {
  const len = Buffer.alloc(4); len.writeUInt32BE(data.length);
  const body = Buffer.concat([Buffer.from(type), data]);
  const crc = Buffer.alloc(4); crc.writeUInt32BE(zlib.crc32 ? zlib.crc32(body) : crc32(body));
  return Buffer.concat([len, body, crc]);
}
function crc32(buf) {
  let c, crc = 0xffffffff;
  for (let n = 0; n < buf.length; n++) {
    c = (crc ^ buf[n]) & 0xff;
    for (let k = 0; k < 8; k++) c = c & 1 ? 0xedb88320 ^ (c >>> 1) : c >>> 1;
    crc = (crc >>> 8) ^ c;
  }
  return (crc ^ 0xffffffff) >>> 0;
}
const ihdr = Buffer.alloc(13); ihdr.writeUInt32BE(W, 0); ihdr.writeUInt32BE(H, 4); ihdr[8] = 8; ihdr[9] = 2;
fs.writeFileSync(outFile, Buffer.concat([Buffer.from([0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a]),
  chunk("IHDR", ihdr), chunk("IDAT", zlib.deflateSync(raw)), chunk("IEND", Buffer.alloc(0))]));
console.log(`${file} camera ${camArg} (${camNode.name}): ${tris.length} triangles, ${emitters.length} emissive, ` +
  `${punctual.length} punctual; ${(100 * litPixels / (W * H)).toFixed(1)}% of pixels lit; ${backHits} back-face hits; exposure ${exposure.toPrecision(3)}`);
if (backHits) console.log('  back faces:', JSON.stringify(backNames));
