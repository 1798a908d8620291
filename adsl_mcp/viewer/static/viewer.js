// The aDSL asset viewer: draws a viewer manifest (see adsl_mcp/viewer/manifest.py)
// in three.js, Z-up like aDSL, with a part tree, one slider per joint, picking,
// a shaded / part-colour toggle, a version picker and "follow latest", which
// shows each new version of the asset as it is stored.
//
// State for tests and scripts lives on window.adslViewer (see exposeApi()).

import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { RoomEnvironment } from 'three/addons/environments/RoomEnvironment.js';
import { linkFrames, invertRigid, multiply, isPureTranslation } from './kinematics.js';
import { creasedGeometry, decode, partColour, pieceGeometry } from './mesh.js';

const BACKGROUND = 0xf3f4f6;
const HOVER_EMISSIVE = new THREE.Color(0x2f6fff);
const SELECT_EMISSIVE = new THREE.Color(0xff7a00);

function matrix4(rowMajor) {
  return new THREE.Matrix4().set(...rowMajor);
}

function fmt(x) {
  return (Math.abs(x) < 5e-5 ? 0 : x).toFixed(4);
}

function el(tag, attrs = {}, ...children) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) {
    if (k === 'class') e.className = v;
    else if (k === 'text') e.textContent = v;
    else e.setAttribute(k, v);
  }
  for (const ch of children) e.append(ch);
  return e;
}

export class Viewer {
  // loadVersion(n) -> manifest of version n; latestVersion() -> the newest version
  // that ran (a number, or null when none did). With both, `follow` starts the
  // viewer following the latest version, checked every `followEvery` ms.
  constructor(root, { loadVersion, latestVersion, follow = false, followEvery = 1500 } = {}) {
    this.root = root;
    this.loadVersionHook = loadVersion;
    this.latestHook = loadVersion && latestVersion;
    this.followEvery = followEvery;
    this.following = false;
    this.manifest = null;
    this.values = {};
    this.mode = 'shaded';
    this.selected = null;
    this.hovered = null;
    this.ready = false;
    this.meshes = new Map(); // part path -> THREE.Mesh
    this.frames = new Map();
    this.restFrames = new Map();
    this._needsRender = true;
    this._buildDom();
    this._buildThree();
    if (this.latestHook) this.setFollow(follow);
  }

  // -- DOM ------------------------------------------------------------------
  _buildDom() {
    const r = this.root;
    r.classList.add('adsl-viewer');
    this.viewport = el('div', { class: 'viewport' });
    this.side = el('aside', { class: 'side' });
    this.title = el('h1', { class: 'title', text: 'aDSL viewer' });
    this.stats = el('div', { class: 'stats' });
    this.versionBox = el('label', { class: 'versions hidden' }, 'version ');
    this.versionSelect = el('select', { id: 'version-select' });
    this.versionBox.append(this.versionSelect);
    this.versionSelect.addEventListener('change', () => {
      this.setFollow(false); // a version picked by hand stays until "follow latest" is ticked again
      this.loadVersion(Number(this.versionSelect.value));
    });
    this.followToggle = el('input', { type: 'checkbox', id: 'follow-latest' });
    this.followToggle.addEventListener('change', () => this.setFollow(this.followToggle.checked));
    this.followBox = el('label', { class: 'follow hidden', title: 'show each new version as soon as it is stored' },
      this.followToggle, ' follow latest');
    this.modeButton = el('button', { id: 'mode-toggle', type: 'button', text: 'part colours' });
    this.modeButton.addEventListener('click', () => this.setMode(this.mode === 'shaded' ? 'parts' : 'shaded'));
    this.resetButton = el('button', { id: 'reset-joints', type: 'button', text: 'reset pose' });
    this.resetButton.addEventListener('click', () => this.resetJoints());
    this.jointsBox = el('section', { class: 'joints' });
    this.treeBox = el('section', { class: 'tree' });
    this.info = el('section', { class: 'info', id: 'selection-info' });
    this.status = el('div', { class: 'status', id: 'status', text: 'loading…' });
    const tools = el('div', { class: 'tools' }, this.modeButton, this.resetButton);
    this.tools = tools;
    this.side.append(this.title, this.stats, this.versionBox, this.followBox, tools, this.jointsBox, this.treeBox);
    this.viewport.append(this.info, this.status);
    r.append(this.side, this.viewport);
  }

