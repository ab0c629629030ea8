// Every plot d3po-train draws, checked in headless Chromium (Playwright):
// the SVG parses, every label is inside the picture, and no two text boxes
// overlap (measured by the browser's own layout, rotations included).
// Started by run.sh with PLOTS (a directory searched recursively for .svg).
import { chromium } from 'playwright-core';
import { readFileSync, readdirSync, statSync } from 'node:fs';
import { join } from 'node:path';
import assert from 'node:assert/strict';

const ROOT = process.env.PLOTS;
assert.ok(ROOT, 'PLOTS not set');
const files = [];
(function walk(dir) {
  for (const name of readdirSync(dir).sort()) {
    const path = join(dir, name);
    if (statSync(path).isDirectory()) walk(path);
    else if (name.endsWith('.svg')) files.push(path);
  }
})(ROOT);
assert.ok(files.length > 0, `no .svg under ${ROOT}`);

const browser = await chromium.launch({
  executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
  args: ['--no-sandbox'],
});
const page = await browser.newPage();
const failures = [];
for (const file of files) {
  const svg = readFileSync(file, 'utf8');
  await page.setContent(`<!doctype html><html><body style="margin:0">${svg}</body></html>`);
  const result = await page.evaluate((source) => {
    const parsed = new DOMParser().parseFromString(source, 'image/svg+xml');
    const error = parsed.querySelector('parsererror');
    if (error) return { parseError: error.textContent.slice(0, 300) };
    const root = document.querySelector('svg').getBoundingClientRect();
    const boxes = [...document.querySelectorAll('svg text')]
      .filter((t) => t.textContent.trim() !== '')
      .map((t) => {
        const r = t.getBoundingClientRect();
        return { text: t.textContent, x: r.left, y: r.top, w: r.width, h: r.height };
      });
    // Glyph boxes include the font's line gap; shrink by a pixel so text
    // that merely touches does not count.
    const inset = 1;
    const overlaps = [];
    for (let i = 0; i < boxes.length; i++) {
      for (let j = i + 1; j < boxes.length; j++) {
        const a = boxes[i], b = boxes[j];
        if (a.x + inset < b.x + b.w - inset && b.x + inset < a.x + a.w - inset
          && a.y + inset < b.y + b.h - inset && b.y + inset < a.y + a.h - inset) {
          overlaps.push(`"${a.text}" / "${b.text}"`);
        }
      }
    }
    const outside = boxes
      .filter((b) => b.x < root.left - 0.5 || b.y < root.top - 0.5
        || b.x + b.w > root.right + 0.5 || b.y + b.h > root.bottom + 0.5)
      .map((b) => `"${b.text}"`);
    return { texts: boxes.length, overlaps, outside };
  }, svg);
  if (result.parseError) {
    failures.push(`${file}: not valid SVG: ${result.parseError}`);
    continue;
  }
  if (result.overlaps.length) failures.push(`${file}: overlapping labels: ${result.overlaps.slice(0, 8).join(', ')}`);
  if (result.outside.length) failures.push(`${file}: labels outside the picture: ${result.outside.slice(0, 8).join(', ')}`);
  console.log(`[plots-test] ${file}: ${result.texts} labels, ${result.overlaps.length} overlaps, ${result.outside.length} outside`);
}
await browser.close();
if (failures.length) {
  console.error(failures.join('\n'));
  process.exit(1);
}
console.log(`[plots-test] ${files.length} plots: all labels apart and inside`);
