#!/usr/bin/env node
// Opens what gltf-retime writes for people in headless Chromium and checks it as a person would see it:
// the report page (verdict first, every channel kind drawn, labels inside their panels, sizes within
// budget, the failed-gate page, a batch's index) and the preview player (it draws, it moves with the
// scrubber, its per-frame vertex deviation agrees with the report). Usage: pages.js TOOL SAMPLES WORK
'use strict';
const fs = require('fs');
const path = require('path');
const { execFileSync, spawnSync } = require('child_process');
const puppeteer = require('./node_modules/puppeteer-core');

const [tool, samples, work] = process.argv.slice(2);
let passed = 0, failed = 0;
function check(ok, what, detail = '') {
  if (ok) ++passed;
  else ++failed, console.log(`FAIL: ${what}${detail ? ': ' + detail : ''}`);
}
function run(args, expectCode = 0) {
  const r = spawnSync(tool, args, { encoding: 'utf8' });
  check(r.status === expectCode, `gltf-retime ${args.join(' ')} exits ${expectCode}`, `got ${r.status}: ${r.stderr}`);
  return r;
}
function pngStats(file) {
  const out = execFileSync('node', [path.join(__dirname, 'png_stats.js'), file], { encoding: 'utf8' });
  const m = /pixels=(\d+) nonWhite=(\d+) distinctColours=(\d+)/.exec(out);
  return { pixels: +m[1], nonWhite: +m[2], colours: +m[3] };
}

// samples/arm.gltf with its mesh in centimetres (POSITION x 100) under a x0.01 skin (each inverse bind
// matrix scaling by 0.01 first): the same skinned rest pose as the arm, a stored box 100 times larger.
function centimetreArm(samples, dir) {
  const json = JSON.parse(fs.readFileSync(path.join(samples, 'arm.gltf'), 'utf8'));
  const bin = new Uint8Array(fs.readFileSync(path.join(samples, 'arm.bin')));  // its own buffer: floats aligned
  const floats = (accessor) => {
    const a = json.accessors[accessor], v = json.bufferViews[a.bufferView];
    return new Float32Array(bin.buffer, bin.byteOffset + (v.byteOffset || 0) + (a.byteOffset || 0), a.count * (a.type === 'MAT4' ? 16 : 3));
  };
  const position = json.meshes[0].primitives[0].attributes.POSITION;
  const p = floats(position);
  for (let i = 0; i < p.length; ++i) p[i] *= 100;
  json.accessors[position].min = json.accessors[position].min.map((v) => Math.fround(v * 100));
  json.accessors[position].max = json.accessors[position].max.map((v) => Math.fround(v * 100));
  const m = floats(json.skins[0].inverseBindMatrices);
  for (let j = 0; j < m.length; j += 16) for (let e = 0; e < 12; ++e) m[j + e] *= 0.01;  // columns 0-2
  json.buffers[0].uri = 'arm_cm.bin';
  fs.mkdirSync(dir, { recursive: true });
  fs.writeFileSync(path.join(dir, 'arm_cm.bin'), Buffer.from(bin.buffer));
  for (const image of json.images || []) if (image.uri) fs.copyFileSync(path.join(samples, image.uri), path.join(dir, image.uri));
  fs.writeFileSync(path.join(dir, 'arm_cm.gltf'), JSON.stringify(json));
  return path.join(dir, 'arm_cm.gltf');
}

async function open(browser, file, width = 1200) {
  const page = await browser.newPage();
  const problems = [];
  page.on('pageerror', (e) => problems.push('page error: ' + e.message));
  page.on('console', (m) => { if (m.type() === 'error') problems.push('console error: ' + m.text()); });
  page.on('requestfailed', (r) => problems.push('request failed: ' + r.url()));
  page.on('request', (r) => { if (!r.url().startsWith('file:') && !r.url().startsWith('data:') && !r.url().startsWith('blob:')) problems.push('network request: ' + r.url()); });
  await page.setViewport({ width, height: 900 });
  await page.goto('file://' + file, { waitUntil: 'load' });
  return { page, problems };
}