  _buildThree() {
    const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
    renderer.setPixelRatio(Math.min(window.devicePixelRatio || 1, 2));
    renderer.setClearColor(BACKGROUND, 1);
    this.renderer = renderer;
    this.canvas = renderer.domElement;
    this.canvas.id = 'viewer-canvas';
    this.viewport.prepend(this.canvas);

    this.scene = new THREE.Scene();
    // A studio room for reflections: metals mirror it and glass refracts it, as the
    // GLB's metallic / roughness / transmission values mean (image-based light).
    const pmrem = new THREE.PMREMGenerator(renderer);
    this.scene.environment = pmrem.fromScene(new RoomEnvironment(), 0, 0.1, 100, { size: 64 }).texture;
    this.scene.environmentIntensity = 0.5;
    pmrem.dispose();
    this._pending = 0; // pictures still loading: the page is ready once they are drawn
    this.camera = new THREE.PerspectiveCamera(35, 1, 0.01, 1000);
    this.camera.up.set(0, 0, 1); // aDSL is Z-up; set before the controls read it
    this.camera.position.set(2, -3, 2);
    this.scene.add(this.camera);
    const hemi = new THREE.HemisphereLight(0xffffff, 0x8a8f99, 1.6);
    hemi.position.set(0, 0, 1);
    this.scene.add(hemi);
    const key = new THREE.DirectionalLight(0xffffff, 1.6);
    key.position.set(0.4, 0.2, 1); // follows the camera, slightly above-right of it
    this.camera.add(key);
    this.camera.add(key.target);
    key.target.position.set(0, 0, -1);

    this.assetGroup = new THREE.Group();
    this.scene.add(this.assetGroup);
    this.helpers = new THREE.Group();
    this.scene.add(this.helpers);

    this._buildGizmo();
    this.controls = new OrbitControls(this.camera, this.canvas);
    this.controls.addEventListener('change', () => this.requestRender());

    this.raycaster = new THREE.Raycaster();
    this._pointer = null;
    let down = null;
    this.canvas.addEventListener('pointermove', (e) => {
      this._pointer = e;
      this.requestRender();
    });
    this.canvas.addEventListener('pointerleave', () => { this._pointer = null; this.hover(null); });
    this.canvas.addEventListener('pointerdown', (e) => { down = [e.clientX, e.clientY]; });
    this.canvas.addEventListener('pointerup', (e) => {
      if (down && Math.hypot(e.clientX - down[0], e.clientY - down[1]) < 4) this.select(this.pick(e));
      down = null;
    });
    new ResizeObserver(() => this._resize()).observe(this.viewport);
    this._resize();
    const loop = () => {
      if (this._pointer) {
        this.hover(this.pick(this._pointer));
        this._pointer = null;
      }
      if (this._needsRender) {
        this._needsRender = false;
        this._render();
        if (this.manifest && !this.ready && !this._pending) this._markReady();
      }
      requestAnimationFrame(loop);
    };
    requestAnimationFrame(loop);
  }

