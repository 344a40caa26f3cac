#!/usr/bin/env node
// The report against what three.js plays: runs gltf-retime on the skinned samples, generated rigs, (when
// built) the real-exporter corpus and the converter corpus (tests/converters/build.sh: assimp and Blender
// importers' glTF) at several option sets, and for every output compares the report's figures with the
// largest displacement play.mjs measures when three.js plays the source and the output (both through three's
// own loader and mixer: --source-as-three, the report's model, lib/src/measure/pose_player.hpp):
//   - per animation and skin: files[].animations[].skins[].maxDisplacement.value;
//   - per animation and node drawing a mesh without a skin (rigid meshes, morphed meshes): the node's entry of
//     files[].animations[].meshes[] (matched by `node`), its maxDisplacement.value; a skin or node the report
//     does not list counts as 0 (it says the animation does not move it).
// For each, with `three` what three.js shows and `diagonal` the rest bounding-box diagonal play.mjs measures:
//   report >= three * (1 - 1e-6) - 1e-9                (the report never states less than is played)
//   report <= 1.1 * three + 1e-6 * diagonal            (and not much more: the bound stays tight)
// play.mjs plays three's JavaScript in double precision, as the tool measures, from the same float32
// values of the files, so exact figures of the same motion differ by rounding in the order of operations
// (around 1e-15 relative); 1e-6 relative and 1e-9 units leave room for that and for the tool's search of
// the worst time ending within a hair of the maximum, while the effects this test is for (unnormalized
// rotations, filters' rounding, sampling between keys) are 1e-5 to 1e-1 of the figure. play.mjs samples at
// 240 Hz and every key time, so it can miss a little of a peak between its times that the report finds:
// the 10 % and the 1e-6 of the diagonal are that room.
// Also per output: the validator finds no error the input did not have and no decoded rotation track has a
// hemisphere flip.
// Cases listed in expected_failures.txt fail today for a known reason: they are run and printed as XFAIL;
// one that passes is an XPASS and fails the test, so that it is taken off the list.
// Usage (THREEJS_CASES=REGEX: only the cases whose key matches): run.mjs TOOL SAMPLES_DIR MAKE_RIGS MAKE_BIG_ANIMATION NODE_MODULES VALIDATOR_JS WORKDIR [CORPUS_DIR [CONVERTERS_DIR]]
import fs from 'node:fs';
import path from 'node:path';
import { spawnSync } from 'node:child_process';
import { fileURLToPath } from 'node:url';

const [tool, samples, makeRigs, makeBig, modules, validator, work, corpus, converters] = process.argv.slice(2);
if (!work) {
  console.error('usage: run.mjs TOOL SAMPLES_DIR MAKE_RIGS MAKE_BIG_ANIMATION NODE_MODULES VALIDATOR_JS WORKDIR [CORPUS_DIR [CONVERTERS_DIR]]');
  process.exit(2);
}
const here = path.dirname(fileURLToPath(import.meta.url));
fs.rmSync(work, { recursive: true, force: true });
fs.mkdirSync(work, { recursive: true });

function run(cmd, args, what) {
  const r = spawnSync(cmd, args, { encoding: 'utf8', maxBuffer: 1 << 28 });
  if (r.status !== 0) throw new Error(`${what}: exit ${r.status}\n${r.stderr}`);
  return r.stdout;
}

// Inputs: the skinned samples, the skinned benchmark rigs, an 8-joint chain, and two real exporters' files.
run(makeRigs, [work, '--skinned'], 'make_rigs');
run(makeBig, [path.join(work, 'leg8.glb'), '8', '10', '60', '16'], 'make_big_animation');
const inputs = [path.join(samples, 'arm.gltf'), path.join(samples, 'draco_arm.glb'), path.join(work, 'skinned_walk.glb'),
  path.join(work, 'skinned_quadruped.glb'), path.join(work, 'leg8.glb')];
