#!/usr/bin/env node
// Runs the pinned Khronos glTF-Validator on each file given and fails on any error.
// Usage: node validate.js [--allow CODE]... [--json] FILE...
// One summary line per file; the messages of each error follow it. Exit 1 if any file has an error that
// is not allowed, 2 on bad usage or an unreadable file. With --json, stdout is one JSON object instead:
// for each file the codes of its errors and of its warnings, each with its count.
'use strict';
const fs = require('fs');
const path = require('path');
const validator = require('gltf-validator');

const allowed = new Set();
const files = [];
let json = false;
const codes = {};
const args = process.argv.slice(2);
for (let i = 0; i < args.length; ++i) {
  if (args[i] === '--allow') allowed.add(args[++i]);
  else if (args[i] === '--json') json = true;
  else files.push(args[i]);
}
if (files.length === 0) {
  console.error('usage: validate.js [--allow CODE]... FILE...');
  process.exit(2);
}

async function validate(file) {
  const bytes = new Uint8Array(fs.readFileSync(file));
  const report = await validator.validateBytes(bytes, {
    uri: path.basename(file),
    maxIssues: 0,
    externalResourceFunction: (uri) => new Promise((resolve, reject) => {
      const p = path.resolve(path.dirname(file), decodeURIComponent(uri));
      fs.readFile(p, (err, data) => err ? reject(err.toString()) : resolve(new Uint8Array(data)));
    }),
  });
  const errors = report.issues.messages.filter((m) => m.severity === 0 && !allowed.has(m.code));
  const allowedHits = report.issues.messages.filter((m) => m.severity === 0 && allowed.has(m.code));
  if (json) {
    const count = (severity) => {
      const c = {};
      for (const m of report.issues.messages) if (m.severity === severity) c[m.code] = (c[m.code] || 0) + 1;
      return c;
    };
    codes[file] = {errors: count(0), warnings: count(1)};
    return errors.length === 0;
  }
  console.log(`${file}: ${errors.length} errors, ${report.issues.numWarnings} warnings` +
              (allowedHits.length ? `, ${allowedHits.length} allowed errors` : ''));
  for (const m of errors.slice(0, 20)) console.log(`  ${m.code} ${m.pointer || ''}: ${m.message}`);
  return errors.length === 0;
}

(async () => {
  let ok = true;
  for (const f of files) {
    try {
      ok = (await validate(f)) && ok;
    } catch (e) {
      console.log(`${f}: cannot validate: ${e}`);
      process.exit(2);
    }
  }
  if (json) console.log(JSON.stringify(codes));
  process.exit(ok ? 0 : 1);
})();