  // A small axes gizmo in the lower-left corner turns with the view, so the
  // Z-up orientation stays readable however the asset is orbited.
  _buildGizmo() {
    this.gizmoScene = new THREE.Scene();
    this.gizmoCamera = new THREE.OrthographicCamera(-1.5, 1.5, 1.5, -1.5, 0.1, 10);
    this.gizmoScene.add(new THREE.AxesHelper(1));
    for (const [text, dir, colour] of [['x', [1, 0, 0], '#d43c3c'], ['y', [0, 1, 0], '#2f9e44'], ['z', [0, 0, 1], '#2f6fff']]) {
      const canvas = document.createElement('canvas');
      canvas.width = canvas.height = 64;
      const g = canvas.getContext('2d');
      g.font = 'bold 44px sans-serif';
      g.textAlign = 'center';
      g.textBaseline = 'middle';
      g.fillStyle = colour;
      g.fillText(text, 32, 34);
      const sprite = new THREE.Sprite(new THREE.SpriteMaterial({ map: new THREE.CanvasTexture(canvas), depthTest: false }));
      sprite.position.set(...dir).multiplyScalar(1.3);
      sprite.scale.setScalar(0.6);
      this.gizmoScene.add(sprite);
    }
  }

  _render() {
    const r = this.renderer;
    const w = this.viewport.clientWidth, h = this.viewport.clientHeight;
    r.setViewport(0, 0, w, h);
    r.render(this.scene, this.camera);
    const size = Math.min(96, Math.floor(Math.min(w, h) / 3));
    const dir = new THREE.Vector3().subVectors(this.camera.position, this.controls.target).normalize();
    this.gizmoCamera.position.copy(dir).multiplyScalar(4);
    this.gizmoCamera.up.copy(this.camera.up);
    this.gizmoCamera.lookAt(0, 0, 0);
    r.autoClear = false;
    r.clearDepth();
    r.setViewport(6, 6, size, size);
    r.render(this.gizmoScene, this.gizmoCamera);
    r.autoClear = true;
    r.setViewport(0, 0, w, h);
  }

  _markReady() {
    this.ready = true;
    this.readyAt = performance.now(); // ms since navigation, for benchmarks
    this.status.textContent = '';
    this.root.dispatchEvent(new CustomEvent('adsl-ready'));
  }

  _resize() {
    const w = Math.max(1, this.viewport.clientWidth), h = Math.max(1, this.viewport.clientHeight);
    this.renderer.setSize(w, h, true);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
    this.requestRender();
  }

  requestRender() { this._needsRender = true; }

  // A link in the tool row (e.g. the asset as .glb); `href` null removes it.
  setDownload(href, label = 'download .glb') {
    this.tools.querySelector('a.download')?.remove();
    if (href) this.tools.append(el('a', { class: 'download', href, download: '', text: label }));
  }

  showError(message) {
    this.status.textContent = message;
    this.status.classList.add('error');
  }

  // -- loading --------------------------------------------------------------
  load(manifest, { keepView = false } = {}) {
    if (!manifest || manifest.format !== 'adsl-viewer') throw new Error('not an adsl-viewer manifest');
    const previous = this.values;
    this.manifest = manifest;
    this.ready = false;
    this.status.classList.remove('error');
    for (const m of this.meshes.values()) {
      m.geometry.dispose();
      for (const mat of materialsOf(m)) { mat.map?.dispose(); mat.dispose(); }
    }
    this.assetGroup.clear();
    this.meshes.clear();
    this.selected = null;
    this.hovered = null;
    this.values = {};
    for (const j of manifest.joints) {
      this.values[j.name] = keepView && previous[j.name] !== undefined ? previous[j.name] : j.initial;
    }
    this.restFrames = linkFrames(manifest, null);
    manifest.parts.forEach((p, i) => {
      // base64 from a served manifest, typed arrays from a loaded glTF
      const positions = typeof p.positions === 'string' ? decode(p.positions, Float32Array) : p.positions;
      const indices = typeof p.indices === 'string' ? decode(p.indices, Uint32Array) : p.indices;
      const geometry = p.normals ? pieceGeometry(p, positions, indices) : creasedGeometry(positions, indices);
      const mesh = new THREE.Mesh(geometry, this._materials(p, manifest));
      mesh.matrixAutoUpdate = false;
      mesh.userData = { path: p.path, part: p, index: i };
      mesh.name = p.path;
      this.meshes.set(p.path, mesh);
      this.assetGroup.add(mesh);
    });
    this._applyMode();
    this._pose();
    this._buildHelpers();
    if (!keepView) this.frameAll();
    this._buildHeader();
    this._buildJoints();
    this._buildTree();
    this._showInfo();
    this.requestRender();
  }

