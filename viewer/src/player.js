// The preview player: plays a source glTF and its retimed output side by side (or one over the other) in
// WebGL, and measures on every frame how far each skin's vertices of the output stray from the source's.
// Everything it needs is in the page: the assets as base64 GLBs in a JSON <script> beside the player, and
// this bundle (three.js, its GLTFLoader, the Draco decoder) inlined, so a page opened from file:// with
// no network plays.
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import createDecoderModule from 'draco3dgltf/draco_decoder_gltf_nodejs.js';
import dracoWasm from 'draco3dgltf/draco_decoder_gltf.wasm';
import { decodeDracoGeometry } from './draco_geometry.mjs';
import { skinnedMeshesByNode } from './skinned_meshes.mjs';

function bytesOf(base64) {
  const text = atob(base64);
  const bytes = new Uint8Array(text.length);
  for (let i = 0; i < text.length; ++i) bytes[i] = text.charCodeAt(i);
  return bytes;
}

// GLTFLoader asks a DRACOLoader for decodeDracoFile(); this one decodes on the page's own thread with the
// inlined decoder, since DRACOLoader's workers fetch their decoder from a URL, which file:// forbids.
function inlineDracoDecoder() {
  let ready = null;
  const load = () => {
    if (!ready) {
      ready = new Promise((resolve, reject) => {
        try {
          // The module object has a then() of its own on some builds: handed to resolve() it would be
          // awaited forever, so it travels inside an array.
          createDecoderModule({ wasmBinary: bytesOf(dracoWasm), onModuleLoaded: (m) => resolve([m]) });
        } catch (e) {
          reject(e);
        }
      }).then(([m]) => m);
    }
    return ready;
  };
  return {
    preload() { load(); return this; },
    decodeDracoFile(buffer, callback, attributeIDs, attributeTypes, colorSpace, onError = () => {}) {
      return load().then((draco) => callback(decodeDracoGeometry(THREE, draco, buffer, attributeIDs, attributeTypes))).catch(onError);
    },
  };
}

async function loadAsset(base64) {
  const loader = new GLTFLoader();
  loader.setDRACOLoader(inlineDracoDecoder());
  const bytes = bytesOf(base64);
  const gltf = await loader.parseAsync(bytes.buffer, '');
  const scene = gltf.scene;
  const mixer = new THREE.AnimationMixer(scene);
  const actions = gltf.animations.map((clip) => {
    const action = mixer.clipAction(clip);
    action.setLoop(THREE.LoopOnce, 1);
    action.clampWhenFinished = true;
    return action;
  });
  // The skinned meshes by the glTF node holding them, each with where its vertices start among that
  // node's primitives (how the report measures a skin and numbers its vertices).
  const skins = skinnedMeshesByNode(gltf, scene);
  for (const s of skins.values()) {
    let first = 0;
    s.firstVertex = s.meshes.map((m) => { const at = first; first += m.geometry.attributes.position.count; return at; });
  }
  const helpers = [];
  if (skins.size) {
    const helper = new THREE.SkeletonHelper(scene);
    helper.material.depthTest = false;
    helper.material.transparent = true;
    helpers.push(helper);
  }
  return { scene, mixer, actions, skins, helpers, clips: gltf.animations };
}

function pose(asset, clipIndex, time) {
  asset.actions.forEach((a, i) => {
    if (i !== clipIndex) { a.stop(); return; }
    a.reset();
    a.play();
    a.time = Math.min(Math.max(time, 0), a.getClip().duration);
  });
  asset.mixer.update(0);
  asset.scene.updateMatrixWorld(true);
}

const scratchA = new THREE.Vector3(), scratchB = new THREE.Vector3();

