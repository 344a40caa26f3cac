#!/usr/bin/env node
// The report against what three.js plays: runs gltf-retime on the skinned samples, generated rigs and (when
// built) the real-exporter corpus at several option sets, and for every output compares each animation's
// per-skin vertex maximum in the --report JSON (files[].animations[].skins[].maxDisplacement.value) with
// the largest displacement play.mjs measures when three.js plays the source and the output (both through
// three's own loader and mixer: --source-as-three, the report's model, PoseModel::Played). The report
// must not be below it:
//   three <= report * (1 + 1e-6) + 1e-9
// play.mjs plays three's JavaScript in double precision, as the tool measures, from the same float32
// values of the files, so exact figures of the same motion differ by rounding in the order of operations
// (around 1e-15 relative); 1e-6 relative and 1e-9 units leave room for that and for the tool's search of
// the worst time ending within a hair of the maximum, while the effects this test is for (unnormalized
// rotations, filters' rounding, sampling between keys) are 1e-5 to 1e-1 of the figure.
// Also per output: the validator finds no error and no decoded rotation track has a hemisphere flip.
// Cases listed in expected_failures.txt fail today for a known reason: they are run and printed as XFAIL;
// one that passes is an XPASS and fails the test, so that it is taken off the list.
// Usage: run.mjs TOOL SAMPLES_DIR MAKE_RIGS MAKE_BIG_ANIMATION NODE_MODULES VALIDATOR_JS WORKDIR [CORPUS_DIR]
import fs from 'node:fs';
import path from 'node:path';
import { spawnSync } from 'node:child_process';
import { fileURLToPath } from 'node:url';

const [tool, samples, makeRigs, makeBig, modules, validator, work, corpus] = process.argv.slice(2);
if (!work) {
  console.error('usage: run.mjs TOOL SAMPLES_DIR MAKE_RIGS MAKE_BIG_ANIMATION NODE_MODULES VALIDATOR_JS WORKDIR [CORPUS_DIR]');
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
for (const f of ['blender_character.glb', 'three_arm.glb']) {
  const p = corpus ? path.join(corpus, f) : '';
  if (p && fs.existsSync(p)) inputs.push(p);
  else console.log(`note: ${f} is not in the corpus (${corpus || 'no corpus given'}): left out`);
}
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
];

const expected = new Map();  // "input options" -> reason
for (const line of fs.readFileSync(path.join(here, 'expected_failures.txt'), 'utf8').split('\n')) {
  const t = line.replace(/#.*/, '').trim();
  if (!t) continue;
  const [key, reason] = t.split('|').map((x) => x.trim());
  expected.set(key, reason || '');
}

const rows = [], outputs = [];
let passed = 0, failed = 0, xfail = 0, xpass = 0;
const seen = new Set();
let n = 0;
for (const input of inputs) {
  for (const set of optionSets) {
    const [command, ...options] = set.args;
    const key = `${path.basename(input)} ${command} ${options.join(' ')}`;
    seen.add(key);
    const out = path.join(work, `out${n}.glb`), report = path.join(work, `r${n}.json`);
    ++n;
    const problems = [];
    const figures = [];
    try {
      run(tool, [command, input, '-o', out, ...options, '--report', report, '-q'], `gltf-retime ${key}`);
      outputs.push(out);
      const r = JSON.parse(fs.readFileSync(report, 'utf8')).files[0];
      const played = JSON.parse(run('node', [path.join(here, 'play.mjs'), '--modules', modules, input, out, '--speed', String(set.speed || 1),
        '--shift', String(set.shift || 0), '--source-as-three'], `play.mjs ${key}`));
      for (const a of played.animations) {
        if (a.flips.second) problems.push(`animation ${a.index}: ${a.flips.second} hemisphere flips in the decoded output`);
        const ra = r.animations.find((x) => x.index === a.index);
        for (const s of a.skins) {
          const rs = ra && ra.skins ? ra.skins.find((x) => x.skin === s.skin) : undefined;
          // an animation that moves no joint of the skin has no entry: 0
          const rep = rs ? rs.maxDisplacement.value : 0, three = s.maxDisplacement;
          const ok = three <= rep * (1 + 1e-6) + 1e-9;
          figures.push({ anim: a.index, skin: s.skin, rep, three, ok, atTime: s.atTime, vertex: s.vertex });
          if (!ok) problems.push(`animation ${a.index} skin ${s.skin}: report ${rep} < three.js ${three} (at ${s.atTime.toFixed(6)} s, vertex ${s.vertex})`);
        }
      }
    } catch (e) {
      problems.push(String(e.message || e).split('\n').slice(0, 3).join(' '));
    }
    const isExpected = expected.has(key);
    const status = problems.length ? (isExpected ? 'XFAIL' : 'FAIL') : isExpected ? 'XPASS' : 'ok';
    if (status === 'ok') ++passed;
    else if (status === 'XFAIL') ++xfail;
    else if (status === 'XPASS') ++xpass;
    else ++failed;
    rows.push({ key, status, figures, problems, reason: expected.get(key) });
  }
}
for (const key of expected.keys()) if (!seen.has(key)) console.log(`note: expected_failures.txt lists '${key}', which is no case`);

// Every output through the validator at once.
if (outputs.length) {
  const v = spawnSync('node', [validator, ...outputs], { encoding: 'utf8', maxBuffer: 1 << 26 });
  if (v.status !== 0) {
    console.log(v.stdout + v.stderr);
    console.log('FAIL: the validator found errors in outputs above');
    ++failed;
  }
}

const fmt = (x) => x.toPrecision(6);
console.log('report vs three.js, largest vertex displacement per animation and skin (scene units)');
console.log(['status', 'input and options', 'anim', 'skin', 'report', 'three.js', 'three/report'].join(' | '));
for (const row of rows) {
  if (!row.figures.length) console.log(`${row.status} | ${row.key} | - | - | - | - | -`);
  for (const f of row.figures)
    console.log(`${row.status}${f.ok ? '' : '*'} | ${row.key} | ${f.anim} | ${f.skin} | ${fmt(f.rep)} | ${fmt(f.three)} | ${(f.three / f.rep).toFixed(6)}`);
}
for (const row of rows) {
  if (row.status === 'ok') continue;
  console.log(`\n${row.status}: ${row.key}${row.reason ? ` (expected: ${row.reason})` : ''}`);
  for (const p of row.problems) console.log(`  ${p}`);
  if (row.status === 'XPASS') console.log('  passes now: take it off tests/threejs/expected_failures.txt');
}
console.log(`\n(* marks a figure where three.js plays more than the report says)`);
console.log(`${xfail} expected failures, ${xpass} unexpected passes`);
console.log(`${passed} passed, ${failed + xpass} failed`);
process.exit(failed + xpass ? 1 : 0);