// The report page of one file: the answer first, every kind drawn, nothing cut, within its budget.
async function reportPage(browser, file, { kinds, budget, expectVerdict }) {
  const { page, problems } = await open(browser, file);
  const facts = await page.evaluate(() => {
    const verdict = document.querySelector('#verdict');
    const firstPanel = document.querySelector('svg.panel');
    const worstLink = document.querySelector('table.worst a.channel-link');
    const before = (a, b) => !!(a && b && a.compareDocumentPosition(b) & Node.DOCUMENT_POSITION_FOLLOWING);
    const summaries = [...document.querySelectorAll('details.channel > summary')].map((s) => s.textContent);
    // every text of every panel inside its viewBox (nothing cut at the edges)
    const cut = [];
    for (const svg of document.querySelectorAll('svg.panel')) {
      const vb = svg.viewBox.baseVal;
      for (const t of svg.querySelectorAll('text')) {
        const b = t.getBBox();
        const m = t.transform.baseVal.length ? null : b;
        if (m && (m.x < -0.5 || m.x + m.width > vb.width + 0.5 || m.y < -0.5 || m.y + m.height > vb.height + 0.5)) cut.push(t.textContent);
      }
    }
    // y tick labels of the first open panel: 1, 2 or 5 times a power of ten apart
    const ticks = [];
    const open = document.querySelector('details.channel[open] svg.panel');
    if (open) for (const t of open.querySelectorAll('g[text-anchor="end"]')[0].querySelectorAll('text')) ticks.push(parseFloat(t.textContent));
    const panel = open ? open.getBoundingClientRect().width : 0;
    return {
      verdictText: verdict ? verdict.textContent : '',
      verdictClass: verdict ? verdict.className : '',
      verdictFirst: before(verdict, firstPanel),
      worstName: worstLink ? worstLink.textContent : '',
      worstHref: worstLink ? worstLink.getAttribute('href') : '',
      worstBeforePanels: before(worstLink, firstPanel),
      worstTarget: worstLink ? !!document.getElementById(worstLink.getAttribute('href').slice(1)) : false,
      summaries, cut, ticks, panel, bodyWidth: document.body.clientWidth,
      panels: document.querySelectorAll('svg.panel').length,
      legends: [...document.querySelectorAll('svg.panel')].filter((s) => /source \(solid\)/.test(s.textContent) && /output \(dashed\)/.test(s.textContent)).length,
      zeroLines: document.querySelectorAll('svg.panel path.zero').length,
      strips: document.querySelectorAll('svg.panel path.difference').length,
    };
  });
  const name = path.basename(file);
  check(problems.length === 0, `${name}: no script errors or network requests`, problems.join('; '));
  check(expectVerdict.test(facts.verdictText), `${name}: verdict says ${expectVerdict}`, facts.verdictText);
  check(facts.verdictFirst, `${name}: the verdict comes before any panel`);
  check(facts.worstName.length > 0 && facts.worstBeforePanels && facts.worstTarget, `${name}: the worst channel is named before any panel and links to its panel`,
    JSON.stringify([facts.worstName, facts.worstHref]));
  for (const kind of kinds) check(facts.summaries.some((s) => s.includes(kind)), `${name}: a panel of a ${kind} channel`);
  check(facts.panels > 0 && facts.legends === facts.panels, `${name}: every panel's legend says source solid, output dashed`, `${facts.legends} of ${facts.panels}`);
  check(facts.strips > 0 && facts.zeroLines === facts.strips, `${name}: every deviation strip has its zero line`);
  check(facts.cut.length === 0, `${name}: no label runs past its panel`, facts.cut.slice(0, 5).join(', '));
  const steps = facts.ticks.slice(1).map((v, i) => v - facts.ticks[i]);
  const step = steps[0];
  const mantissa = step / Math.pow(10, Math.floor(Math.log10(step) + 1e-9));
  check(facts.ticks.length >= 3 && steps.every((s) => Math.abs(s - step) < step * 1e-6) && [1, 2, 5].some((m) => Math.abs(mantissa - m) < 1e-6),
    `${name}: value ticks 1, 2 or 5 times a power of ten apart`, facts.ticks.join(' '));
  check(Math.abs(facts.panel - facts.bodyWidth) < 2, `${name}: panels as wide as the window`, `${facts.panel} of ${facts.bodyWidth}`);
  const size = fs.statSync(file).size;
  check(size <= budget, `${name}: ${size} bytes within ${budget}`);
  await page.close();
  return facts;
}

