#!/usr/bin/env node
// What a real player shows: loads two glTF/GLB files in Node.js with three.js's own GLTFLoader (from an
// ArrayBuffer; Draco through draco3dgltf, EXT_meshopt_compression through three's meshopt decoder; images
// are not loaded, materials are left plain), plays each animation with three's AnimationMixer at a dense
// set of times, skins every skinned mesh on the CPU as three's vertex shader does, and prints JSON: per
// animation and skin, the largest distance between a vertex of the first file and the same vertex of the
// second, with its time and vertex; the same per glTF node that draws a mesh without a skin (`meshes`: its
// primitives' vertices, morph targets applied, in world space), so rigid and morphed meshes are measured at
// their own vertices; each skin's and mesh's rest diagonal (the bounding box of its vertices as loaded, before
// any clip plays, skinned or in world space: `diagonal`) and whether it has morph targets (`morphed`); and per
// animation the hemisphere flips each file's decoded rotation keys hold.
//
// What three.js 0.187 does, and so what this plays (read from the installed sources):
// - Rotations: QuaternionLinearInterpolant calls Quaternion.slerpFlat on the two keys as stored (normalized
//   integers are dequantized by GLTFLoader as c * (1 / 32767) into a Float32Array). slerpFlat copies key 0
//   when the two keys are bitwise equal; otherwise it negates key 1 when their dot is negative, and
//   for dot < 0.9995 slerps with theta = acos(dot) WITHOUT normalizing (keys that are not unit length
//   stay so, and scale the node), while for dot >= 0.9995 it lerps and normalizes. At a key time and
//   outside the keys the interpolant returns the key itself (not normalized either). CUBICSPLINE rotations
//   use GLTFLoader's own interpolant, which normalizes. STEP: DiscreteInterpolant, the key as stored.
// - The mixer's buffers are Float64Array; one action at weight 1 writes its values to the node as they
//   are. Object3D.updateMatrixWorld composes T * R(q) * S with the quaternion as it is (compose does not
//   normalize).
// - Skinned meshes are bound with an identity bind matrix (GLTFLoader: mesh.bind(skeleton, identity)) in
//   the default "attached" mode, where updateMatrixWorld sets bindMatrixInverse to the inverse of the mesh's
//   world matrix: the shader draws modelMatrix * bindMatrixInverse * sum_i w_i * boneMatrix_i * bindMatrix
//   * p, boneMatrix_i = bone.matrixWorld * boneInverse (Skeleton.update, a Float32Array), which is the
//   glTF skinning sum_i w_i * jointWorld_i * inverseBind_i * p (the mesh node's own transform cancels).
// - Skin weights: GLTFLoader calls SkinnedMesh.normalizeSkinWeights() on every skinned mesh, which divides
//   each vertex's four weights by their sum (L1) and writes them back into the attribute (re-quantized for
//   normalized integer weights); the shader uses all four as they then are, JOINTS_1/WEIGHTS_1 are not read.
// - Morph targets (relative in glTF): p + sum_k influence_k * target_k, with the played influences.
// All of that is three's JavaScript, in double precision, and is what this plays of the SECOND file.
// The FIRST file (the source) plays as its author specified it, by default: glTF defines a LINEAR rotation
// as the spherical linear interpolation of unit quaternions, so its rotation keys are normalized and
// slerped exactly (on the short arc), and every rotation it plays (STEP keys, CUBICSPLINE ends) is
// normalized: how far what three.js shows of the output strays from the source as authored.
// --source-as-three plays the first file through three's own interpolants as well (three against three):
// what the tool's report measures (its source plays as three.js plays it), and what run.mjs checks. The GPU
// then gets float32 inputs (bone matrices, model matrix, influences; attributes are float32 already) and
// computes in float32: --float32 rounds those inputs as the upload does (the arithmetic stays double), which
// moves a vertex by about 2^-24 of its distance from the origin per rounding: each skin's `extent` (its
// farthest vertex from the origin) gives the scale of that.
//
// Usage: play.mjs --modules DIR FIRST SECOND [--speed S] [--shift T] [--hz 240] [--bones-by-name] [--float32]
//                [--source-as-three]
//   DIR: a node_modules folder holding three (and draco3dgltf for Draco files).
//   The second file plays on its own timeline; the first at shift + time * speed (the tool's source time).
//   --bones-by-name: skin the first file's meshes with the joint world matrices of the second file's nodes
//   of the same names (for optimizers that rebuild meshes: the animation's error alone).
import fs from 'node:fs';
import path from 'node:path';
import { pathToFileURL } from 'node:url';
// The Draco-to-geometry step the preview player uses too (it imports nothing itself).
import { decodeDracoGeometry } from '../../viewer/src/draco_geometry.mjs';
import { skinnedMeshesBySkin } from '../../viewer/src/skinned_meshes.mjs';

