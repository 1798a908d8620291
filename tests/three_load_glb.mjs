// Load GLB files with three.js's GLTFLoader (the viewer's loader) in node.
// Usage: node tests/three_load_glb.mjs file.glb [...]
// Prints one JSON line per file: world box (three.js Y-up), and per mesh its
// three.js name and the adsl path kept in userData (three strips "/" from names).
import { readFile } from "node:fs/promises";
import * as THREE from "three";
import { GLTFLoader } from "three/examples/jsm/loaders/GLTFLoader.js";

for (const file of process.argv.slice(2)) {
  const bytes = await readFile(file);
  const data = bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength);
  const gltf = await new GLTFLoader().parseAsync(data, "");
  gltf.scene.updateMatrixWorld(true);
  const box = new THREE.Box3().setFromObject(gltf.scene, true); // precise: per vertex
  const meshes = [];
  gltf.scene.traverse((o) => {
    if (o.isMesh) {
      const m = o.material;
      meshes.push({
        name: o.name,
        path: o.userData?.adsl?.path ?? null,
        transparent: m.transparent,
        opacity: m.opacity,
        color: m.color.toArray(),
      });
    }
  });
  console.log(JSON.stringify({ file, min: box.min.toArray(), max: box.max.toArray(), meshes }));
}