  // One MeshPhysicalMaterial per piece of the part (one for a part without
  // pictures), with the PBR values the GLB carries; a piece with a picture maps it.
  _materials(p, manifest) {
    const partLook = p.material || { metalness: 0.05, roughness: 0.65, transmission: 0, emissive: [0, 0, 0] };
    const make = (map, look = partLook) => {
      const m = new THREE.MeshPhysicalMaterial({
        metalness: look.metalness, roughness: look.roughness, transmission: look.transmission || 0,
        thickness: look.transmission ? 0.002 : 0,
      });
      m.userData.glow = new THREE.Color(...(look.emissive || [0, 0, 0]));
      m.userData.picture = map || null;
      return m;
    };
    if (!p.groups) return make(null);
    return p.groups.map((g) => make(g.map || (g.picture === null || g.picture === undefined ? null
      : this._texture(manifest.pictures[g.picture])), g.material || partLook));
  }

  _texture(picture) {
    this._pending++;
    const done = () => { this._pending = Math.max(0, this._pending - 1); this.requestRender(); };
    const texture = new THREE.TextureLoader().load(picture.src, done, undefined, done);
    texture.colorSpace = THREE.SRGBColorSpace;
    const wrap = (w) => (w === 10497 ? THREE.RepeatWrapping : THREE.ClampToEdgeWrapping);
    texture.wrapS = wrap(picture.wrap[0]);
    texture.wrapT = wrap(picture.wrap[1]);
    texture.anisotropy = 4;
    return texture;
  }

  // -- following the latest version -------------------------------------------
  setFollow(on) {
    this.following = Boolean(on && this.latestHook);
    this.followToggle.checked = this.following;
    this.followBox.classList.toggle('hidden', !this.latestHook);
    clearInterval(this._followTimer);
    this._followTimer = null;
    if (!this.following) return;
    this._followTimer = setInterval(() => { if (!document.hidden) this.checkLatest(); }, this.followEvery);
    this.checkLatest();
  }

  // Ask for the newest version and show it if it is not the one shown. A failed
  // check (the server went away) is retried on the next tick.
  async checkLatest() {
    if (!this.following || this._checking || !this.manifest) return;
    this._checking = true;
    try {
      const latest = await this.latestHook();
      if (this.following && latest && latest !== this.manifest.asset_version) await this.loadVersion(latest);
    } catch (err) {
      this.lastFollowError = String(err.message || err);
    } finally {
      this._checking = false;
    }
  }

  async loadVersion(version) {
    if (!this.loadVersionHook) return;
    this.status.textContent = `loading version ${version}…`;
    try {
      const manifest = await this.loadVersionHook(version);
      this.load(manifest, { keepView: true });
    } catch (err) {
      this.showError(String(err.message || err));
    }
  }

  _buildHeader() {
    const m = this.manifest;
    this.title.textContent = m.label || m.asset_id || 'asset';
    const where = m.asset_id ? `${m.asset_id}${m.asset_version ? ' v' + m.asset_version : ''} · ` : '';
    this.stats.textContent = `${where}${m.parts.length} parts · ${m.joints.length} joints · ${m.triangles} triangles · ${m.units}`;
    const versions = m.versions || [];
    this.versionBox.classList.toggle('hidden', versions.length < 2 || !this.loadVersionHook);
    this.versionSelect.replaceChildren(...versions.map((v) => {
      const o = el('option', { value: String(v.version), text: `v${v.version}${v.status && v.status !== 'ok' ? ' (' + v.status + ')' : ''}` });
      if (v.status && v.status !== 'ok') o.disabled = true;
      if (v.version === m.asset_version) o.selected = true;
      return o;
    }));
  }