function usage(msg) {
  console.error(`play.mjs: ${msg}\nusage: play.mjs --modules DIR FIRST SECOND [--speed S] [--shift T] [--hz HZ] [--bones-by-name] [--float32] [--source-as-three]`);
  process.exit(2);
}

const args = process.argv.slice(2);
const opt = { speed: 1, shift: 0, hz: 240, byName: false, float32: false, sourceAsThree: false, modules: '', files: [] };
for (let i = 0; i < args.length; ++i) {
  const a = args[i];
  if (a === '--speed') opt.speed = Number(args[++i]);
  else if (a === '--shift') opt.shift = Number(args[++i]);
  else if (a === '--hz') opt.hz = Number(args[++i]);
  else if (a === '--modules') opt.modules = args[++i];
  else if (a === '--bones-by-name') opt.byName = true;
  else if (a === '--float32') opt.float32 = true;
  else if (a === '--source-as-three') opt.sourceAsThree = true;
  else if (a.startsWith('--')) usage(`unknown option ${a}`);
  else opt.files.push(a);
}
if (opt.files.length !== 2 || !opt.modules) usage('two files and --modules are needed');
if (!(opt.speed > 0) || !Number.isFinite(opt.shift) || !(opt.hz > 0)) usage('--speed and --hz must be positive, --shift finite');

const moduleUrl = (p) => pathToFileURL(path.join(path.resolve(opt.modules), p)).href;
const THREE = await import(moduleUrl('three/build/three.module.js'));
const { GLTFLoader } = await import(moduleUrl('three/examples/jsm/loaders/GLTFLoader.js'));
const { MeshoptDecoder } = await import(moduleUrl('three/examples/jsm/libs/meshopt_decoder.module.js'));
const threeVersion = JSON.parse(fs.readFileSync(path.join(opt.modules, 'three', 'package.json'), 'utf8')).version;

// Buffers named by URI: read from disk or decoded from data: URIs (FileLoader fetches, which Node cannot
// do for files).
THREE.FileLoader.prototype.load = function (url, onLoad, onProgress, onError) {
  setTimeout(() => {
    try {
      let bytes;
      if (url.startsWith('data:')) {
        const comma = url.indexOf(',');
        const meta = url.slice(5, comma), body = url.slice(comma + 1);
        bytes = meta.endsWith(';base64') ? Buffer.from(body, 'base64') : Buffer.from(decodeURIComponent(body), 'latin1');
      } else {
        bytes = fs.readFileSync(decodeURIComponent(url));
      }
      onLoad(bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength));
    } catch (e) {
      if (onError) onError(e);
    }
  }, 0);
};

// Draco through the draco3dgltf module, on this thread (DRACOLoader's workers need a browser).
let dracoModule = null;
async function draco() {
  if (!dracoModule) {
    const createDecoderModule = (await import(moduleUrl('draco3dgltf/draco_decoder_gltf_nodejs.js'))).default;
    dracoModule = await new Promise((resolve) => createDecoderModule({ onModuleLoaded: (m) => resolve([m]) })).then(([m]) => m);
  }
  return dracoModule;
}
const dracoLoader = {
  preload() { return this; },
  decodeDracoFile(buffer, callback, attributeIDs, attributeTypes, colorSpace, onError = () => {}) {
    return draco().then((d) => callback(decodeDracoGeometry(THREE, d, buffer, attributeIDs, attributeTypes))).catch(onError);
  },
};

