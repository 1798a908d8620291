// Turns a loaded glTF (three.js GLTFLoader result) into a viewer manifest.
//
// aDSL's own GLBs (adsl/export/glb.py) carry extras.adsl: the root names the
// link nodes, each link node its joint (type, parent, axis in the joint
// frame, limit, initial). Frames are read off the loaded node graph, in the
// aDSL Z-up frame (the root's Y-up rotation taken out), and the joint origin
// follows from F_child = F_parent @ origin @ motion(initial). Any other glTF
// is shown as rigid parts on one link, turned from Y-up to Z-up.
import * as THREE from 'three';
import { IDENTITY, invertRigid, motion, multiply } from './kinematics.js';

function rowMajor(m4) {
  const e = m4.elements; // column-major
  return [e[0], e[4], e[8], e[12], e[1], e[5], e[9], e[13], e[2], e[6], e[10], e[14], 0, 0, 0, 1];
}

function transformed(positions, m) {
  const out = new Float32Array(positions.length);
  for (let v = 0; v < positions.length; v += 3) {
    const x = positions[v], y = positions[v + 1], z = positions[v + 2];
    out[v] = m[0] * x + m[1] * y + m[2] * z + m[3];
    out[v + 1] = m[4] * x + m[5] * y + m[6] * z + m[7];
    out[v + 2] = m[8] * x + m[9] * y + m[10] * z + m[11];
  }
  return out;
}

function boxOf(positions, frame) {
  const w = transformed(positions, frame);
  const lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
  for (let v = 0; v < w.length; v += 3) {
    for (let i = 0; i < 3; i++) { lo[i] = Math.min(lo[i], w[v + i]); hi[i] = Math.max(hi[i], w[v + i]); }
  }
  return [lo, hi];
}

function indicesOf(geometry) {
  if (geometry.index) return Uint32Array.from(geometry.index.array);
  return Uint32Array.from({ length: geometry.attributes.position.count }, (_, i) => i);
}