  _buildHelpers() {
    this.helpers.clear();
    const b = this.manifest.bounds;
    const size = Math.max(b[1][0] - b[0][0], b[1][1] - b[0][1], b[1][2] - b[0][2], 1e-3);
    const step = Math.pow(10, Math.floor(Math.log10(size / 2)));
    const half = Math.ceil((Math.max(Math.abs(b[0][0]), Math.abs(b[1][0]), Math.abs(b[0][1]), Math.abs(b[1][1])) * 1.5 + step) / step) * step;
    const divisions = Math.round((2 * half) / step);
    const grid = new THREE.GridHelper(2 * half, divisions, 0x9aa1ad, 0xd5d9e0);
    grid.rotation.x = Math.PI / 2; // GridHelper lies in XZ; aDSL's ground is the XY plane
    grid.name = 'ground-grid';
    this.helpers.add(grid);
    const axes = new THREE.AxesHelper(Math.max(step, size * 0.35));
    axes.name = 'axes';
    this.helpers.add(axes);
    this.selectionBox = new THREE.Box3Helper(new THREE.Box3(), 0xff7a00);
    this.selectionBox.visible = false;
    this.helpers.add(this.selectionBox);
  }

  frameAll() {
    const b = this.manifest.bounds;
    const center = new THREE.Vector3((b[0][0] + b[1][0]) / 2, (b[0][1] + b[1][1]) / 2, (b[0][2] + b[1][2]) / 2);
    const radius = Math.max(0.5 * Math.hypot(b[1][0] - b[0][0], b[1][1] - b[0][1], b[1][2] - b[0][2]), 1e-3);
    const distance = (radius / Math.sin(THREE.MathUtils.degToRad(this.camera.fov) / 2)) * 1.05;
    const dir = new THREE.Vector3(0.55, -1, 0.6).normalize(); // front (-y), right, above
    this.camera.position.copy(center).addScaledVector(dir, distance);
    this.camera.near = distance / 100;
    this.camera.far = distance * 100;
    this.camera.updateProjectionMatrix();
    this.controls.target.copy(center);
    this.controls.update();
    this.requestRender();
  }

  // -- kinematics -----------------------------------------------------------
  _pose() {
    this.frames = linkFrames(this.manifest, this.values);
    for (const mesh of this.meshes.values()) {
      const f = this.frames.get(mesh.userData.part.link) || this.restFrames.get(mesh.userData.part.link);
      mesh.matrix.copy(matrix4(f));
      mesh.matrixWorldNeedsUpdate = true;
    }
    if (this.selected) this._updateSelectionBox();
    this.requestRender();
  }

  jointRange(j) {
    if (j.range) return j.range;
    const v = this.values[j.name] ?? 0;
    return [v - 1, v + 1]; // unlimited prismatic: a metre either way
  }

  setJoint(name, value) {
    const j = this.manifest.joints.find((x) => x.name === name);
    if (!j) throw new Error(`no joint ${JSON.stringify(name)}; joints are ${JSON.stringify(this.manifest.joints.map((x) => x.name))}`);
    if (j.type === 'fixed') throw new Error(`joint ${name} is fixed and cannot move`);
    let q = Number(value);
    if (!Number.isFinite(q)) throw new Error(`joint ${name}: value ${value} is not a number`);
    if (j.limit) q = Math.min(Math.max(q, j.limit[0]), j.limit[1]);
    this.values[name] = q;
    const slider = this.jointsBox.querySelector(`input[data-joint="${CSS.escape(name)}"]`);
    if (slider && Number(slider.value) !== q) slider.value = String(q);
    this._updateJointLabel(name);
    this._pose();
    return q;
  }