// The file's JSON without what a headless player cannot or need not load: images, textures and
// materials' references to them (materials become plain), and the texture extensions they require.
const keptRequired = new Set(['KHR_draco_mesh_compression', 'EXT_meshopt_compression', 'KHR_meshopt_compression', 'KHR_mesh_quantization']);
function headless(json) {
  delete json.images;
  delete json.textures;
  delete json.samplers;
  if (json.materials) json.materials = json.materials.map((m) => (m.name ? { name: m.name } : {}));
  if (json.extensionsRequired) json.extensionsRequired = json.extensionsRequired.filter((e) => keptRequired.has(e));
  return json;
}

function glb(json, bin) {
  const text = Buffer.from(JSON.stringify(json), 'utf8');
  const jsonPad = (4 - (text.length % 4)) % 4, binPad = bin ? (4 - (bin.length % 4)) % 4 : 0;
  const total = 12 + 8 + text.length + jsonPad + (bin ? 8 + bin.length + binPad : 0);
  const out = Buffer.alloc(total);
  out.writeUInt32LE(0x46546c67, 0), out.writeUInt32LE(2, 4), out.writeUInt32LE(total, 8);
  out.writeUInt32LE(text.length + jsonPad, 12), out.writeUInt32LE(0x4e4f534a, 16);
  text.copy(out, 20);
  out.fill(0x20, 20 + text.length, 20 + text.length + jsonPad);
  if (bin) {
    const at = 20 + text.length + jsonPad;
    out.writeUInt32LE(bin.length + binPad, at), out.writeUInt32LE(0x004e4942, at + 4);
    bin.copy(out, at + 8);
  }
  return out.buffer.slice(out.byteOffset, out.byteOffset + out.byteLength);
}

async function load(file) {
  const bytes = fs.readFileSync(file);
  let data;
  if (bytes.readUInt32LE(0) === 0x46546c67) {
    const jsonLength = bytes.readUInt32LE(12);
    const json = JSON.parse(bytes.subarray(20, 20 + jsonLength).toString('utf8'));
    let bin = null;
    if (bytes.length >= 28 + jsonLength) {
      const binLength = bytes.readUInt32LE(20 + jsonLength);
      bin = bytes.subarray(28 + jsonLength, 28 + jsonLength + binLength);
    }
    data = glb(headless(json), bin);
  } else {
    data = JSON.stringify(headless(JSON.parse(bytes.toString('utf8'))));
  }
  const loader = new GLTFLoader();
  loader.setDRACOLoader(dracoLoader);
  loader.setMeshoptDecoder(MeshoptDecoder);
  const gltf = await loader.parseAsync(data, path.dirname(path.resolve(file)) + path.sep);
  const scene = gltf.scene;
  scene.updateMatrixWorld(true);
  // The skinned meshes of each glTF skin, in traversal order (the order of the mesh's primitives):
  // vertices are numbered over them as the tool's report numbers a skin's vertices.
  const skins = skinnedMeshesBySkin(gltf, scene);
  const meshes = unskinnedMeshesByNode(gltf, scene);
  const byName = new Map();
  scene.traverse((o) => {
    if (!o.name) return;
    byName.set(o.name, byName.has(o.name) ? null : o);  // null: not unique
  });
  const mixer = new THREE.AnimationMixer(scene);
  return { file, gltf, scene, skins, meshes, byName, mixer, clips: gltf.animations };
}

// The meshes without a skin, grouped by the glTF node that draws them (a node's primitives are one Mesh, or a
// Group's Mesh children), in traversal order: the vertices of a node are numbered over its primitives.
function unskinnedMeshesByNode(gltf, scene) {
  const nodes = new Map();
  scene.traverse((object) => {
    if (!object.isMesh || object.isSkinnedMesh) return;
    let node = object, assoc;
    while (node && !((assoc = gltf.parser.associations.get(node)) && assoc.nodes !== undefined)) node = node.parent;
    if (!assoc) return;
    if (!nodes.has(assoc.nodes)) nodes.set(assoc.nodes, { node: assoc.nodes, name: gltf.parser.json.nodes[assoc.nodes].name || '', meshes: [] });
    nodes.get(assoc.nodes).meshes.push(object);
  });
  return nodes;
}

// What the GPU receives: float32 with --float32, else the values three's JavaScript holds.
const f = opt.float32 ? Math.fround : (x) => x;
const Matrix = opt.float32 ? Float32Array : Float64Array;

