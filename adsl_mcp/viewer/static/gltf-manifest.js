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

  const parts = [];
  const seen = new Map();
  root.traverse((o) => {
    if (!o.isMesh) return;
    let tagged = o;
    while (tagged && !(tagged.userData.adsl && tagged.userData.adsl.path) && tagged !== root) tagged = tagged.parent;
    const x = (tagged && tagged.userData.adsl) || {};
    let path = x.path || o.name || `mesh_${parts.length}`;
    const n = seen.get(path) || 0;
    seen.set(path, n + 1);
    if (n) path = `${path}#${n}`;
    const link = linkNodes.has(x.link) ? x.link : 'base';
    const local = multiply(invertRigid(linkFrames.get(link)), frameOf(o));
    const positions = transformed(o.geometry.attributes.position.array, local);
    const m = Array.isArray(o.material) ? o.material[0] : o.material;
    parts.push({
      path, link, kind: x.kind || 'mesh', label: x.label || '',
      color: m && m.color ? [m.color.r, m.color.g, m.color.b] : [0.8, 0.8, 0.8],
      alpha: m && m.transparent ? m.opacity : 1,
      box: boxOf(positions, linkFrames.get(link)),
      deviation: 0,
      triangles: indicesOf(o.geometry).length / 3,
      positions,
      indices: indicesOf(o.geometry),
    });
  });
  const lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
  for (const p of parts) for (let i = 0; i < 3; i++) { lo[i] = Math.min(lo[i], p.box[0][i]); hi[i] = Math.max(hi[i], p.box[1][i]); }
  return {
    format: 'adsl-viewer', version: 1, asset_id: assetId, asset_version: null, versions: [],
    label: (info && info.label) || root.name || 'glTF', units: (info && info.units) || 'm',
    bounds: parts.length ? [lo, hi] : [[0, 0, 0], [0, 0, 0]],
    links: [...linkNodes.keys()].map((name) => ({ name, path: name === 'base' ? '' : name, parent_joint: name === 'base' ? null : linkNodes.get(name).userData.adsl.joint })),
    joints, parts, labels: {},
    triangles: parts.reduce((s, p) => s + p.triangles, 0),
  };
}