function fromFolder(folder, what, names) {
  const found = [];
  for (const f of names) {
    const p = folder ? path.join(folder, f) : '';
    if (p && fs.existsSync(p)) found.push(p);
    else console.log(`note: ${f} is not in the ${what} (${folder || 'none given'}): left out`);
  }
  return found;
}
inputs.push(...fromFolder(corpus, 'corpus', ['blender_character.glb', 'three_arm.glb']));
// Morph-only props (an unskinned mesh whose weights are animated; Blender's also moves a camera and a light).
const morphInputs = fromFolder(corpus, 'corpus', ['blender_prop.glb', 'three_prop.glb']);
// The converter corpus' animated files with meshes: skins from FBX and DirectX, the 64 rigid boxes on "-Pivot"
// children from Collada (assimp's .glb; the .gltf twins hold the same data). The BVH takes (bones, no mesh), the
// still files and Blender's Collada import (its importer keeps the boxes but makes empty actions: no animation)
// draw nothing an animation moves; converter_corpus covers them.
const converterInputs = fromFolder(converters, 'converter corpus', ['assimp_animation_with_skeleton_fbx.glb', 'assimp_huesitos_fbx.glb',
  'assimp_anims_with_full_rotations_between_keys_dae.glb', 'assimp_BCN_Epileptic_x.glb', 'assimp_Testwuson_x.glb',
  'blender_fbx_animation_with_skeleton.glb', 'blender_fbx_huesitos.glb']);
// Option sets, and the time mapping play.mjs needs for each (source time = shift + output time * speed).
const optionSets = [
  { args: ['resample', '--fps', '30'] },
  { args: ['resample', '--fps', '30', '--reduce'] },
  { args: ['resample', '--fps', '30', '--reduce', '--quantize-rotations', '16'] },
  { args: ['resample', '--speed', '1', '--reduce', '--quantize-rotations', '16', '--drop-rest-channels'] },
  { args: ['convert', '--quantize-rotations', '8', '--rotation-tolerance', '1'] },
  { args: ['convert', '--vertex-tolerance', '0.1%'] },
  { args: ['resample', '--fps', '30', '--compress', 'meshopt'] },
  { args: ['resample', '--fps', '30', '--reduce', '--drop-rest-channels', '--compress', 'meshopt'] },
  { args: ['resample', '--speed', '1.5', '--fps', '30'], speed: 1.5 },
  { args: ['resample', '--fps', '30', '--repair'] },
];
// The converter files and the morph props get one set per option family (resample, --reduce,
// --quantize-rotations 16 and 8, --compress meshopt, --repair), not every combination above, to keep the run short.
const familySets = [
  { args: ['resample', '--fps', '30'] },
  { args: ['resample', '--fps', '30', '--reduce'] },
  { args: ['resample', '--fps', '30', '--quantize-rotations', '16'] },
  { args: ['convert', '--quantize-rotations', '8', '--rotation-tolerance', '1'] },
  { args: ['convert', '--compress', 'meshopt'] },
  { args: ['resample', '--fps', '30', '--reduce', '--compress', 'meshopt'] },
  { args: ['resample', '--fps', '30', '--repair'] },
  { args: ['convert', '--reduce', '--repair'] },
];
const cases = [];
for (const input of inputs) for (const set of optionSets) cases.push({ input, set });
for (const input of [...morphInputs, ...converterInputs]) for (const set of familySets) cases.push({ input, set });
// Compaction's own figure (files[].animations[].compactionVertexDeviation[].value, per skin: how far the output
// strays from the unreduced one, which --vertex-tolerance gates) is held to the same bounds where the unreduced
// output plays as the source does: `convert` of a generated rig (unit float keys, no resampling), compressed at a
// vertex tolerance near gltfpack -cc's played error (the walk at 0.027 % played 1.009 of it while the figure said
// 0.993: the check played the filtered keys copied at key times, where three.js normalizes them).
const compactionSet = { args: ['convert', '--reduce', '--compress', 'meshopt', '--vertex-tolerance', '0.027%'], compaction: true };
for (const input of inputs.filter((f) => /^(skinned_walk|skinned_quadruped|leg8)\.glb$/.test(path.basename(f))))
  for (const tolerance of ['0.02%', '0.027%', '0.05%'])
    cases.push({ input, set: { ...compactionSet, args: [...compactionSet.args.slice(0, -1), tolerance] } });