// Per skinned mesh what skinning needs.
function prepare(mesh) {
  const g = mesh.geometry, pos = g.attributes.position, n = pos.count;
  const p = new Float64Array(3 * n), w = new Float64Array(4 * n), j = new Uint32Array(4 * n);
  for (let i = 0; i < n; ++i) {
    p[3 * i] = f(pos.getX(i)), p[3 * i + 1] = f(pos.getY(i)), p[3 * i + 2] = f(pos.getZ(i));
    if (g.attributes.skinWeight)
      for (let c = 0; c < 4; ++c) {
        w[4 * i + c] = f(g.attributes.skinWeight.getComponent(i, c));
        j[4 * i + c] = g.attributes.skinIndex.getComponent(i, c);
      }
  }
  const targets = (g.morphAttributes.position || []).map((a) => {
    const t = new Float64Array(3 * n);
    for (let i = 0; i < n; ++i) t[3 * i] = f(a.getX(i)), t[3 * i + 1] = f(a.getY(i)), t[3 * i + 2] = f(a.getZ(i));
    return t;
  });
  return { mesh, n, p, w, j, targets, relative: g.morphTargetsRelative, out: new Float64Array(3 * n) };
}

// Skins every vertex of `m` into m.out (world space), with bone world matrices from `bones(i)` (the
// mesh's own skeleton, or another file's nodes by name) and the mesh's own inverses.
const boneMatrices = new Matrix(16 * 1024);
function skin(m, boneWorld, influences) {
  const s = m.mesh.skeleton, count = s.bones.length;
  const bm = count * 16 <= boneMatrices.length ? boneMatrices : new Matrix(16 * count);
  const tmp = new THREE.Matrix4();
  for (let b = 0; b < count; ++b) tmp.multiplyMatrices(boneWorld(b), s.boneInverses[b]).toArray(bm, 16 * b);
  // modelMatrix * bindMatrixInverse after the sum, bindMatrix before it, as the shader has them
  const after = Matrix.from(new THREE.Matrix4().multiplyMatrices(m.mesh.matrixWorld, m.mesh.bindMatrixInverse).elements);
  const before = Matrix.from(m.mesh.bindMatrix.elements);
  const bind = !m.mesh.bindMatrix.equals(new THREE.Matrix4());
  const infl = Matrix.from(influences || []);
  const { n, p, w, j, targets, out } = m;
  for (let i = 0; i < n; ++i) {
    let x = p[3 * i], y = p[3 * i + 1], z = p[3 * i + 2];
    if (targets.length) {
      let dx = 0, dy = 0, dz = 0;
      for (let t = 0; t < targets.length; ++t) {
        const k = infl[t] || 0;
        if (k === 0) continue;
        const T = targets[t];
        if (m.relative) dx += T[3 * i] * k, dy += T[3 * i + 1] * k, dz += T[3 * i + 2] * k;
        else dx += (T[3 * i] - x) * k, dy += (T[3 * i + 1] - y) * k, dz += (T[3 * i + 2] - z) * k;
      }
      x += dx, y += dy, z += dz;
    }
    if (bind) {
      const bx = before[0] * x + before[4] * y + before[8] * z + before[12], by = before[1] * x + before[5] * y + before[9] * z + before[13];
      z = before[2] * x + before[6] * y + before[10] * z + before[14], x = bx, y = by;
    }
    let sx = 0, sy = 0, sz = 0;
    for (let c = 0; c < 4; ++c) {
      const wt = w[4 * i + c];
      if (wt === 0) continue;
      const e = 16 * j[4 * i + c];
      sx += (bm[e] * x + bm[e + 4] * y + bm[e + 8] * z + bm[e + 12]) * wt;
      sy += (bm[e + 1] * x + bm[e + 5] * y + bm[e + 9] * z + bm[e + 13]) * wt;
      sz += (bm[e + 2] * x + bm[e + 6] * y + bm[e + 10] * z + bm[e + 14]) * wt;
    }
    out[3 * i] = after[0] * sx + after[4] * sy + after[8] * sz + after[12];
    out[3 * i + 1] = after[1] * sx + after[5] * sy + after[9] * sz + after[13];
    out[3 * i + 2] = after[2] * sx + after[6] * sy + after[10] * sz + after[14];
  }
}

