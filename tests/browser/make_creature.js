#!/usr/bin/env node
// Writes a test asset shaped like a small rigged character from an exporter (OUT.gltf + OUT.bin, about
// 165 KB): a 1,536-vertex skinned tube on a 24-joint chain, three clips at 24 fps (3.4 s, 0.7 s, 1.16 s)
// rotating every joint, moving the root and scaling it, and a morphing prop with a weights channel, so
// every channel kind is there. Usage: make_creature.js OUT_DIR NAME
'use strict';
const fs = require('fs');
const path = require('path');

const [outDir, name] = process.argv.slice(2);
if (!outDir || !name) {
  console.error('usage: make_creature.js OUT_DIR NAME');
  process.exit(2);
}
const chunks = [];
let length = 0;
const views = [], accessors = [];
function view(typed, target) {
  while (length % 4) chunks.push(Buffer.alloc(1)), ++length;
  const bytes = Buffer.from(typed.buffer, typed.byteOffset, typed.byteLength);
  views.push(Object.assign({ buffer: 0, byteOffset: length, byteLength: bytes.length }, target ? { target } : {}));
  chunks.push(bytes);
  length += bytes.length;
  return views.length - 1;
}
function accessor(typed, componentType, type, count, extra = {}) {
  accessors.push(Object.assign({ bufferView: view(typed, extra.target), componentType, count, type }, extra.minMax || {}, extra.normalized ? { normalized: true } : {}));
  delete accessors[accessors.length - 1].target;
  return accessors.length - 1;
}
function minMax(values, width) {
  const min = new Array(width).fill(Infinity), max = new Array(width).fill(-Infinity);
  for (let i = 0; i < values.length; ++i) min[i % width] = Math.min(min[i % width], values[i]), max[i % width] = Math.max(max[i % width], values[i]);
  return { min: min.map(Math.fround), max: max.map(Math.fround) };
}

// The tube: 24 rings of 64 vertices, ring r at height r * 0.1, weighted to the two nearest joints.
const joints = 24, rings = 24, around = 64, spacing = 0.1, radius = 0.12;
const n = rings * around;
const pos = new Float32Array(n * 3), nor = new Float32Array(n * 3), uv = new Float32Array(n * 2);
const jnt = new Uint8Array(n * 4), wgt = new Float32Array(n * 4);
for (let r = 0; r < rings; ++r) {
  for (let k = 0; k < around; ++k) {
    const i = r * around + k, a = (2 * Math.PI * k) / around, y = (r + 0.5) * spacing * (joints / rings);
    pos.set([radius * Math.cos(a) * (1 - 0.3 * r / rings), y, radius * Math.sin(a) * (1 - 0.3 * r / rings)], i * 3);
    nor.set([Math.cos(a), 0, Math.sin(a)], i * 3);
    uv.set([k / around, r / rings], i * 2);
    const j = Math.min(joints - 1, Math.floor(y / spacing)), f = y / spacing - j;
    const next = Math.min(joints - 1, j + 1);
    jnt.set([j, next, 0, 0], i * 4);
    wgt.set(next === j ? [1, 0, 0, 0] : [1 - 0.5 * f, 0.5 * f, 0, 0], i * 4);
  }
}
const idx = [];
for (let r = 0; r + 1 < rings; ++r)
  for (let k = 0; k < around; ++k) {
    const a = r * around + k, b = r * around + ((k + 1) % around), c = a + around, d = b + around;
    idx.push(a, c, b, b, c, d);
  }
const indices = new Uint16Array(idx);
const ibm = new Float32Array(joints * 16);
for (let j = 0; j < joints; ++j) ibm.set([1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, -j * spacing, 0, 1], j * 16);

const mesh = {
  primitives: [{
    attributes: {
      POSITION: accessor(pos, 5126, 'VEC3', n, { minMax: minMax(pos, 3), target: 34962 }),
      NORMAL: accessor(nor, 5126, 'VEC3', n, { target: 34962 }),
      TEXCOORD_0: accessor(uv, 5126, 'VEC2', n, { target: 34962 }),
      JOINTS_0: accessor(jnt, 5121, 'VEC4', n, { target: 34962 }),
      WEIGHTS_0: accessor(wgt, 5126, 'VEC4', n, { target: 34962 }),
    },
    indices: accessor(indices, 5123, 'SCALAR', indices.length, { target: 34963 }),
    material: 0,
  }],
};
// The prop: a quad with two morph targets.
const quad = new Float32Array([-0.2, 0, 0, 0.2, 0, 0, 0.2, 0.3, 0, -0.2, 0.3, 0]);
const up = new Float32Array([0, 0, 0, 0, 0, 0, 0, 0.2, 0, 0, 0.2, 0]), wide = new Float32Array([-0.1, 0, 0, 0.1, 0, 0, 0.1, 0, 0, -0.1, 0, 0]);
const propMesh = {
  primitives: [{
    attributes: { POSITION: accessor(quad, 5126, 'VEC3', 4, { minMax: minMax(quad, 3) }) },
    indices: accessor(new Uint16Array([0, 1, 2, 0, 2, 3]), 5123, 'SCALAR', 6),
    targets: [{ POSITION: accessor(up, 5126, 'VEC3', 4, { minMax: minMax(up, 3) }) }, { POSITION: accessor(wide, 5126, 'VEC3', 4, { minMax: minMax(wide, 3) })}],
  }],
  weights: [0, 0],
};

