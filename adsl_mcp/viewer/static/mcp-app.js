// Entry point of the MCP App (ui://adsl/viewer): the page runs in a host's
// iframe and talks JSON-RPC over postMessage (MCP Apps, SEP-1865). The tool
// result names the asset; the manifest comes inline (_meta["adsl/viewer"] or
// structuredContent.viewer) or is read through the host with resources/read.
// The App follows the asset: it re-reads adsl://assets/<id> (the asset's
// history) every few seconds, and at once when the host forwards
// notifications/resources/updated for it, and shows each new version.
import { Viewer, exposeApi } from './viewer.js';

const PROTOCOL_VERSION = '2026-01-26';
let nextId = 1;
const pending = new Map();
let current = null; // {asset_id, version} of the shown asset

function post(message) { window.parent.postMessage({ jsonrpc: '2.0', ...message }, '*'); }

function request(method, params) {
  const id = nextId++;
  post({ id, method, params });
  return new Promise((resolve, reject) => pending.set(id, { resolve, reject }));
}

function viewerUri(assetId, version) {
  return `adsl://assets/${encodeURIComponent(assetId)}/v/${version}/viewer.json`;
}

async function readManifest(assetId, version) {
  const result = await request('resources/read', { uri: viewerUri(assetId, version) });
  const item = (result && result.contents || [])[0];
  if (!item) throw new Error(`the host returned no content for ${viewerUri(assetId, version)}`);
  return JSON.parse(item.text !== undefined ? item.text : atob(item.blob));
}

function assetUri(assetId) {
  return `adsl://assets/${encodeURIComponent(assetId)}`;
}

// The newest version of the shown asset that ran (null: none did).
async function latestVersion() {
  if (!current) return null;
  const result = await request('resources/read', { uri: assetUri(current.asset_id) });
  const item = (result && result.contents || [])[0];
  if (!item) return null;
  const ok = (JSON.parse(item.text !== undefined ? item.text : atob(item.blob)).versions || []).filter((v) => v.status === 'ok');
  return ok.length ? ok[ok.length - 1].version : null;
}

const viewer = new Viewer(document.getElementById('app'), {
  loadVersion: (version) => {
    if (!current) throw new Error('no asset shown yet');
    return readManifest(current.asset_id, version).then((m) => { current.version = version; return m; });
  },
  latestVersion,
  follow: true,
  followEvery: 3000, // each check is a round trip through the host
});
exposeApi(viewer);
viewer.status.textContent = 'waiting for the tool result…';

function textOf(result) {
  return (result.content || []).filter((c) => c.type === 'text').map((c) => c.text).join('\n');
}

async function showResult(result) {
  if (!result) return;
  if (result.isError) {
    viewer.showError(textOf(result) || 'the tool reported an error');
    return;
  }
  const sc = result.structuredContent || {};
  const inline = (result._meta && result._meta['adsl/viewer']) || (sc.viewer && sc.viewer.format === 'adsl-viewer' ? sc.viewer : null);
  try {
    if (inline) {
      current = { asset_id: inline.asset_id, version: inline.asset_version };
      viewer.load(inline);
      return;
    }
    const assetId = sc.asset_id;
    const version = sc.version ?? sc.asset_version ?? sc.revision;
    if (!assetId || version === undefined || version === null) {
      viewer.showError('this result names no asset to show (no asset_id/version)');
      return;
    }
    viewer.status.textContent = `loading ${assetId} v${version}…`;
    current = { asset_id: assetId, version };
    viewer.load(await readManifest(assetId, version));
  } catch (err) {
    viewer.showError(`could not show the asset: ${err.message || err}`);
  }
}

// Take the host's theme variables (SEP-1865 "Theming"); viewer.css falls
// back to its own values for any the host leaves out.
function applyHostStyles(context) {
  const vars = context && context.styles && context.styles.variables;
  for (const [name, value] of Object.entries(vars || {})) {
    if (name.startsWith('--') && typeof value === 'string') document.documentElement.style.setProperty(name, value);
  }
  if (context && context.theme) document.documentElement.style.colorScheme = context.theme;
}

function fitContainer(context) {
  const dims = (context && context.containerDimensions) || {};
  const height = dims.height || Math.min(dims.maxHeight || 560, 560);
  document.documentElement.style.height = `${height}px`;
  document.body.style.height = `${height}px`;
  post({ method: 'ui/notifications/size-changed', params: { width: document.body.clientWidth, height } });
}

window.addEventListener('message', (event) => {
  const msg = event.data;
  if (!msg || msg.jsonrpc !== '2.0') return;
  if (msg.id !== undefined && !msg.method) {
    const waiter = pending.get(msg.id);
    if (!waiter) return;
    pending.delete(msg.id);
    if (msg.error) waiter.reject(new Error(msg.error.message || JSON.stringify(msg.error)));
    else waiter.resolve(msg.result);
    return;
  }
  switch (msg.method) {
    case 'ui/notifications/tool-result':
      showResult(msg.params);
      break;
    case 'ui/notifications/host-context-changed':
      applyHostStyles(msg.params);
      if (msg.params && msg.params.containerDimensions) fitContainer(msg.params);
      break;
    case 'ui/notifications/tool-cancelled':
      viewer.showError(`the tool call was cancelled${msg.params && msg.params.reason ? ': ' + msg.params.reason : ''}`);
      break;
    case 'notifications/resources/updated':
      if (current && msg.params && msg.params.uri === assetUri(current.asset_id)) viewer.checkLatest();
      break;
    case 'ui/resource-teardown':
    case 'ping':
      if (msg.id !== undefined) post({ id: msg.id, result: {} });
      break;
    default:
      if (msg.id !== undefined) post({ id: msg.id, error: { code: -32601, message: `method ${msg.method} not supported by the aDSL viewer` } });
  }
});

if (window.parent === window) {
  viewer.showError('This is the aDSL MCP App; it shows assets inside an MCP host. Use `adsl view ASSET` for a stand-alone page.');
} else {
  request('ui/initialize', {
    protocolVersion: PROTOCOL_VERSION,
    appInfo: { name: 'adsl-viewer', version: '1.0.0' },
    appCapabilities: { availableDisplayModes: ['inline', 'fullscreen'] },
  }).then((init) => {
    applyHostStyles(init && init.hostContext);
    fitContainer(init && init.hostContext);
    post({ method: 'ui/notifications/initialized', params: {} });
  }).catch((err) => viewer.showError(`the host refused to initialise the viewer: ${err.message || err}`));
}