  resetJoints() {
    for (const j of this.manifest.joints) if (j.type !== 'fixed') this.setJoint(j.name, j.initial);
  }

  _updateJointLabel(name) {
    const out = this.jointsBox.querySelector(`output[data-joint="${CSS.escape(name)}"]`);
    if (!out) return;
    const j = this.manifest.joints.find((x) => x.name === name);
    const q = this.values[name];
    out.textContent = j.type === 'prismatic' ? `${fmt(q)} ${this.manifest.units}` : `${(q * 180 / Math.PI).toFixed(1)}°`;
  }

  _buildJoints() {
    const joints = this.manifest.joints;
    this.jointsBox.replaceChildren(el('h2', { text: joints.length ? 'Joints' : 'No joints' }));
    this.resetButton.classList.toggle('hidden', !joints.some((j) => j.type !== 'fixed'));
    for (const j of joints) {
      const row = el('div', { class: 'joint' });
      const head = el('div', { class: 'joint-head' }, el('span', { class: 'joint-name', text: j.name }), el('span', { class: 'joint-type', text: j.type }));
      row.append(head);
      if (j.type !== 'fixed') {
        const [lo, hi] = this.jointRange(j);
        const slider = el('input', { type: 'range', min: String(lo), max: String(hi), step: String((hi - lo) / 1000 || 0.001), value: String(this.values[j.name]), 'data-joint': j.name, 'aria-label': `joint ${j.name}` });
        slider.addEventListener('input', () => this.setJoint(j.name, Number(slider.value)));
        row.append(el('div', { class: 'joint-row' }, slider, el('output', { 'data-joint': j.name })));
      }
      this.jointsBox.append(row);
      this._updateJointLabel(j.name);
    }
  }

  // -- part tree, hover and selection ---------------------------------------
  _buildTree() {
    const root = { name: '', path: '', children: new Map(), part: null };
    for (const p of this.manifest.parts) {
      let node = root;
      const segments = p.path.split('/');
      segments.forEach((seg, i) => {
        const path = segments.slice(0, i + 1).join('/');
        if (!node.children.has(seg)) node.children.set(seg, { name: seg, path, children: new Map(), part: null });
        node = node.children.get(seg);
      });
      node.part = p;
    }
    const render = (node) => {
      const ul = el('ul');
      for (const child of node.children.values()) {
        const mesh = child.part ? this.meshes.get(child.part.path) : null;
        const swatch = el('span', { class: 'swatch' });
        if (mesh) swatch.style.background = '#' + this._displayColour(mesh).getHexString(THREE.SRGBColorSpace);
        const label = el('span', { class: 'node', 'data-path': child.path, title: child.path }, swatch, el('span', { text: child.name }));
        label.addEventListener('mouseenter', () => this.hover(child.path));
        label.addEventListener('mouseleave', () => this.hover(null));
        label.addEventListener('click', () => this.select(child.path));
        const li = el('li', {}, label);
        if (child.children.size) li.append(render(child));
        ul.append(li);
      }
      return ul;
    };
    this.treeBox.replaceChildren(el('h2', { text: 'Parts' }), render(root));
  }

  // Part paths at or below a tree node path.
  partsUnder(path) {
    if (path === null || path === undefined) return [];
    return this.manifest.parts.filter((p) => p.path === path || p.path.startsWith(path + '/')).map((p) => p.path);
  }

  pick(event) {
    const rect = this.canvas.getBoundingClientRect();
    const ndc = new THREE.Vector2(((event.clientX - rect.left) / rect.width) * 2 - 1, -((event.clientY - rect.top) / rect.height) * 2 + 1);
    this.raycaster.setFromCamera(ndc, this.camera);
    this.assetGroup.updateMatrixWorld(true);
    const hits = this.raycaster.intersectObjects([...this.meshes.values()], false);
    return hits.length ? hits[0].object.userData.path : null;
  }