// Nodes: 0 the skinned mesh, 1 the prop, 2.. the joint chain.
const nodes = [{ name: 'body', mesh: 0, skin: 0 }, { name: 'prop', mesh: 1, translation: [0.6, 0.5, 0] }];
for (let j = 0; j < joints; ++j) {
  const node = { name: `bone${j}`, translation: [0, j ? spacing : 0, 0] };
  if (j + 1 < joints) node.children = [nodes.length + 1];
  nodes.push(node);
}
const jointNodes = Array.from({ length: joints }, (_, j) => 2 + j);

function quat(axis, angle) {
  const s = Math.sin(angle / 2);
  return [axis[0] * s, axis[1] * s, axis[2] * s, Math.cos(angle / 2)];
}
const animations = [];
for (const [clipName, seconds, swing, frequency] of [['Survey', 3.4, 0.5, 0.6], ['Walk', 0.7, 0.35, 1 / 0.7], ['Run', 1.16, 0.6, 1 / 1.16]]) {
  const keys = Math.round(seconds * 24) + 1;
  const times = new Float32Array(keys);
  for (let k = 0; k < keys; ++k) times[k] = k / 24;
  const input = accessor(times, 5126, 'SCALAR', keys, { minMax: { min: [0], max: [Math.fround(times[keys - 1])] } });
  const samplers = [], channels = [];
  const add = (node, pathName, values, type, count = keys) => {
    samplers.push({ input, output: accessor(values, 5126, type, count), interpolation: 'LINEAR' });
    channels.push({ sampler: samplers.length - 1, target: { node, path: pathName } });
  };
  for (let j = 0; j < joints; ++j) {
    const v = new Float32Array(keys * 4), axis = j % 2 ? [1, 0, 0] : [0, 0, 1];
    for (let k = 0; k < keys; ++k) v.set(quat(axis, swing * Math.sin(2 * Math.PI * frequency * times[k] + j * 0.45) * (1 + 0.02 * j)), k * 4);
    add(jointNodes[j], 'rotation', v, 'VEC4');
  }
  const t = new Float32Array(keys * 3), sc = new Float32Array(keys * 3), w = new Float32Array(keys * 2);
  for (let k = 0; k < keys; ++k) {
    const p = 2 * Math.PI * frequency * times[k];
    t.set([0.05 * Math.sin(p), 0.03 * Math.abs(Math.sin(p)), 0], k * 3);
    sc.set([1 + 0.1 * Math.sin(p), 1 + 0.1 * Math.sin(p), 1], k * 3);
    w.set([0.5 + 0.5 * Math.sin(p), 0.5 - 0.5 * Math.cos(p)], k * 2);
  }
  add(jointNodes[0], 'translation', t, 'VEC3');
  add(1, 'scale', sc, 'VEC3');
  add(1, 'weights', w, 'SCALAR', keys * 2);
  animations.push({ name: clipName, channels, samplers });
}

const skin = { name: 'creature', joints: jointNodes, inverseBindMatrices: accessor(ibm, 5126, 'MAT4', joints), skeleton: jointNodes[0] };
const bin = Buffer.concat(chunks);
const gltf = {
  asset: { version: '2.0', generator: 'gltf-retime tests/browser/make_creature.js' },
  scene: 0,
  scenes: [{ nodes: [0, 1, 2] }],
  nodes,
  meshes: [mesh, propMesh],
  materials: [{ name: 'fur', pbrMetallicRoughness: { baseColorFactor: [0.85, 0.45, 0.2, 1], roughnessFactor: 0.8, metallicFactor: 0 } }],
  skins: [skin],
  animations,
  accessors,
  bufferViews: views,
  buffers: [{ uri: name + '.bin', byteLength: bin.length }],
};
fs.mkdirSync(outDir, { recursive: true });
fs.writeFileSync(path.join(outDir, name + '.bin'), bin);
fs.writeFileSync(path.join(outDir, name + '.gltf'), JSON.stringify(gltf));
