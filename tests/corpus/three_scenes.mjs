// Builds small animated scenes with three.js and writes them with its GLTFExporter, in node.
// Usage: node three_scenes.mjs OUTDIR
import fs from 'node:fs';
import path from 'node:path';
import * as THREE from 'three';
import { GLTFExporter } from 'three/examples/jsm/exporters/GLTFExporter.js';

// GLTFExporter turns its buffers into files through the browser's FileReader; node has Blob but not
// FileReader, so a minimal one reads a Blob the two ways the exporter asks.
globalThis.FileReader = class {
  readAsArrayBuffer(blob) { blob.arrayBuffer().then((b) => { this.result = b; this.onloadend?.(); }); }
  readAsDataURL(blob) {
    blob.arrayBuffer().then((b) => {
      this.result = `data:${blob.type || 'application/octet-stream'};base64,` + Buffer.from(b).toString('base64');
      this.onloadend?.();
    });
  }
};

const out = process.argv[2];
fs.mkdirSync(out, { recursive: true });

function frames(fps, seconds) {
  const t = [];
  for (let k = 0; k <= Math.round(fps * seconds); ++k) t.push(k / fps);
  return t;
}

// A two-bone arm skinned to a box strip, with a morph target, two clips at 30 fps.
function skinnedArm() {
  const geometry = new THREE.BoxGeometry(0.2, 2, 0.2, 1, 8, 1);
  geometry.translate(0, 1, 0);
  const pos = geometry.attributes.position;
  const joints = [], weights = [], bump = [];
  for (let i = 0; i < pos.count; ++i) {
    const y = pos.getY(i);
    const w = Math.min(1, Math.max(0, (y - 0.8) / 0.4));
    joints.push(0, 1, 0, 0);
    weights.push(1 - w, w, 0, 0);
    bump.push(pos.getX(i) * 0.5, 0, pos.getZ(i) * 0.5);
  }
  geometry.setAttribute('skinIndex', new THREE.Uint16BufferAttribute(joints, 4));
  geometry.setAttribute('skinWeight', new THREE.Float32BufferAttribute(weights, 4));
  geometry.morphAttributes.position = [new THREE.Float32BufferAttribute(bump, 3)];
  const material = new THREE.MeshStandardMaterial({ color: 0x8899aa });
  const mesh = new THREE.SkinnedMesh(geometry, material);
  mesh.name = 'Arm';
  mesh.morphTargetInfluences = [0];
  const shoulder = new THREE.Bone(); shoulder.name = 'shoulder';
  const elbow = new THREE.Bone(); elbow.name = 'elbow'; elbow.position.y = 1;
  shoulder.add(elbow);
  mesh.add(shoulder);
  mesh.bind(new THREE.Skeleton([shoulder, elbow]));

  const t = frames(30, 2);
  const q = [], e = [], p = [], m = [];
  for (const time of t) {
    const a = Math.sin(time * Math.PI);
    q.push(...new THREE.Quaternion().setFromEuler(new THREE.Euler(0, 0, 0.6 * a)).toArray());
    e.push(...new THREE.Quaternion().setFromEuler(new THREE.Euler(1.2 * a * a, 0, 0)).toArray());
    p.push(0, 0.05 * a, 0);
    m.push(0.5 - 0.5 * Math.cos(time * Math.PI));
  }
  const swing = new THREE.AnimationClip('swing', -1, [
    new THREE.QuaternionKeyframeTrack('shoulder.quaternion', t, q),
    new THREE.QuaternionKeyframeTrack('elbow.quaternion', t, e),
    new THREE.VectorKeyframeTrack('shoulder.position', t, p),
    new THREE.NumberKeyframeTrack('Arm.morphTargetInfluences[0]', t, m),
  ]);
  const tw = frames(30, 1);
  const flex = new THREE.AnimationClip('flex', -1, [
    new THREE.QuaternionKeyframeTrack('elbow.quaternion', [0, 0.5, 1],
      [0, 0, 0, 1, ...new THREE.Quaternion().setFromEuler(new THREE.Euler(1.5, 0, 0)).toArray(), 0, 0, 0, 1]),
    new THREE.VectorKeyframeTrack('shoulder.scale', tw, tw.flatMap((x) => [1, 1 + 0.1 * Math.sin(x * 6), 1])),
  ]);
  const scene = new THREE.Scene();
  scene.add(mesh);
  return { scene, animations: [swing, flex] };
}

// A morph-only prop and a node whose rotation steps (STEP interpolation), at 25 fps.
function prop() {
  const geometry = new THREE.SphereGeometry(0.5, 8, 6);
  const pos = geometry.attributes.position;
  const flat = [], wide = [];
  for (let i = 0; i < pos.count; ++i) {
    flat.push(0, -0.5 * pos.getY(i), 0);
    wide.push(0.3 * pos.getX(i), 0, 0.3 * pos.getZ(i));
  }
  geometry.morphAttributes.position = [new THREE.Float32BufferAttribute(flat, 3), new THREE.Float32BufferAttribute(wide, 3)];
  const ball = new THREE.Mesh(geometry, new THREE.MeshStandardMaterial());
  ball.name = 'Ball';
  ball.morphTargetInfluences = [0, 0];
  const dial = new THREE.Object3D(); dial.name = 'Dial';
  const scene = new THREE.Scene();
  scene.add(ball, dial);
  const t = frames(25, 1.6);
  const w = t.flatMap((x) => [Math.abs(Math.sin(x * 4)), 0.5 + 0.5 * Math.sin(x * 2)]);
  const steps = [0, 0.4, 0.8, 1.2];
  const sq = steps.flatMap((x) => new THREE.Quaternion().setFromEuler(new THREE.Euler(0, x * 2, 0)).toArray());
  const clip = new THREE.AnimationClip('bounce', -1, [
    new THREE.NumberKeyframeTrack('Ball.morphTargetInfluences', t, w),
    new THREE.QuaternionKeyframeTrack('Dial.quaternion', steps, sq, THREE.InterpolateDiscrete),
  ]);
  return { scene, animations: [clip] };
}

async function write(name, { scene, animations }, binary) {
  const exporter = new GLTFExporter();
  const result = await exporter.parseAsync(scene, { binary, animations });
  const file = path.join(out, name);
  if (binary) fs.writeFileSync(file, Buffer.from(result));
  else fs.writeFileSync(file, JSON.stringify(result));
}

await write('three_arm.glb', skinnedArm(), true);
await write('three_arm.gltf', skinnedArm(), false);
await write('three_prop.glb', prop(), true);
