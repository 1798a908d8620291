// Entry point of the served page: fetch the manifest (or the GLB) over HTTP and show it.
import { Viewer, exposeApi } from './viewer.js';

const config = JSON.parse(document.getElementById('adsl-config').textContent);

function withVersion(path, version) {
  const url = new URL(path, window.location.href);
  if (version !== null && version !== undefined) url.searchParams.set('version', String(version));
  return url;
}

async function fetchOk(url) {
  const response = await fetch(url);
  if (!response.ok) throw new Error(`${response.status}: ${await response.text()}`);
  return response;
}

async function fetchManifest(version) {
  const manifest = await (await fetchOk(withVersion(config.manifest, version))).json();
  if (config.download) viewer.setDownload(withVersion(config.download, manifest.asset_version).href);
  return manifest;
}

// A GLB file given to `adsl view`: three.js reads it, and its aDSL extras
// (links, joints) become the same manifest the other sources serve.
async function fetchGlb() {
  const [{ GLTFLoader }, { manifestFromGltf }] = await Promise.all([
    import('three/addons/loaders/GLTFLoader.js'),
    import('./gltf-manifest.js'),
  ]);
  const data = await (await fetchOk(withVersion(config.glb, null))).arrayBuffer();
  const gltf = await new GLTFLoader().parseAsync(data, '');
  viewer.setDownload(withVersion(config.glb, null).href);
  return manifestFromGltf(gltf, { assetId: config.asset_id });
}

// The newest version that ran, from the cheap versions list (null: none did).
async function latestVersion() {
  const { versions } = await (await fetchOk(withVersion(config.versions, null))).json();
  const ok = versions.filter((v) => v.status === 'ok');
  return ok.length ? ok[ok.length - 1].version : null;
}

// A page opened without ?version= follows the asset: each new stored version appears.
const viewer = new Viewer(document.getElementById('app'), {
  loadVersion: fetchManifest,
  latestVersion: config.versions ? latestVersion : undefined,
  follow: config.version === null || config.version === undefined,
});
exposeApi(viewer);
(config.glb ? fetchGlb() : fetchManifest(config.version ?? null))
  .then((manifest) => viewer.load(manifest))
  .catch((err) => viewer.showError(`could not load the asset: ${err.message || err}`));