(async () => {
  const profile = fs.mkdtempSync(path.join(work, 'chromium-profile-'));
  const browser = await puppeteer.launch({
    executablePath: '/usr/bin/chromium',
    headless: true,
    userDataDir: profile,
    // WebGL without a GPU: SwiftShader, asked for explicitly (the automatic fallback is going away).
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-background-networking', '--disable-component-update', '--disable-sync',
      '--no-first-run', '--use-angle=swiftshader', '--enable-unsafe-swiftshader'],
  });
  try {
    const assets = path.join(work, 'assets');
    execFileSync('node', [path.join(__dirname, 'make_creature.js'), assets, 'creature']);
    const creature = path.join(assets, 'creature.gltf');
    const asset = fs.statSync(creature).size + fs.statSync(path.join(assets, 'creature.bin')).size;

    // 1. A run that passes its gate: the report page, 1 MB at most for this ~170 KB asset.
    const passPage = path.join(work, 'pass.html');
    run(['resample', creature, '-o', path.join(work, 'pass.glb'), '--fps', '30', '--max-error', '1', '--report-html', passPage, '-q']);
    await reportPage(browser, passPage, { kinds: ['rotation', 'translation', 'scale', 'weights'], budget: 1 << 20, expectVerdict: /Passed/ });
    console.log(`asset ${asset} bytes, its report page ${fs.statSync(passPage).size} bytes`);

    // 2. A run the gate stops: exit 3, no output, and the page is there, saying so.
    const failPage = path.join(work, 'fail.html');
    const failJson = path.join(work, 'fail.json');
    run(['resample', creature, '-o', path.join(work, 'fail.glb'), '--fps', '10', '--max-error', '1', '--report-html', failPage, '--report', failJson, '-q'], 3);
    check(!fs.existsSync(path.join(work, 'fail.glb')), 'a failed gate writes no output');
    check(fs.existsSync(failPage), 'a failed gate writes the page');
    if (fs.existsSync(failPage)) {
      const f = await reportPage(browser, failPage, { kinds: ['rotation', 'translation', 'scale', 'weights'], budget: 1 << 20, expectVerdict: /Failed.*exceeds --max-error 1/s });
      const report = JSON.parse(fs.readFileSync(failJson, 'utf8'));
      let worst = null;
      for (const a of report.files[0].animations)
        for (const c of a.channels) if (c.maxDeviation && c.maxDeviation.unit === 'degrees' && (!worst || c.maxDeviation.value > worst.v)) worst = { v: c.maxDeviation.value, node: c.nodeName, anim: a.name };
      check(worst && f.worstName.includes(worst.node) && f.worstName.includes(worst.anim), 'the worst channel on the page is the report\'s', `${f.worstName} / ${JSON.stringify(worst)}`);
      const { page } = await open(browser, failPage);
      await page.screenshot({ path: path.join(work, 'report.png'), clip: { x: 0, y: 0, width: 1200, height: 900 } });
      const s = pngStats(path.join(work, 'report.png'));
      check(s.nonWhite > s.pixels / 50 && s.colours > 20, 'the failed-gate page is not blank', JSON.stringify(s));
      await page.close();
    }

    // 3. A batch: one page, an index of every file linking to its section, sortable, within budget.
    const batchIn = path.join(work, 'batch');
    const pick = ['arm.gltf', 'arm.bin', 'arm_albedo.png', 'multi_clip.glb', 'interpolation.gltf', 'pointer.gltf', 'pointer.bin', 'splines.gltf', 'splines.bin', 'draco_arm.glb'];
    let count = 0;
    for (let k = 0; count < 25; ++k) {
      const dir = path.join(batchIn, 'set' + k);
      fs.mkdirSync(dir, { recursive: true });
      for (const p of pick) fs.copyFileSync(path.join(samples, p), path.join(dir, p));
      count += 6;
      if (count > 25) {
        // keep exactly 25 files
        const drop = ['draco_arm.glb', 'splines.gltf', 'pointer.gltf', 'interpolation.gltf', 'multi_clip.glb'].slice(0, count - 25);
        for (const d of drop) fs.rmSync(path.join(dir, d));
        count = 25;
      }
    }
    const batchPage = path.join(work, 'batch.html');
    run(['resample', batchIn, '-o', path.join(work, 'batch-out'), '--fps', '24', '--report-html', batchPage, '-q']);
    {
      const { page, problems } = await open(browser, batchPage);
      const b = await page.evaluate(() => {
        const rows = [...document.querySelectorAll('table.files tbody tr')];
        return {
          rows: rows.length,
          linked: rows.filter((r) => { const a = r.querySelector('a'); return a && document.getElementById(a.getAttribute('href').slice(1)); }).length,
          sections: document.querySelectorAll('section.file').length,
        };
      });
      check(problems.length === 0, 'batch page: no script errors', problems.join('; '));
      check(b.rows === 25 && b.linked === 25 && b.sections === 25, 'batch page: 25 files in the table, each linking to its section', JSON.stringify(b));
      // sorting by the rotation deviation column, twice: descending, then ascending
      const column = async () => page.evaluate(() => [...document.querySelectorAll('table.files tbody tr')].map((r) => parseFloat(r.cells[2].dataset.v)));
      await page.click('table.files th:nth-child(3)');
      const down = await column();
      await page.click('table.files th:nth-child(3)');
      const up = await column();
      check(down.every((v, i) => !i || down[i - 1] >= v) && up.every((v, i) => !i || up[i - 1] <= v) && down[0] > down[down.length - 1],
        'batch page: the files sort by their error', JSON.stringify([down.slice(0, 3), up.slice(0, 3)]));
      await page.close();
      const size = fs.statSync(batchPage).size;
      check(size < 4 << 20, `batch page of 25 files: ${size} bytes within 4 MB`);
      console.log(`batch of 25 files: page ${size} bytes`);
    }

    // 4. The player: resample with a report and the player embedded; the player's deviation at the
    // report's worst time agrees with the report's figure.
    const playerPage = path.join(work, 'player.html');
    const playerJson = path.join(work, 'player.json');
    run(['resample', creature, '-o', path.join(work, 'player.glb'), '--fps', '10', '--speed', '1.25', '--report-html', playerPage, '--preview', '--report', playerJson, '-q']);
    {
      const { page, problems } = await open(browser, playerPage, 1000);
      await page.waitForFunction(() => { const p = document.querySelector('.retime-player'); return p && p.dataset.ready; }, { timeout: 60000 });
      const ready = await page.evaluate(() => document.querySelector('.retime-player').dataset.ready);
      check(ready === '1', 'the player loads', ready);
      const report = JSON.parse(fs.readFileSync(playerJson, 'utf8'));
      let worst = null;
      for (const a of report.files[0].animations)
        for (const s of (a.skins || [])) if (!worst || s.maxDisplacement.value > worst.max) worst = { animation: a.index, max: s.maxDisplacement.value, at: s.maxDisplacement.atTime, skin: s.skin };
      check(worst && worst.max > 0, 'the report has a skin figure', JSON.stringify(report.files[0].animations[0].skins));
      if (worst && ready === '1') {
        const got = await page.evaluate(async (w) => {
          const p = await window.retimePlayers[0];
          p.setClip(w.animation);
          const d = p.setTime(w.at);
          return { max: d.find((x) => x.skin === w.skin).max, text: document.querySelector('.retime-deviation').textContent };
        }, worst);
        check(Math.abs(got.max - worst.max) <= 0.05 * worst.max, `the player's vertex deviation at ${worst.at} s agrees with the report's within 5%`,
          `player ${got.max}, report ${worst.max}`);
        check(/vertex deviation/.test(got.text), 'the deviation is printed under the player', got.text);
        console.log(`player deviation ${got.max} vs report ${worst.max} at ${worst.at} s (animation ${worst.animation})`);
        const canvas = await page.$('.retime-canvas');
        const shots = [];
        for (const fraction of [0.1, 0.9]) {
          await page.evaluate((f) => window.retimePlayers[0].then((p) => p.setTime(p.duration() * f)), fraction);
          const file = path.join(work, `player-${fraction}.png`);
          await canvas.screenshot({ path: file });
          shots.push(fs.readFileSync(file));
        }
        const s = pngStats(path.join(work, 'player-0.1.png'));
        check(s.colours > 50 && s.nonWhite > s.pixels / 20, 'the player\'s canvas is not blank', JSON.stringify(s));
        check(!shots[0].equals(shots[1]), 'the canvas changes between 10% and 90% of the clip');
        await page.evaluate(() => window.retimePlayers[0].then((p) => p.setOverlay(true)));
        await canvas.screenshot({ path: path.join(work, 'player-overlay.png') });
        check(!fs.readFileSync(path.join(work, 'player-overlay.png')).equals(shots[1]), 'the overlay toggle redraws');
        await page.evaluate(() => window.retimePlayers[0].then((p) => p.setOverlay(false)));
        await page.screenshot({ path: path.join(work, 'player-page.png') });
        // the scrubber itself moves the picture
        await page.evaluate(() => { const r = document.querySelector('.retime-time'); r.value = String(Number(r.max) * 0.5); r.dispatchEvent(new Event('input')); });
        await page.waitForFunction(() => Math.abs(Number(document.querySelector('.retime-player').dataset.time) - Number(document.querySelector('.retime-time').max) * 0.5) < 1e-9, { timeout: 5000 });
        await canvas.screenshot({ path: path.join(work, 'player-0.5.png') });
        check(!fs.readFileSync(path.join(work, 'player-0.5.png')).equals(shots[1]), 'moving the scrubber moves the picture');
      }
      check(problems.length === 0, 'player page: no script errors or network requests', problems.join('; '));
      await page.close();
    }

    // 5. preview of a Draco-compressed file against its resampled output.
    const dracoOut = path.join(work, 'draco_10.glb');
    run(['resample', path.join(samples, 'draco_arm.glb'), '-o', dracoOut, '--fps', '10', '-q']);
    const dracoPage = path.join(work, 'draco.html');
    run(['preview', path.join(samples, 'draco_arm.glb'), '--compare', dracoOut, '-o', dracoPage]);
    {
      const { page, problems } = await open(browser, dracoPage, 900);
      await page.waitForFunction(() => { const p = document.querySelector('.retime-player'); return p && p.dataset.ready; }, { timeout: 60000 });
      const state = await page.evaluate(() => ({ ready: document.querySelector('.retime-player').dataset.ready, deviation: document.querySelector('.retime-player').dataset.deviation }));
      check(state.ready === '1' && JSON.parse(state.deviation).length === 1, 'a Draco-compressed file plays, its skin measured', JSON.stringify(state));
      await (await page.$('.retime-canvas')).screenshot({ path: path.join(work, 'draco.png') });
      const s = pngStats(path.join(work, 'draco.png'));
      check(s.colours > 50, 'the Draco mesh is drawn', JSON.stringify(s));
      check(problems.length === 0, 'draco page: no script errors or network requests', problems.join('; '));
      await page.close();
    }

    // 6. One skin size: the arm with its mesh in centimetres under a x0.01 skin (its stored POSITION box
    // 100 times its skinned rest pose). The player's "% of the skin" at the report's worst time is the
    // report's, in the report's page and in a preview page alike.
    const cmArm = centimetreArm(samples, assets);
    const cmOut = path.join(work, 'arm_cm_out.glb'), cmJson = path.join(work, 'arm_cm.json');
    const cmPage = path.join(work, 'arm_cm_page.html'), cmView = path.join(work, 'arm_cm_view.html');
    run(['resample', cmArm, '-o', cmOut, '--fps', '7', '--report', cmJson, '--report-html', cmPage, '--preview', '-q']);
    run(['preview', cmArm, '--compare', cmOut, '-o', cmView]);
    const cmReport = JSON.parse(fs.readFileSync(cmJson, 'utf8'));
    let cmWorst = null;
    for (const a of cmReport.files[0].animations)
      for (const s of (a.skins || [])) if (!cmWorst || s.maxDisplacement.value > cmWorst.max) cmWorst = { animation: a.index, skin: s.skin, max: s.maxDisplacement.value, at: s.maxDisplacement.atTime, relative: s.maxDisplacement.relative };
    check(cmWorst && cmWorst.relative > 0, 'the centimetre arm has a relative skin figure', JSON.stringify(cmWorst));
    for (const file of [cmPage, cmView]) {
      const { page, problems } = await open(browser, file, 900);
      await page.waitForFunction(() => { const p = document.querySelector('.retime-player'); return p && p.dataset.ready; }, { timeout: 60000 });
      if (cmWorst) {
        const got = await page.evaluate(async (w) => {
          const p = await window.retimePlayers[0];
          p.setClip(w.animation);
          const d = p.setTime(w.at).find((x) => x.skin === w.skin);
          return { max: d.max, relative: d.relative, text: document.querySelector('.retime-deviation').textContent };
        }, cmWorst);
        check(got.relative !== null && Math.abs(got.relative - cmWorst.relative) <= 0.05 * cmWorst.relative,
          `${path.basename(file)}: the player's % of the skin is the report's`, `player ${got.relative}, report ${cmWorst.relative}`);
        check(/% of the skin/.test(got.text), `${path.basename(file)}: the player prints the % of the skin`, got.text);
      }
      check(problems.length === 0, `${path.basename(file)}: no script errors`, problems.join('; '));
      await page.close();
    }
  } catch (e) {
    check(false, 'the browser tests ran to the end', e.stack);
  } finally {
    await browser.close();
    fs.rmSync(profile, { recursive: true, force: true });
  }
  console.log(`${passed} passed, ${failed} failed`);
  process.exit(failed ? 1 : 0);
})();
