#!/usr/bin/env node
// Prints how much of a PNG screenshot is not background: "pixels=N nonWhite=M distinctColours=K".
// Decodes 8-bit RGB/RGBA PNGs with node's zlib (what headless Chromium writes). Usage: png_stats.js FILE
'use strict';
const fs = require('fs');
const zlib = require('zlib');
const buf = fs.readFileSync(process.argv[2]);
if (buf.readUInt32BE(0) !== 0x89504e47) { console.error('not a PNG'); process.exit(2); }
let at = 8, width = 0, height = 0, colourType = 0, depth = 0;
const idat = [];
while (at < buf.length) {
  const len = buf.readUInt32BE(at), type = buf.toString('ascii', at + 4, at + 8);
  const data = buf.subarray(at + 8, at + 8 + len);
  if (type === 'IHDR') { width = data.readUInt32BE(0); height = data.readUInt32BE(4); depth = data[8]; colourType = data[9]; }
  if (type === 'IDAT') idat.push(data);
  at += 12 + len;
}
if (depth !== 8 || (colourType !== 2 && colourType !== 6)) { console.error('unsupported PNG'); process.exit(2); }
const bpp = colourType === 6 ? 4 : 3, stride = width * bpp;
const raw = zlib.inflateSync(Buffer.concat(idat));
const img = Buffer.alloc(stride * height);
for (let y = 0; y < height; ++y) {
  const filter = raw[y * (stride + 1)], line = raw.subarray(y * (stride + 1) + 1, (y + 1) * (stride + 1));
  for (let x = 0; x < stride; ++x) {
    const a = x >= bpp ? img[y * stride + x - bpp] : 0, b = y ? img[(y - 1) * stride + x] : 0;
    const c = x >= bpp && y ? img[(y - 1) * stride + x - bpp] : 0;
    let v = line[x];
    if (filter === 1) v += a;
    else if (filter === 2) v += b;
    else if (filter === 3) v += (a + b) >> 1;
    else if (filter === 4) { const p = a + b - c, pa = Math.abs(p - a), pb = Math.abs(p - b), pc = Math.abs(p - c); v += pa <= pb && pa <= pc ? a : pb <= pc ? b : c; }
    img[y * stride + x] = v & 255;
  }
}
let nonWhite = 0;
const colours = new Set();
for (let i = 0; i < width * height; ++i) {
  const r = img[i * bpp], g = img[i * bpp + 1], b = img[i * bpp + 2];
  if (r < 245 || g < 245 || b < 245) ++nonWhite;
  if (colours.size < 10000) colours.add((r << 16) | (g << 8) | b);
}
console.log(`pixels=${width * height} nonWhite=${nonWhite} distinctColours=${colours.size}`);