// Per skinned mesh node: the largest distance between a vertex of the source and the same vertex of the
// output, both skinned (and morphed) as drawn, in world units.
function deviations(source, output) {
  const result = [];
  for (const [node, s] of source.skins) {
    const o = output.skins.get(node);
    if (!o || o.meshes.length !== s.meshes.length) continue;
    let max = 0, vertex = -1, where = null;
    s.meshes.forEach((ms, k) => {
      const mo = o.meshes[k], count = Math.min(ms.geometry.attributes.position.count, mo.geometry.attributes.position.count);
      for (let i = 0; i < count; ++i) {
        ms.getVertexPosition(i, scratchA).applyMatrix4(ms.matrixWorld);
        mo.getVertexPosition(i, scratchB).applyMatrix4(mo.matrixWorld);
        const d = scratchA.distanceTo(scratchB);
        if (d > max || vertex < 0) { max = d; vertex = s.firstVertex[k] + i; where = [scratchA.clone(), scratchB.clone()]; }
      }
    });
    result.push({ skin: s.skin, node, name: s.name, max, vertex, where });
  }
  return result;
}

function element(tag, attributes = {}, text = '') {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attributes)) e.setAttribute(k, v);
  if (text) e.textContent = text;
  return e;
}

function format(v) {
  if (v === 0) return '0';
  const a = Math.abs(v);
  return a >= 1000 || a < 1e-3 ? v.toExponential(3) : v.toPrecision(4).replace(/\.?0+$/, '');
}

