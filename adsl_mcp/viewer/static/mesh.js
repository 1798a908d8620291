// Mesh helpers of the viewer: manifest array decoding, creased normals and
// the part-colour palette.
import * as THREE from 'three';

export function decode(base64, Type) {
  const bin = atob(base64);
  const bytes = new Uint8Array(bin.length);
  for (let i = 0; i < bin.length; i++) bytes[i] = bin.charCodeAt(i);
  return new Type(bytes.buffer);
}

// Distinct, stable colours per part (golden-angle hues), for part-colour mode.
export function partColour(index) {
  const c = new THREE.Color();
  c.setHSL(((index * 0.618033988749895) % 1 + 1) % 1, 0.65, 0.55, THREE.SRGBColorSpace);
  return c;
}

// Non-indexed geometry with normals averaged only across edges sharper than
// `crease` (flat faces stay flat, cylinders and spheres look smooth).
export function creasedGeometry(positions, indices, crease = Math.PI / 6) {
  const n = indices.length;
  const pos = new Float32Array(n * 3);
  for (let i = 0; i < n; i++) {
    const v = indices[i] * 3;
    pos[i * 3] = positions[v]; pos[i * 3 + 1] = positions[v + 1]; pos[i * 3 + 2] = positions[v + 2];
  }
  const faceNormals = new Float32Array(n); // one normal per triangle, stored at corner 0..2
  const a = new THREE.Vector3(), b = new THREE.Vector3(), c = new THREE.Vector3();
  const byVertex = new Map(); // original vertex index -> triangles touching it
  for (let t = 0; t < n / 3; t++) {
    a.fromArray(pos, t * 9); b.fromArray(pos, t * 9 + 3); c.fromArray(pos, t * 9 + 6);
    c.sub(b); a.sub(b); c.cross(a); // area-weighted normal
    faceNormals[t * 3] = c.x; faceNormals[t * 3 + 1] = c.y; faceNormals[t * 3 + 2] = c.z;
    for (let k = 0; k < 3; k++) {
      const v = indices[t * 3 + k];
      let list = byVertex.get(v);
      if (!list) byVertex.set(v, (list = []));
      list.push(t);
    }
  }
  const cosCrease = Math.cos(crease);
  const normals = new Float32Array(n * 3);
  const own = new THREE.Vector3(), other = new THREE.Vector3(), sum = new THREE.Vector3();
  for (let t = 0; t < n / 3; t++) {
    own.fromArray(faceNormals, t * 3).normalize();
    for (let k = 0; k < 3; k++) {
      sum.set(0, 0, 0);
      for (const s of byVertex.get(indices[t * 3 + k])) {
        other.fromArray(faceNormals, s * 3);
        const len = other.length();
        if (len > 0 && other.dot(own) / len >= cosCrease) sum.add(other);
      }
      if (sum.lengthSq() === 0) sum.copy(own);
      sum.normalize().toArray(normals, (t * 3 + k) * 3);
    }
  }
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.BufferAttribute(pos, 3));
  g.setAttribute('normal', new THREE.BufferAttribute(normals, 3));
  g.computeBoundingSphere();
  return g;
}

// Geometry of a part with pictures: its corners come with their own normals and
// UVs (worked out on the server, adsl.textures), one group per piece, so the
// mesh draws each piece with its own material.
export function pieceGeometry(p, positions, indices) {
  const normals = typeof p.normals === 'string' ? decode(p.normals, Float32Array) : p.normals;
  const uv = typeof p.uv === 'string' ? decode(p.uv, Float32Array) : p.uv;
  const n = indices.length;
  const pos = new Float32Array(n * 3), nor = new Float32Array(n * 3), tex = new Float32Array(n * 2);
  for (let i = 0; i < n; i++) {
    const v = indices[i];
    for (let k = 0; k < 3; k++) { pos[i * 3 + k] = positions[v * 3 + k]; nor[i * 3 + k] = normals[v * 3 + k]; }
    tex[i * 2] = uv[v * 2]; tex[i * 2 + 1] = uv[v * 2 + 1];
  }
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.BufferAttribute(pos, 3));
  g.setAttribute('normal', new THREE.BufferAttribute(nor, 3));
  g.setAttribute('uv', new THREE.BufferAttribute(tex, 2));
  (p.groups || [{ start: 0, count: n }]).forEach((group, k) => g.addGroup(group.start, group.count, k));
  g.computeBoundingSphere();
  return g;
}