// Places every vertex of an unskinned mesh `m` into m.out (world space): morph targets with the played
// influences, then the mesh's world matrix, as three's vertex shader does for a Mesh.
function place(m) {
  const world = Matrix.from(m.mesh.matrixWorld.elements), infl = Matrix.from(m.mesh.morphTargetInfluences || []);
  const { n, p, targets, out } = m;
  for (let i = 0; i < n; ++i) {
    let x = p[3 * i], y = p[3 * i + 1], z = p[3 * i + 2];
    for (let t = 0; t < targets.length; ++t) {
      const k = infl[t] || 0;
      if (k === 0) continue;
      const T = targets[t];
      if (m.relative) x += T[3 * i] * k, y += T[3 * i + 1] * k, z += T[3 * i + 2] * k;
      else x += (T[3 * i] - p[3 * i]) * k, y += (T[3 * i + 1] - p[3 * i + 1]) * k, z += (T[3 * i + 2] - p[3 * i + 2]) * k;
    }
    out[3 * i] = world[0] * x + world[4] * y + world[8] * z + world[12];
    out[3 * i + 1] = world[1] * x + world[5] * y + world[9] * z + world[13];
    out[3 * i + 2] = world[2] * x + world[6] * y + world[10] * z + world[14];
  }
}

// The diagonal of the bounding box of some prepared meshes' `out` vertices.
function diagonalOf(prepared) {
  const lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
  for (const m of prepared)
    for (let i = 0; i < m.n; ++i)
      for (let c = 0; c < 3; ++c) lo[c] = Math.min(lo[c], m.out[3 * i + c]), hi[c] = Math.max(hi[c], m.out[3 * i + c]);
  return lo[0] <= hi[0] ? Math.hypot(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]) : 0;
}

function play(asset, clip, time) {
  if (asset.playing !== clip) {
    asset.mixer.stopAllAction();  // the nodes the last clip moved go back to rest
    asset.action = asset.mixer.clipAction(clip);
    asset.action.reset();
    asset.action.play();
    asset.playing = clip;
  }
  asset.action.time = time;
  asset.mixer.update(0);
  asset.scene.updateMatrixWorld(true);
}

// Hemisphere flips as decoded (three's meshopt decoder is meshoptimizer's, compiled to WebAssembly):
// pairs of consecutive keys with dot(q[k-1], q[k]) < 0 in LINEAR and STEP rotation tracks.
function flips(clip) {
  let n = 0;
  for (const t of clip.tracks) {
    if (!(t instanceof THREE.QuaternionKeyframeTrack) || (t.createInterpolant && t.createInterpolant.isInterpolantFactoryMethodGLTFCubicSpline)) continue;
    const v = t.values;
    for (let k = 4; k + 4 <= v.length; k += 4) if (v[k - 4] * v[k] + v[k - 3] * v[k + 1] + v[k - 2] * v[k + 2] + v[k - 1] * v[k + 3] < 0) ++n;
  }
  return n;
}

