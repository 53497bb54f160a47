// Development check (not the renderer): traces particles from every light of a generated scene
// through ideal mirrors and glass (Snell refraction, total internal reflection, no Fresnel
// split) to their first diffuse hit, and prints where the emitted power lands: per material,
// per side (front/back face) and per path kind (direct, via mirror, via glass).
// Usage: node scenes/tools/lighttrace.mjs scene.gltf [particles]
import { loadScene, sub, addv, mul, dot, cross, norm, rotate } from "./scenelib.mjs";

const [file, countArg = "200000"] = process.argv.slice(2);
const N = Number(countArg);
const { doc, mats, tris, intersect } = loadScene(file);

let seed = 987654321;
const rnd = () => { seed = (Math.imul(seed, 1664525) + 1013904223) >>> 0; return seed / 4294967296; };
function frame(n) {
  const a = Math.abs(n[0]) > 0.9 ? [0, 1, 0] : [1, 0, 0];
  const t = norm(cross(n, a));
  return [t, cross(n, t)];
}
function cosineDir(n) {
  const [t, b] = frame(n);
  const r = Math.sqrt(rnd()), phi = 2 * Math.PI * rnd();
  return norm(addv(addv(mul(t, r * Math.cos(phi)), mul(b, r * Math.sin(phi))), mul(n, Math.sqrt(Math.max(0, 1 - r * r)))));
}

// Light sources with their power (W, luminance-free: max channel).
const sources = [];
for (const t of tris) {
  const L = Math.max(...mats[t.mat].emission);
  if (L > 0) sources.push({ kind: "area", tri: t, power: Math.PI * L * t.area * (mats[t.mat].doubleSided ? 2 : 1) });
}
const lightDefs = (doc.extensions && doc.extensions.KHR_lights_punctual) ? doc.extensions.KHR_lights_punctual.lights : [];
let lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
for (const t of tris) for (const p of [t.v0, addv(t.v0, t.e1), addv(t.v0, t.e2)])
  for (let a = 0; a < 3; a++) { lo[a] = Math.min(lo[a], p[a]); hi[a] = Math.max(hi[a], p[a]); }
const centre = mul(addv(lo, hi), 0.5), radius = 0.5 * Math.hypot(...sub(hi, lo));
for (const node of doc.nodes) {
  const l = node.extensions && node.extensions.KHR_lights_punctual;
  if (!l) continue;
  const def = lightDefs[l.light];
  const dir = rotate(node.rotation || [0, 0, 0, 1], [0, 0, -1]);
  const I = Math.max(...def.color) * def.intensity / 683;
  if (def.type === "point") sources.push({ kind: "point", pos: node.translation, power: 4 * Math.PI * I });
  else if (def.type === "spot") {
    const c = Math.cos(def.spot.outerConeAngle);
    sources.push({ kind: "spot", pos: node.translation, dir, cosOuter: c, power: 2 * Math.PI * (1 - c) * I });
  } else sources.push({ kind: "sun", dir, power: I * Math.PI * radius * radius });
}
const total = sources.reduce((a, s) => a + s.power, 0);
const cdf = []; { let acc = 0; for (const s of sources) { acc += s.power / total; cdf.push(acc); } }

const tally = new Map();
const where = new Map();  // key -> [sum xyz, min xyz, max xyz]
const add = (key, w, p) => {
  tally.set(key, (tally.get(key) || 0) + w);
  if (!p) return;
  const e = where.get(key) || [[0, 0, 0], [Infinity, Infinity, Infinity], [-Infinity, -Infinity, -Infinity]];
  for (let a = 0; a < 3; a++) { e[0][a] += p[a]; e[1][a] = Math.min(e[1][a], p[a]); e[2][a] = Math.max(e[2][a], p[a]); }
  where.set(key, e);
};
for (let i = 0; i < N; i++) {
  const r = rnd();
  let k = cdf.findIndex((c) => c >= r); if (k < 0) k = sources.length - 1;
  const s = sources[k];
  let o, d;
  if (s.kind === "area") {
    let a = rnd(), b = rnd(); if (a + b > 1) { a = 1 - a; b = 1 - b; }
    const t = s.tri;
    const n = (mats[t.mat].doubleSided && rnd() < 0.5) ? mul(t.n, -1) : t.n;
    o = addv(addv(t.v0, addv(mul(t.e1, a), mul(t.e2, b))), mul(n, 1e-6));
    d = cosineDir(n);
  } else if (s.kind === "point") {
    const z = 2 * rnd() - 1, phi = 2 * Math.PI * rnd(), q = Math.sqrt(1 - z * z);
    o = s.pos; d = [q * Math.cos(phi), q * Math.sin(phi), z];
  } else if (s.kind === "spot") {
    const z = 1 - rnd() * (1 - s.cosOuter), phi = 2 * Math.PI * rnd(), q = Math.sqrt(1 - z * z);
    const [t, b] = frame(s.dir);
    o = s.pos; d = norm(addv(addv(mul(t, q * Math.cos(phi)), mul(b, q * Math.sin(phi))), mul(s.dir, z)));
  } else {
    const [t, b] = frame(s.dir);
    const rr = radius * Math.sqrt(rnd()), phi = 2 * Math.PI * rnd();
    o = addv(addv(centre, mul(s.dir, -2 * radius)), addv(mul(t, rr * Math.cos(phi)), mul(b, rr * Math.sin(phi))));
    d = s.dir;
  }
  let via = "direct";
  for (let bounce = 0; bounce < 64; bounce++) {
    const h = intersect(o, d, 1e9, false);
    if (!h) { add("(escaped)|" + via, 1); break; }
    const t = h.tri, m = mats[t.mat];
    const p = addv(o, mul(d, h.t));
    const front = dot(t.n, d) < 0;
    if (m.kind === "mirror") {
      d = sub(d, mul(t.n, 2 * dot(d, t.n))); o = addv(p, mul(d, 1e-6));
      if (!via.includes("mirror")) via = via === "direct" ? "via mirror" : via + "+mirror";
      continue;
    }
    if (m.kind === "glass") {
      const n = front ? t.n : mul(t.n, -1);
      const eta = front ? 1 / 1.5 : 1.5;
      const c = -dot(d, n), k2 = 1 - eta * eta * (1 - c * c);
      d = k2 < 0 ? addv(d, mul(n, 2 * c)) : norm(addv(mul(d, eta), mul(n, eta * c - Math.sqrt(k2))));
      o = addv(p, mul(d, 1e-6));
      if (!via.includes("glass")) via = via === "direct" ? "via glass" : via + "+glass";
      continue;
    }
    add(`${m.name} ${front ? "front" : "BACK"}|${via}`, 1, p);
    break;
  }
}
console.log(`${file}: ${sources.length} sources, ${total.toPrecision(4)} W emitted (max channel), ${N} particles`);
const rows = [...tally.entries()].sort((a, b) => b[1] - a[1]);
for (const [key, n] of rows) {
  const [place, via] = key.split("|");
  const e = where.get(key);
  const f = (v) => v.map((x) => x.toFixed(2)).join(",");
  const box = e ? `  mean (${f(mul(e[0], 1 / n))}) box (${f(e[1])})..(${f(e[2])})` : "";
  console.log(`  ${(100 * n / N).toFixed(2).padStart(6)}%  ${place.padEnd(34)} ${via.padEnd(12)}${box}`);
}