  hover(path) {
    if (path === this.hovered) return;
    this.hovered = path;
    this._applyHighlight();
    for (const n of this.treeBox.querySelectorAll('.node.hovered')) n.classList.remove('hovered');
    if (path) this.treeBox.querySelector(`.node[data-path="${CSS.escape(path)}"]`)?.classList.add('hovered');
  }

  select(path) {
    if (path !== null && !this.partsUnder(path).length) throw new Error(`no part or node ${JSON.stringify(path)}`);
    this.selected = path;
    this._applyHighlight();
    for (const n of this.treeBox.querySelectorAll('.node.selected')) n.classList.remove('selected');
    if (path) this.treeBox.querySelector(`.node[data-path="${CSS.escape(path)}"]`)?.classList.add('selected');
    this._updateSelectionBox();
    this._showInfo();
  }

  _applyHighlight() {
    const hovered = new Set(this.partsUnder(this.hovered));
    const selected = new Set(this.partsUnder(this.selected));
    for (const [path, mesh] of this.meshes) {
      const e = selected.has(path) ? SELECT_EMISSIVE : hovered.has(path) ? HOVER_EMISSIVE : null;
      for (const m of materialsOf(mesh)) {
        const glow = this.mode === 'shaded' ? m.userData.glow : null;
        m.emissive.copy(e || glow || new THREE.Color(0x000000));
        m.emissiveIntensity = e === SELECT_EMISSIVE ? 0.45 : e ? 0.25 : glow && glow.getHex() ? 1 : 0;
      }
    }
    this.requestRender();
  }

  _updateSelectionBox() {
    if (!this.selectionBox) return;
    const box = this.selected ? this.partBox(this.selected) : null;
    this.selectionBox.visible = !!box;
    if (box) this.selectionBox.box.set(new THREE.Vector3(...box[0]), new THREE.Vector3(...box[1]));
    this.requestRender();
  }

  _showInfo() {
    const path = this.selected;
    if (!path) {
      this.info.replaceChildren(el('div', { class: 'hint', text: 'click a part to select it' }));
      return;
    }
    const parts = this.partsUnder(path).map((p) => this.meshes.get(p).userData.part);
    const box = this.partBox(path);
    const size = box[1].map((hi, i) => hi - box[0][i]);
    const rows = [
      ['path', path],
      ['link', [...new Set(parts.map((p) => p.link))].join(', ')],
      [parts.length === 1 ? 'kind' : 'parts', parts.length === 1 ? parts[0].kind : String(parts.length)],
      ['min', box[0].map(fmt).join(', ')],
      ['max', box[1].map(fmt).join(', ')],
      ['size', size.map(fmt).join(' × ')],
      ['triangles', String(parts.reduce((s, p) => s + p.triangles, 0))],
    ];
    const table = el('table');
    for (const [k, v] of rows) table.append(el('tr', {}, el('th', { text: k }), el('td', { text: v, 'data-field': k })));
    this.info.replaceChildren(table);
  }

  // World AABB of a part or node at the current pose, in aDSL Z-up
  // coordinates, computed as Scene.posed does: exact boxes shifted under a
  // pure translation, else the moved mesh grown by the part's deviation.
  partBox(path) {
    const paths = this.partsUnder(path);
    if (!paths.length) return null;
    const lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
    for (const pp of paths) {
      const mesh = this.meshes.get(pp);
      const p = mesh.userData.part;
      const now = this.frames.get(p.link), rest = this.restFrames.get(p.link);
      const delta = multiply(now, invertRigid(rest));
      let b;
      if (isPureTranslation(delta)) {
        b = [0, 1].map((k) => [0, 1, 2].map((i) => p.box[k][i] + delta[i * 4 + 3]));
      } else {
        const pos = mesh.geometry.attributes.position.array;
        const bl = [Infinity, Infinity, Infinity], bh = [-Infinity, -Infinity, -Infinity];
        for (let v = 0; v < pos.length; v += 3) {
          for (let i = 0; i < 3; i++) {
            const w = now[i * 4] * pos[v] + now[i * 4 + 1] * pos[v + 1] + now[i * 4 + 2] * pos[v + 2] + now[i * 4 + 3];
            if (w < bl[i]) bl[i] = w;
            if (w > bh[i]) bh[i] = w;
          }
        }
        b = [bl.map((x) => x - p.deviation), bh.map((x) => x + p.deviation)];
      }
      for (let i = 0; i < 3; i++) { lo[i] = Math.min(lo[i], b[0][i]); hi[i] = Math.max(hi[i], b[1][i]); }
    }
    return [lo, hi];
  }