// The first file's rotations as authored: each quaternion track's interpolant (three's, kept for its
// interval search and its clamping at the ends) slerps the normalized keys exactly in LINEAR intervals,
// and whatever it returns (a STEP key, a key at or beyond the ends, a CUBICSPLINE value) is normalized.
// The mixer gives the interpolant its own Float64Array to write to, so nothing is rounded to float32.
function normalize4(r) {
  const n = Math.hypot(r[0], r[1], r[2], r[3]);
  if (n > 0) for (let c = 0; c < 4; ++c) r[c] /= n;
}
function exactSlerp(result, v, i0, i1, u) {
  const a = [v[i0], v[i0 + 1], v[i0 + 2], v[i0 + 3]], b = [v[i1], v[i1 + 1], v[i1 + 2], v[i1 + 3]];
  normalize4(a), normalize4(b);
  if (a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3] < 0) for (let c = 0; c < 4; ++c) b[c] = -b[c];
  // the angle from |a - b| and |a + b|, accurate at both ends of the range (acos is not near dot 1)
  const d = Math.hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2], a[3] - b[3]), s = Math.hypot(a[0] + b[0], a[1] + b[1], a[2] + b[2], a[3] + b[3]);
  const theta = 2 * Math.atan2(d, s), sin = Math.sin(theta);
  const wa = sin > 1e-300 ? Math.sin((1 - u) * theta) / sin : 1 - u, wb = sin > 1e-300 ? Math.sin(u * theta) / sin : u;
  for (let c = 0; c < 4; ++c) result[c] = wa * a[c] + wb * b[c];
  normalize4(result);
}
function playAsAuthored(clip) {
  for (const track of clip.tracks) {
    if (!(track instanceof THREE.QuaternionKeyframeTrack)) continue;
    const make = track.createInterpolant, linear = make === track.InterpolantFactoryMethodLinear;
    track.createInterpolant = function (result) {
      const interpolant = make.call(this, result);
      if (linear)
        interpolant.interpolate_ = function (i1, t0, t, t1) {
          exactSlerp(this.resultBuffer, this.sampleValues, (i1 - 1) * 4, i1 * 4, (t - t0) / (t1 - t0));
          return this.resultBuffer;
        };
      const evaluate = interpolant.evaluate;
      interpolant.evaluate = function (t) {
        const r = evaluate.call(this, t);
        normalize4(r);
        return r;
      };
      return interpolant;
    };
    if (make.isInterpolantFactoryMethodGLTFCubicSpline) track.createInterpolant.isInterpolantFactoryMethodGLTFCubicSpline = true;
  }
}

function clipRange(clip) {
  let start = Infinity, end = -Infinity;
  for (const t of clip.tracks) if (t.times.length) start = Math.min(start, t.times[0]), end = Math.max(end, t.times[t.times.length - 1]);
  return start <= end ? [start, end] : [0, 0];
}

const [first, second] = [await load(opt.files[0]), await load(opt.files[1])];
if (!opt.sourceAsThree) for (const clip of first.clips) playAsAuthored(clip);
const result = { three: threeVersion, first: opt.files[0], second: opt.files[1], speed: opt.speed, shift: opt.shift, hz: opt.hz,
  bonesByName: opt.byName, float32: opt.float32, sourceAsThree: opt.sourceAsThree, animations: [] };