// THREEJS_CASES=REGEX runs only the cases whose "input command options" key it matches (by hand, to look at a few).
const only = process.env.THREEJS_CASES ? new RegExp(process.env.THREEJS_CASES) : null;
if (only) cases.splice(0, cases.length, ...cases.filter(({ input, set }) => only.test(`${path.basename(input)} ${set.args.join(' ')}`)));

const expected = new Map();  // "input options" -> reason
for (const line of fs.readFileSync(path.join(here, 'expected_failures.txt'), 'utf8').split('\n')) {
  const t = line.replace(/#.*/, '').trim();
  if (!t) continue;
  const [key, reason] = t.split('|').map((x) => x.trim());
  expected.set(key, reason || '');
}

// The validator's error codes per file, all files in one run: {file: {errors: {code: n}, warnings}}.
function validatorCodes(files) {
  const v = spawnSync('node', [validator, '--json', ...files], { encoding: 'utf8', maxBuffer: 1 << 26 });
  if (v.status !== 0 && v.status !== 1) throw new Error(`validator: exit ${v.status}\n${v.stderr}`);
  return JSON.parse(v.stdout);
}
const inputCodes = validatorCodes([...new Set(cases.map((c) => c.input))]);

// One figure: the report's against three's, both bounds checked.
function compare(what, rep, three, diagonal, figures, problems, extra) {
  const low = rep >= three * (1 - 1e-6) - 1e-9, high = rep <= 1.1 * three + 1e-6 * diagonal;
  figures.push({ what, rep, three, diagonal, ok: low && high, ...extra });
  if (!low) problems.push(`${what}: report ${rep} < three.js ${three} (at ${extra.atTime.toFixed(6)} s, vertex ${extra.vertex})`);
  if (!high) problems.push(`${what}: report ${rep} > 1.1 x three.js ${three} + 1e-6 x diagonal ${diagonal} (three's worst at ${extra.atTime.toFixed(6)} s)`);
}

const rows = [], outputs = [];
let passed = 0, failed = 0, xfail = 0, xpass = 0;
const seen = new Set();
let n = 0;
for (const { input, set } of cases) {
  const [command, ...options] = set.args;
  const key = `${path.basename(input)} ${command} ${options.join(' ')}`;
  seen.add(key);
  const out = path.join(work, `out${n}.glb`), report = path.join(work, `r${n}.json`);
  ++n;
  const problems = [];
  const figures = [];
  let made = false;
  try {
    run(tool, [command, input, '-o', out, ...options, '--report', report, '-q'], `gltf-retime ${key}`);
    made = true;
    const r = JSON.parse(fs.readFileSync(report, 'utf8')).files[0];
    const played = JSON.parse(run('node', [path.join(here, 'play.mjs'), '--modules', modules, input, out, '--speed', String(set.speed || 1),
      '--shift', String(set.shift || 0), '--source-as-three'], `play.mjs ${key}`));
    for (const a of played.animations) {
      if (a.flips.second) problems.push(`animation ${a.index}: ${a.flips.second} hemisphere flips in the decoded output`);
      const ra = r.animations.find((x) => x.index === a.index);
      for (const s of a.skins) {
        // the report lists a skin once per mesh node that draws with it; play.mjs measures the skin's meshes together
        const rs = ra && ra.skins ? ra.skins.filter((x) => x.skin === s.skin) : [];
        compare(`animation ${a.index} skin ${s.skin}${s.morphed ? ' (morphed)' : ''}`, Math.max(0, ...rs.map((x) => x.maxDisplacement.value)), s.maxDisplacement, s.diagonal,
          figures, problems, { anim: a.index, kind: 'skin', id: s.skin, atTime: s.atTime, vertex: s.vertex });
        if (set.compaction) {
          const rc = ra && ra.compactionVertexDeviation ? ra.compactionVertexDeviation.filter((x) => x.skin === s.skin) : [];
          if (!rc.length) problems.push(`animation ${a.index} skin ${s.skin}: no compactionVertexDeviation in the report`);
          else compare(`animation ${a.index} skin ${s.skin} compaction`, Math.max(...rc.map((x) => x.value)), s.maxDisplacement, s.diagonal,
            figures, problems, { anim: a.index, kind: 'compaction', id: s.skin, atTime: s.atTime, vertex: s.vertex });
        }
      }
      for (const m of a.meshes) {
        const rm = ra && ra.meshes ? ra.meshes.find((x) => x.node === m.node) : undefined;
        compare(`animation ${a.index} mesh node ${m.node}${m.morphed ? ' (morphed)' : ''}`, rm ? rm.maxDisplacement.value : 0, m.maxDisplacement, m.diagonal,
          figures, problems, { anim: a.index, kind: m.morphed ? 'morph' : 'mesh', id: m.node, atTime: m.atTime, vertex: m.vertex });
      }
    }
  } catch (e) {
    problems.push(String(e.message || e).split('\n').slice(0, 3).join(' '));
  }
  if (made) outputs.push({ out, input, problems });
  rows.push({ key, figures, problems });
}

// Every output through the validator at once: no error code its input did not have.
if (outputs.length) {
  const codes = validatorCodes(outputs.map((o) => o.out));
  for (const o of outputs) {
    const had = inputCodes[o.input].errors, got = codes[o.out].errors;
    const added = Object.keys(got).filter((c) => !(c in had)).sort();
    if (added.length) o.problems.push(`validator errors the input did not have: ${added.map((c) => `${c} x${got[c]}`).join(', ')}`);
  }
}
for (const row of rows) {
  const isExpected = expected.has(row.key);
  row.status = row.problems.length ? (isExpected ? 'XFAIL' : 'FAIL') : isExpected ? 'XPASS' : 'ok';
  row.reason = expected.get(row.key);
  if (row.status === 'ok') ++passed;
  else if (row.status === 'XFAIL') ++xfail;
  else if (row.status === 'XPASS') ++xpass;
  else ++failed;
}
for (const key of expected.keys()) if (!seen.has(key) && !only) console.log(`note: expected_failures.txt lists '${key}', which is no case`);

const fmt = (x) => x.toPrecision(6);
console.log('report vs three.js, largest vertex displacement per animation and skin or mesh node (scene units)');
console.log(['status', 'input and options', 'anim', 'kind', 'skin/node', 'report', 'three.js', 'report/three'].join(' | '));
for (const row of rows) {
  if (!row.figures.length) console.log(`${row.status} | ${row.key} | - | - | - | - | - | -`);
  // every skin; of the mesh nodes (64 in the Collada boxes) each animation's largest and the first 3 out of bounds
  const largest = new Map();
  for (const f of row.figures)
    if ((f.kind === 'mesh' || f.kind === 'morph') && (!largest.has(f.anim) || f.three > largest.get(f.anim).three)) largest.set(f.anim, f);
  let hiddenOk = 0, hiddenOut = 0, shownOut = 0;
  for (const f of row.figures) {
    if ((f.kind === 'mesh' || f.kind === 'morph') && largest.get(f.anim) !== f) {
      if (f.ok) {
        ++hiddenOk;
        continue;
      }
      if (++shownOut > 3) {
        ++hiddenOut;
        continue;
      }
    }
    console.log(`${row.status}${f.ok ? '' : '*'} | ${row.key} | ${f.anim} | ${f.kind} | ${f.id} | ${fmt(f.rep)} | ${fmt(f.three)} | ${f.three > 0 ? (f.rep / f.three).toFixed(6) : '-'}`);
  }
  if (hiddenOk || hiddenOut) console.log(`${row.status} | ${row.key} | (${hiddenOk} more mesh nodes within bounds, ${hiddenOut} more out of bounds)`);
}
for (const row of rows) {
  if (row.status === 'ok') continue;
  console.log(`\n${row.status}: ${row.key}${row.reason ? ` (expected: ${row.reason})` : ''}`);
  for (const p of row.problems.slice(0, 6)) console.log(`  ${p}`);
  if (row.problems.length > 6) console.log(`  ... and ${row.problems.length - 6} more`);
  if (row.status === 'XPASS') console.log('  passes now: take it off tests/threejs/expected_failures.txt');
}
console.log(`\n(* marks a figure out of bounds: the report below three.js, or above 1.1 x three.js + 1e-6 x diagonal)`);
console.log(`${xfail} expected failures, ${xpass} unexpected passes`);
console.log(`${passed} passed, ${failed + xpass} failed`);
process.exit(failed + xpass ? 1 : 0);