export function manifestFromGltf(gltf, { assetId = null } = {}) {
  const root = gltf.scene.children.length === 1 ? gltf.scene.children[0] : gltf.scene;
  gltf.scene.updateMatrixWorld(true);
  const info = root.userData && root.userData.adsl;
  // aDSL frame of any node: undo the root's Y-up turn (or turn a plain glTF to Z-up)
  const toAdsl = info
    ? rowMajor(new THREE.Matrix4().copy(root.matrixWorld).invert())
    : rowMajor(new THREE.Matrix4().makeRotationX(Math.PI / 2));
  const frameOf = (object) => multiply(toAdsl, rowMajor(object.matrixWorld));

  const linkNodes = new Map([['base', root]]);
  const joints = [];
  root.traverse((o) => {
    const x = o.userData && o.userData.adsl;
    if (o !== root && x && x.link && x.joint) linkNodes.set(x.link, o);
  });
  const linkFrames = new Map([...linkNodes].map(([name, node]) => [name, name === 'base' ? IDENTITY : frameOf(node)]));
  for (const [name, node] of linkNodes) {
    if (name === 'base') continue;
    const x = node.userData.adsl;
    const joint = { name: x.joint, type: x.type, parent: x.parent, child: name, path: name, axis_local: x.axis, limit: x.limit, initial: x.initial };
    const parentFrame = linkFrames.get(x.parent) || IDENTITY;
    joint.origin = multiply(multiply(invertRigid(parentFrame), linkFrames.get(name)), invertRigid(motion(joint, x.initial)));
    joint.range = x.type === 'fixed' ? null : x.limit || (x.type === 'prismatic' ? null : [-Math.PI, Math.PI]);
    joints.push(joint);
  }

  // Every glTF mesh under one tagged node is one part: a textured aDSL part is
  // exported as several primitives (the uncovered rest and one per picture), which
  // three.js loads as sibling meshes; they become the part's groups again.
  const byPath = new Map();
  root.traverse((o) => {
    if (!o.isMesh) return;
    let tagged = o;
    while (tagged && !(tagged.userData.adsl && tagged.userData.adsl.path) && tagged !== root) tagged = tagged.parent;
    const x = (tagged && tagged.userData.adsl) || {};
    let path = x.path || o.name || `mesh_${byPath.size}`;
    if (!x.path && byPath.has(path)) path = `${path}#${byPath.size}`;
    if (!byPath.has(path)) byPath.set(path, { x, meshes: [] });
    byPath.get(path).meshes.push(o);
  });
  const parts = [];
  for (const [path, { x, meshes }] of byPath) {
    const link = linkNodes.has(x.link) ? x.link : 'base';
    const m0 = Array.isArray(meshes[0].material) ? meshes[0].material[0] : meshes[0].material;
    const plain = meshes.find((o) => !o.material.map) || meshes[0];
    const base = Array.isArray(plain.material) ? plain.material[0] : plain.material;
    const look = { metalness: base.metalness ?? 0, roughness: base.roughness ?? 0.6, transmission: base.transmission ?? 0,
      emissive: base.emissive ? [base.emissive.r, base.emissive.g, base.emissive.b] : [0, 0, 0] };
    const part = {
      path, link, kind: x.kind || 'mesh', label: x.label || '',
      color: base && base.color && !base.map ? [base.color.r, base.color.g, base.color.b] : [0.8, 0.8, 0.8],
      alpha: m0 && m0.transparent ? m0.opacity : 1,
      material: look,
    };
    const local = (o) => multiply(invertRigid(linkFrames.get(link)), frameOf(o));
    if (meshes.length === 1 && !meshes[0].material.map) {
      part.positions = transformed(meshes[0].geometry.attributes.position.array, local(meshes[0]));
      part.indices = indicesOf(meshes[0].geometry);
    } else {
      const pos = [], nor = [], uv = [], groups = [];
      let corners = 0;
      for (const o of meshes) {
        const g = o.geometry, idx = indicesOf(g), m = local(o);
        const p = transformed(g.attributes.position.array, m);
        const rot = [...m.slice(0, 3), 0, ...m.slice(4, 7), 0, ...m.slice(8, 11), 0, 0, 0, 0, 1];
        const n = g.attributes.normal ? transformed(g.attributes.normal.array, rot) : new Float32Array(p.length);
        const t = g.attributes.uv ? g.attributes.uv.array : new Float32Array((p.length / 3) * 2);
        for (const i of idx) {
          pos.push(p[3 * i], p[3 * i + 1], p[3 * i + 2]);
          nor.push(n[3 * i], n[3 * i + 1], n[3 * i + 2]);
          uv.push(t[2 * i], t[2 * i + 1]);
        }
        const gm = o.material;
        groups.push({ start: corners, count: idx.length, map: gm.map || null,
          material: { metalness: gm.metalness ?? 0, roughness: gm.roughness ?? 0.6, transmission: gm.transmission ?? 0,
            emissive: gm.emissive ? [gm.emissive.r, gm.emissive.g, gm.emissive.b] : [0, 0, 0] } });
        corners += idx.length;
      }
      part.positions = Float32Array.from(pos);
      part.normals = Float32Array.from(nor);
      part.uv = Float32Array.from(uv);
      part.indices = Uint32Array.from({ length: corners }, (_, i) => i);
      part.groups = groups;
    }
    part.box = boxOf(part.positions, linkFrames.get(link));
    part.deviation = 0;
    part.triangles = part.indices.length / 3;
    parts.push(part);
  }
  const lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
  for (const p of parts) for (let i = 0; i < 3; i++) { lo[i] = Math.min(lo[i], p.box[0][i]); hi[i] = Math.max(hi[i], p.box[1][i]); }
  return {
    format: 'adsl-viewer', version: 1, asset_id: assetId, asset_version: null, versions: [],
    label: (info && info.label) || root.name || 'glTF', units: (info && info.units) || 'm',
    bounds: parts.length ? [lo, hi] : [[0, 0, 0], [0, 0, 0]],
    links: [...linkNodes.keys()].map((name) => ({ name, path: name === 'base' ? '' : name, parent_joint: name === 'base' ? null : linkNodes.get(name).userData.adsl.joint })),
    joints, parts, labels: {}, pictures: [],
    triangles: parts.reduce((s, p) => s + p.triangles, 0),
  };
}