// Rest diagonals, from the first file as loaded (no clip has played yet): skins skinned with their joints at
// rest, unskinned meshes in world space.
const restDiagonal = { skins: new Map(), meshes: new Map() };
for (const [index, s] of first.skins) {
  const prepared = s.meshes.map(prepare);
  for (const m of prepared) skin(m, (b) => m.mesh.skeleton.bones[b].matrixWorld, m.mesh.morphTargetInfluences);
  restDiagonal.skins.set(index, diagonalOf(prepared));
}
for (const [node, g] of first.meshes) {
  const prepared = g.meshes.map(prepare);
  prepared.forEach(place);
  restDiagonal.meshes.set(node, diagonalOf(prepared));
}
const hasMorphs = (meshes) => meshes.some((m) => (m.geometry.morphAttributes.position || []).length > 0);
const count = opt.byName ? first.clips.length : Math.min(first.clips.length, second.clips.length);
for (let a = 0; a < count; ++a) {
  const clipA = first.clips[a];
  const clipB = opt.byName ? second.clips.find((c) => c.name === clipA.name) : second.clips[a];
  if (!clipB) throw new Error(`${opt.files[1]} has no animation named '${clipA.name}'`);
  const [start, end] = clipRange(clipB);
  // Every key time of both files on the second's timeline, and a grid of `hz` over its clip.
  const times = new Set();
  for (const t of clipB.tracks) for (const x of t.times) times.add(x);
  for (const t of clipA.tracks) for (const x of t.times) {
    const y = (x - opt.shift) / opt.speed;
    if (y >= start && y <= end) times.add(y);
  }
  for (let k = 0; start + k / opt.hz < end; ++k) times.add(start + k / opt.hz);
  times.add(end);
  const sorted = [...times].filter((t) => t >= start && t <= end).sort((x, y) => x - y);
  const skins = [];
  for (const [index, s] of first.skins) {
    const other = opt.byName ? s : second.skins.get(index);
    if (!other || other.meshes.length !== s.meshes.length) continue;
    const meshesA = s.meshes.map(prepare), meshesB = (opt.byName ? s.meshes : other.meshes).map(prepare);
    skins.push({ skin: index, name: s.name, meshesA, meshesB, max: -1, atTime: start, vertex: -1, extent: 0 });
  }
  // Unskinned meshes by node index (files of one tool's run keep their nodes; optimizers that rebuild the
  // scene, --bones-by-name, are compared by skin only).
  const meshes = [];
  if (!opt.byName)
    for (const [node, g] of first.meshes) {
      const other = second.meshes.get(node);
      if (!other || other.meshes.length !== g.meshes.length) continue;
      meshes.push({ node, name: g.name, meshesA: g.meshes.map(prepare), meshesB: other.meshes.map(prepare), morphed: hasMorphs(g.meshes),
        max: -1, atTime: start, vertex: -1 });
    }
  for (const time of sorted) {
    play(first, clipA, opt.shift + time * opt.speed);
    // The first file's pose is skinned now; the second's joint matrices come after its own play.
    for (const s of skins) for (const m of s.meshesA) skin(m, (b) => m.mesh.skeleton.bones[b].matrixWorld, m.mesh.morphTargetInfluences);
    play(second, clipB, time);
    for (const s of skins) {
      let base = 0;
      s.meshesB.forEach((m, k) => {
        const a = s.meshesA[k];
        if (opt.byName) {
          const bones = a.mesh.skeleton.bones.map((bone) => {
            const o = second.byName.get(bone.name);
            if (!o) throw new Error(`joint '${bone.name}' has no node of that name (unique) in ${opt.files[1]}`);
            return o;
          });
          // the first file's own mesh, its morph weights as the second file plays them on the mesh's name
          const target = second.byName.get(a.mesh.name);
          const influences = target && target.morphTargetInfluences ? target.morphTargetInfluences : a.mesh.morphTargetInfluences;
          skin(m, (b) => bones[b].matrixWorld, influences);
        } else {
          skin(m, (b) => m.mesh.skeleton.bones[b].matrixWorld, m.mesh.morphTargetInfluences);
        }
        const n = Math.min(a.n, m.n);
        for (let i = 0; i < n; ++i) {
          const dx = a.out[3 * i] - m.out[3 * i], dy = a.out[3 * i + 1] - m.out[3 * i + 1], dz = a.out[3 * i + 2] - m.out[3 * i + 2];
          const d = Math.sqrt(dx * dx + dy * dy + dz * dz);
          const r = Math.max(Math.hypot(a.out[3 * i], a.out[3 * i + 1], a.out[3 * i + 2]), Math.hypot(m.out[3 * i], m.out[3 * i + 1], m.out[3 * i + 2]));
          if (r > s.extent) s.extent = r;
          if (d > s.max) s.max = d, s.atTime = time, s.vertex = base + i;
        }
        base += a.n;
      });
    }
    for (const g of meshes) {
      let base = 0;
      g.meshesA.forEach((a, k) => {
        const m = g.meshesB[k];
        place(a), place(m);
        const n = Math.min(a.n, m.n);
        for (let i = 0; i < n; ++i) {
          const d = Math.hypot(a.out[3 * i] - m.out[3 * i], a.out[3 * i + 1] - m.out[3 * i + 1], a.out[3 * i + 2] - m.out[3 * i + 2]);
          if (d > g.max) g.max = d, g.atTime = time, g.vertex = base + i;
        }
        base += a.n;
      });
    }
  }
  result.animations.push({ index: a, name: clipA.name, start, end, times: sorted.length, flips: { first: flips(clipA), second: flips(clipB) },
    skins: skins.map((s) => ({ skin: s.skin, name: s.name, maxDisplacement: Math.max(s.max, 0), atTime: s.atTime, vertex: s.vertex, extent: s.extent,
      diagonal: restDiagonal.skins.get(s.skin), morphed: hasMorphs(s.meshesA.map((m) => m.mesh)) })),
    meshes: meshes.map((g) => ({ node: g.node, name: g.name, maxDisplacement: Math.max(g.max, 0), atTime: g.atTime, vertex: g.vertex,
      diagonal: restDiagonal.meshes.get(g.node), morphed: g.morphed })) });
}
console.log(JSON.stringify(result, null, 1));