  // Where a part's box centre lands on screen (client pixels), for scripted clicks.
  screenPoint(path) {
    const b = this.partBox(path);
    if (!b) return null;
    const v = new THREE.Vector3((b[0][0] + b[1][0]) / 2, (b[0][1] + b[1][1]) / 2, (b[0][2] + b[1][2]) / 2).project(this.camera);
    const rect = this.canvas.getBoundingClientRect();
    return [rect.left + ((v.x + 1) / 2) * rect.width, rect.top + ((1 - v.y) / 2) * rect.height];
  }

  // -- display modes --------------------------------------------------------
  _displayColour(mesh) {
    const p = mesh.userData.part;
    if (this.mode === 'parts') return partColour(mesh.userData.index);
    return new THREE.Color().setRGB(p.color[0], p.color[1], p.color[2], THREE.SRGBColorSpace);
  }

  _applyMode() {
    for (const mesh of this.meshes.values()) {
      const p = mesh.userData.part;
      const shaded = this.mode === 'shaded';
      for (const m of materialsOf(mesh)) {
        // a picture is already laid over the part's colour; part-colour mode hides it
        m.map = shaded ? m.userData.picture : null;
        m.color.copy(m.map ? new THREE.Color(0xffffff) : this._displayColour(mesh));
        const see = shaded && p.alpha < 1;
        m.transparent = see;
        m.opacity = see ? p.alpha : 1;
        m.depthWrite = !see;
        m.needsUpdate = true;
      }
    }
    this._applyHighlight();
  }

  setMode(mode) {
    if (mode !== 'shaded' && mode !== 'parts') throw new Error(`mode must be "shaded" or "parts", got ${JSON.stringify(mode)}`);
    this.mode = mode;
    this.modeButton.textContent = mode === 'shaded' ? 'part colours' : 'shaded';
    this.root.dataset.mode = mode;
    this._applyMode();
    if (this.manifest) this._buildTree();
    if (this.selected) this.select(this.selected);
    this.requestRender();
  }
}

// The scripting surface tests and users drive (window.adslViewer).
function materialsOf(mesh) {
  return Array.isArray(mesh.material) ? mesh.material : [mesh.material];
}

export function exposeApi(viewer) {
  const api = {
    viewer,
    get ready() { return viewer.ready; },
    get readyAt() { return viewer.readyAt; },
    get manifest() { return viewer.manifest; },
    get selected() { return viewer.selected; },
    get hovered() { return viewer.hovered; },
    get mode() { return viewer.mode; },
    get joints() { return { ...viewer.values }; },
    get paths() { return viewer.manifest ? viewer.manifest.parts.map((p) => p.path) : []; },
    setJoint: (name, value) => viewer.setJoint(name, value),
    partBox: (path) => viewer.partBox(path),
    select: (path) => viewer.select(path),
    hover: (path) => viewer.hover(path),
    setMode: (mode) => viewer.setMode(mode),
    screenPoint: (path) => viewer.screenPoint(path),
    loadVersion: (v) => viewer.loadVersion(v),
    get following() { return viewer.following; },
    setFollow: (on) => viewer.setFollow(on),
    frameAll: () => viewer.frameAll(),
  };
  window.adslViewer = api;
  return api;
}