async function mount(root) {
  const data = JSON.parse(root.querySelector('script.retime-preview-data').textContent);
  const status = root.querySelector('.retime-status') || root.appendChild(element('p', { class: 'retime-status' }));
  status.textContent = 'loading...';
  const view = root.appendChild(element('div', { class: 'retime-view' }));
  const canvas = view.appendChild(element('canvas', { class: 'retime-canvas' }));
  const labels = [view.appendChild(element('span', { class: 'retime-label left' }, data.files[0].label))];
  if (data.files[1]) labels.push(view.appendChild(element('span', { class: 'retime-label right' }, data.files[1].label)));
  const controls = root.appendChild(element('div', { class: 'retime-controls' }));
  const play = controls.appendChild(element('button', { type: 'button', class: 'retime-play' }, 'play'));
  const slider = controls.appendChild(element('input', { type: 'range', class: 'retime-time', min: '0', max: '1', step: 'any', value: '0', 'aria-label': 'time' }));
  const clock = controls.appendChild(element('span', { class: 'retime-clock' }));
  const speedLabel = controls.appendChild(element('label', {}, 'speed '));
  const speed = speedLabel.appendChild(element('select', { class: 'retime-speed' }));
  for (const s of ['0.1', '0.25', '0.5', '1', '2']) speed.appendChild(element('option', s === '1' ? { value: s, selected: '' } : { value: s }, s + 'x'));
  const overlayLabel = controls.appendChild(element('label', {}));
  const overlay = overlayLabel.appendChild(element('input', { type: 'checkbox', class: 'retime-overlay' }));
  overlayLabel.appendChild(document.createTextNode(' overlay output on source'));
  const clipSelect = controls.appendChild(element('select', { class: 'retime-clip', 'aria-label': 'animation' }));
  const readout = root.appendChild(element('div', { class: 'retime-deviation' }));

  let renderer;
  try {
    renderer = new THREE.WebGLRenderer({ canvas, antialias: true, preserveDrawingBuffer: true });
  } catch (e) {
    status.textContent = 'this browser gives the page no WebGL: ' + e.message;
    root.dataset.ready = 'no-webgl';
    return null;
  }
  const assets = [];
  for (const f of data.files) assets.push(await loadAsset(f.glb));
  const [source, output] = [assets[0], assets[1] || null];
  const compare = output !== null;
  if (!compare) overlayLabel.style.display = 'none';
  source.clips.forEach((c, i) => clipSelect.appendChild(element('option', { value: String(i) }, `${i}: ${c.name}`)));
  if (source.clips.length < 2) clipSelect.style.display = 'none';
  clipSelect.value = String(Math.min(data.animation || 0, Math.max(0, source.clips.length - 1)));

  const scenes = assets.map((a) => {
    const s = new THREE.Scene();
    s.background = null;
    s.add(new THREE.HemisphereLight(0xffffff, 0x666677, 2.2));
    const sun = new THREE.DirectionalLight(0xffffff, 1.8);
    sun.position.set(1, 2, 1.5);
    s.add(sun);
    s.add(a.scene);
    for (const h of a.helpers) s.add(h);
    return s;
  });
  const markerMaterial = new THREE.MeshBasicMaterial({ color: 0xff00aa, depthTest: false, transparent: true });
  const overlayMaterial = new THREE.MeshBasicMaterial({ color: 0xff7f0e, wireframe: true, transparent: true, opacity: 0.6 });

  // Framed on everywhere the source goes: its bounds at a few times of every clip.
  const box = new THREE.Box3();
  const clipsToFrame = Math.max(1, source.clips.length);
  for (let c = 0; c < clipsToFrame; ++c)
    for (let k = 0; k <= 4; ++k) {
      pose(source, c, source.clips[c] ? (source.clips[c].duration * k) / 4 : 0);
      box.union(new THREE.Box3().setFromObject(source.scene, true));
    }
  if (box.isEmpty()) box.set(new THREE.Vector3(-1, -1, -1), new THREE.Vector3(1, 1, 1));
  const size = box.getSize(new THREE.Vector3()).length() || 1, centre = box.getCenter(new THREE.Vector3());
  const camera = new THREE.PerspectiveCamera(35, 1, size / 100, size * 100);
  const direction = new THREE.Vector3(0.55, 0.35, 1).normalize();
  // Far enough that the source's bounding sphere fits the narrower of the two fields of view.
  function placeCamera(aspect) {
    camera.aspect = aspect;
    const vertical = THREE.MathUtils.degToRad(camera.fov), horizontal = 2 * Math.atan(Math.tan(vertical / 2) * aspect);
    camera.position.copy(centre).addScaledVector(direction, (size / 2 / Math.sin(Math.min(vertical, horizontal) / 2)) * 1.1);
    camera.lookAt(centre);
    camera.updateProjectionMatrix();
  }
  const markers = scenes.map((s) => {
    const m = new THREE.Mesh(new THREE.SphereGeometry(size / 90, 12, 8), markerMaterial);
    m.renderOrder = 10;
    m.visible = false;
    s.add(m);
    return m;
  });

  const reported = data.skins || [];
  // The skin sizes the tool measured (the report's: each mesh's skinned rest pose), never the stored
  // POSITION box, which can be in any units the skin's inverse binds undo.
  const skinSizes = new Map((data.skinSizes || []).map((s) => [s.node, s.diagonal]));
  const maps = data.maps || [];
  let clip = Number(clipSelect.value), time = 0, playing = false, last = null, dirty = true;
  const duration = () => {
    const clips = (output || source).clips;
    return clips[clip] ? clips[clip].duration : 0;
  };
  const sourceTime = (t) => {
    const m = maps[clip] || { shift: 0, speed: 1 };
    return m.shift + t * m.speed;
  };
  function resize() {
    const width = Math.max(200, view.clientWidth), height = Math.round(width * (compare ? 0.45 : 0.6));
    renderer.setPixelRatio(window.devicePixelRatio || 1);
    renderer.setSize(width, height, false);
    canvas.style.width = width + 'px';
    canvas.style.height = height + 'px';
    dirty = true;
  }
  let current = [];
  function update() {
    pose(source, clip, compare ? sourceTime(time) : time);
    if (compare) pose(output, clip, time);
    current = compare ? deviations(source, output) : [];
    const lines = [];
    current.forEach((d, i) => {
      const r = reported.find((x) => x.animation === clip && x.skin === d.skin && (x.node === undefined || x.node === d.node));
      const diagonal = skinSizes.get(d.node) || 0;
      d.relative = diagonal > 0 ? d.max / diagonal : null;
      const share = d.relative === null ? '' : ` (${format(100 * d.relative)} % of the skin)`;
      let line = `skin ${d.skin}${d.name ? " '" + d.name + "'" : ''} on node ${d.node}: vertex deviation ${format(d.max)} units${share} at vertex ${d.vertex}`;
      if (r) line += `; the report's maximum: ${format(r.max)} units at ${format(r.atTime)} s`;
      lines.push(line);
      if (i === 0 && d.where) {
        markers[0].position.copy(d.where[0]);
        markers[1].position.copy(d.where[1]);
      }
    });
    markers.forEach((m) => { m.visible = current.length > 0; });
    readout.textContent = compare ? (lines.length ? lines.join('\n') : 'no skinned mesh: no vertex deviation to show') : '';
    root.dataset.time = String(time);
    root.dataset.deviation = JSON.stringify(current.map((d) => ({ skin: d.skin, node: d.node, max: d.max, relative: d.relative, vertex: d.vertex })));
    clock.textContent = `${time.toFixed(3)} / ${duration().toFixed(3)} s`;
    slider.max = String(duration());
    slider.value = String(time);
  }
  function render() {
    const w = canvas.width, h = canvas.height;
    renderer.setScissorTest(true);
    renderer.setClearColor(0xf4f4f4, 1);
    const split = compare && !overlay.checked;
    placeCamera(split ? w / 2 / h : w / h);
    renderer.autoClear = false;
    renderer.setViewport(0, 0, w, h);
    renderer.setScissor(0, 0, w, h);
    renderer.clear();
    if (split) {
      renderer.setViewport(0, 0, w / 2, h);
      renderer.setScissor(0, 0, w / 2, h);
      renderer.render(scenes[0], camera);
      renderer.setViewport(w / 2, 0, w / 2, h);
      renderer.setScissor(w / 2, 0, w / 2, h);
      renderer.render(scenes[1], camera);
    } else {
      renderer.render(scenes[0], camera);
      if (compare) {
        renderer.clearDepth();
        scenes[1].overrideMaterial = overlayMaterial;
        renderer.render(scenes[1], camera);
        scenes[1].overrideMaterial = null;
      }
    }
    labels.forEach((l, i) => { l.style.display = split || i === 0 ? '' : 'none'; });
    if (labels[0]) labels[0].textContent = compare && !split ? `${data.files[0].label} (shaded), ${data.files[1].label} (orange wireframe)` : data.files[0].label;
  }
  function frame(now) {
    if (playing && last !== null) {
      const d = duration();
      time += ((now - last) / 1000) * Number(speed.value);
      if (d > 0) time %= d;
      else time = 0;
      dirty = true;
    }
    last = now;
    if (dirty) { update(); render(); dirty = false; }
    requestAnimationFrame(frame);
  }
  const api = {
    root,
    setTime(t) { time = Math.min(Math.max(Number(t), 0), duration()); update(); render(); return current; },
    setClip(i) { clip = Number(i); clipSelect.value = String(clip); time = Math.min(time, duration()); update(); render(); },
    setOverlay(on) { overlay.checked = !!on; render(); },
    duration,
    deviations: () => current,
  };
  slider.addEventListener('input', () => { time = Number(slider.value); dirty = true; });
  play.addEventListener('click', () => { playing = !playing; play.textContent = playing ? 'pause' : 'play'; last = null; });
  overlay.addEventListener('change', () => { dirty = true; });
  clipSelect.addEventListener('change', () => { api.setClip(clipSelect.value); });
  window.addEventListener('resize', resize);
  resize();
  update();
  render();
  requestAnimationFrame(frame);
  status.textContent = '';
  root.dataset.ready = '1';
  return api;
}

function mountAll() {
  window.retimePlayers = window.retimePlayers || [];
  for (const root of document.querySelectorAll('.retime-player')) {
    if (root.dataset.mounted) continue;
    const start = () => {
      if (root.dataset.mounted) return;
      root.dataset.mounted = '1';
      const entry = mount(root).catch((e) => {
        root.dataset.ready = 'failed';
        const status = root.querySelector('.retime-status');
        if (status) status.textContent = 'the player could not load the files: ' + e.message;
        console.error(e);
        return null;
      });
      window.retimePlayers.push(entry);
    };
    // A report of many files holds a player per file: each starts when its section is opened, so the page
    // does not ask for more WebGL contexts than a browser gives one page.
    const details = root.closest('details');
    if (details && !details.open) details.addEventListener('toggle', () => { if (details.open) start(); });
    else start();
  }
}

if (document.readyState === 'loading') document.addEventListener('DOMContentLoaded', mountAll);
else mountAll();
