// Entry point of the served page: fetch the manifest over HTTP and show it.
import { Viewer, exposeApi } from './viewer.js';

const config = JSON.parse(document.getElementById('adsl-config').textContent);

async function fetchManifest(version) {
  const url = new URL(config.manifest, window.location.href);
  if (version !== null && version !== undefined) url.searchParams.set('version', String(version));
  const response = await fetch(url);
  if (!response.ok) throw new Error(`${response.status}: ${await response.text()}`);
  return response.json();
}

const viewer = new Viewer(document.getElementById('app'), { loadVersion: fetchManifest });
exposeApi(viewer);
fetchManifest(config.version ?? null)
  .then((manifest) => viewer.load(manifest))
  .catch((err) => viewer.showError(`could not load the asset: ${err.message || err}`));
