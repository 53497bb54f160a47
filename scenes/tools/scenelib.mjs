// Shared by the development checks preview.mjs and lighttrace.mjs: reads a generated glTF
// (world-space meshes, as scenes/tools/gltfgen.py writes them), flattens the triangles with their
// materials and intersects rays with a small BVH. Not the renderer's loader.
import fs from "node:fs";
import path from "node:path";

export const sub = (a, b) => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
export const addv = (a, b) => [a[0] + b[0], a[1] + b[1], a[2] + b[2]];
export const mul = (a, s) => [a[0] * s, a[1] * s, a[2] * s];
export const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
export const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
export const norm = (a) => mul(a, 1 / Math.hypot(a[0], a[1], a[2]));
export function rotate(q, v) {
  const [x, y, z, w] = q;
  const u = [x, y, z];
  const t = mul(cross(u, v), 2);
  return addv(addv(v, mul(t, w)), cross(u, t));
}

export function loadScene(file) {
  const doc = JSON.parse(fs.readFileSync(file, "utf8"));
  const dir = path.dirname(file);
  const bin = fs.readFileSync(path.join(dir, doc.buffers[0].uri));

  function readAccessor(i) {
    const a = doc.accessors[i];
    const bv = doc.bufferViews[a.bufferView];
    const comps = { SCALAR: 1, VEC2: 2, VEC3: 3 }[a.type];
    const off = bv.byteOffset + (a.byteOffset || 0);
    const out = [];
    for (let k = 0; k < a.count * comps; k++) {
      if (a.componentType === 5126) out.push(bin.readFloatLE(off + 4 * k));
      else if (a.componentType === 5125) out.push(bin.readUInt32LE(off + 4 * k));
      else out.push(bin.readUInt16LE(off + 2 * k));
    }
    return out;
  }


  // Materials.
  const mats = doc.materials.map((m) => {
    const pbr = m.pbrMetallicRoughness || {};
    const ext = m.extensions || {};
    const strength = ext.KHR_materials_emissive_strength ? ext.KHR_materials_emissive_strength.emissiveStrength : 1;
    const e = (m.emissiveFactor || [0, 0, 0]).map((c) => c * strength);
    let kind = "diffuse";
    if (ext.KHR_materials_transmission) kind = "glass";
    else if ((pbr.metallicFactor ?? 1) === 1) kind = "mirror";
    return { name: m.name, kind, color: (pbr.baseColorFactor || [1, 1, 1]).slice(0, 3), emission: e,
             doubleSided: !!m.doubleSided };
  });

  // Triangles.
  const tris = [];
  for (const node of doc.nodes) {
    if (node.mesh === undefined) continue;
    for (const prim of doc.meshes[node.mesh].primitives) {
      const P = readAccessor(prim.attributes.POSITION);
      const I = readAccessor(prim.indices);
      for (let t = 0; t < I.length; t += 3) {
        const v = [0, 1, 2].map((k) => [P[3 * I[t + k]], P[3 * I[t + k] + 1], P[3 * I[t + k] + 2]]);
        const e1 = sub(v[1], v[0]), e2 = sub(v[2], v[0]);
        const n = cross(e1, e2);
        const area = 0.5 * Math.hypot(...n);
        tris.push({ v0: v[0], e1, e2, n: norm(n), area, mat: prim.material });
      }
    }
  }

  // BVH over triangle bounds.
  const nodes = [];
  function build(items) {
    const lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
    for (const t of items)
      for (const p of [t.v0, addv(t.v0, t.e1), addv(t.v0, t.e2)])
        for (let a = 0; a < 3; a++) { lo[a] = Math.min(lo[a], p[a]); hi[a] = Math.max(hi[a], p[a]); }
    const node = { lo, hi };
    nodes.push(node);
    if (items.length <= 4) { node.items = items; return node; }
    const ext = sub(hi, lo);
    const axis = ext[0] > ext[1] ? (ext[0] > ext[2] ? 0 : 2) : (ext[1] > ext[2] ? 1 : 2);
    const c = (t) => t.v0[axis] + (t.e1[axis] + t.e2[axis]) / 3;
    items.sort((a, b) => c(a) - c(b));
    const mid = items.length >> 1;
    node.left = build(items.slice(0, mid));
    node.right = build(items.slice(mid));
    return node;
  }
  const root = build(tris.slice());

  function hitBox(node, o, inv, tmax) {
    let t0 = 0, t1 = tmax;
    for (let a = 0; a < 3; a++) {
      let ta = (node.lo[a] - o[a]) * inv[a], tb = (node.hi[a] - o[a]) * inv[a];
      if (ta > tb) [ta, tb] = [tb, ta];
      t0 = Math.max(t0, ta); t1 = Math.min(t1, tb);
      if (t0 > t1 * (1 + 1e-9) + 1e-12) return false;
    }
    return true;
  }
  function intersect(o, d, tmax, skipGlass) {
    const inv = d.map((x) => 1 / x);
    let best = null, bestT = tmax;
    const stack = [root];
    while (stack.length) {
      const node = stack.pop();
      if (!hitBox(node, o, inv, bestT)) continue;
      if (node.items) {
        for (const t of node.items) {
          if (skipGlass && mats[t.mat].kind === "glass") continue;
          const p = cross(d, t.e2), det = dot(t.e1, p);
          if (Math.abs(det) < 1e-14) continue;
          const s = sub(o, t.v0), u = dot(s, p) / det;
          if (u < 0 || u > 1) continue;
          const q = cross(s, t.e1), v = dot(d, q) / det;
          if (v < 0 || u + v > 1) continue;
          const tt = dot(t.e2, q) / det;
          if (tt > 1e-5 && tt < bestT) { bestT = tt; best = t; }
        }
      } else { stack.push(node.left, node.right); }
    }
    return best ? { tri: best, t: bestT } : null;
  }

  return { doc, mats, tris, intersect };
}
