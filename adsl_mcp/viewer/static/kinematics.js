// Link kinematics of an aDSL scene, mirroring adsl/scene.py exactly:
// child frame = parent frame @ origin @ motion(q), with motion a right-handed
// rotation (revolute, continuous) or a translation (prismatic) along
// axis_local. Matrices are row-major arrays of 16 numbers, like numpy's.

export const IDENTITY = Object.freeze([1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]);

export function multiply(a, b) {
  const out = new Array(16).fill(0);
  for (let i = 0; i < 4; i++) {
    for (let j = 0; j < 4; j++) {
      let s = 0;
      for (let k = 0; k < 4; k++) s += a[i * 4 + k] * b[k * 4 + j];
      out[i * 4 + j] = s;
    }
  }
  return out;
}

// Inverse of a rigid transform (rotation + translation).
export function invertRigid(m) {
  const out = [...IDENTITY];
  for (let i = 0; i < 3; i++) {
    for (let j = 0; j < 3; j++) out[i * 4 + j] = m[j * 4 + i];
  }
  for (let i = 0; i < 3; i++) {
    out[i * 4 + 3] = -(out[i * 4] * m[3] + out[i * 4 + 1] * m[7] + out[i * 4 + 2] * m[11]);
  }
  return out;
}

export function rotation(axis, angle) {
  const [x, y, z] = axis;
  const c = Math.cos(angle), s = Math.sin(angle), C = 1 - c;
  return [
    c + x * x * C, x * y * C - z * s, x * z * C + y * s,
    y * x * C + z * s, c + y * y * C, y * z * C - x * s,
    z * x * C - y * s, z * y * C + x * s, c + z * z * C,
  ];
}

export function motion(joint, q) {
  const m = [...IDENTITY];
  const a = joint.axis_local;
  const n = Math.hypot(a[0], a[1], a[2]);
  if (!(n > 0)) return m;
  const u = [a[0] / n, a[1] / n, a[2] / n];
  if (joint.type === 'revolute' || joint.type === 'continuous') {
    const r = rotation(u, q);
    for (let i = 0; i < 3; i++) for (let j = 0; j < 3; j++) m[i * 4 + j] = r[i * 3 + j];
  } else if (joint.type === 'prismatic') {
    m[3] = u[0] * q; m[7] = u[1] * q; m[11] = u[2] * q;
  }
  return m;
}

// World frame of every link at `values` (joint name -> q; missing joints
// take their initial value).
export function linkFrames(manifest, values) {
  const byChild = new Map(manifest.joints.map((j) => [j.child, j]));
  const frames = new Map();
  const visiting = new Set();
  const frame = (link) => {
    if (frames.has(link)) return frames.get(link);
    if (visiting.has(link)) throw new Error(`joint cycle through link ${link}`);
    visiting.add(link);
    const j = byChild.get(link);
    let f = IDENTITY;
    if (j) {
      const q = values && values[j.name] !== undefined ? values[j.name] : j.initial;
      f = multiply(multiply(frame(j.parent), j.origin), motion(j, q));
    }
    frames.set(link, f);
    return f;
  };
  for (const link of manifest.links) frame(link.name);
  return frames;
}

export function isPureTranslation(m, tol = 1e-12) {
  for (let i = 0; i < 3; i++) {
    for (let j = 0; j < 3; j++) {
      if (Math.abs(m[i * 4 + j] - (i === j ? 1 : 0)) > tol) return false;
    }
  }
  return true;
}
