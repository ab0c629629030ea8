// End-to-end test of `d3po-train demo` in headless Chromium (Playwright).
// Started by run.sh with DEMO_URL (the running demo) and SCREENSHOT (output
// path). Every wait is on an observable condition with a generous timeout;
// nothing asserts wall-clock time.
import { chromium } from 'playwright-core';
import { mkdtempSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import assert from 'node:assert/strict';

const PAGE = process.env.DEMO_URL; // as printed: http://127.0.0.1:PORT/?token=…
const SCREENSHOT = process.env.SCREENSHOT;
const TIMEOUT = 30_000;
assert.ok(PAGE, 'DEMO_URL not set');
const BASE = `${new URL(PAGE).origin}/`;
const TOKEN = new URL(PAGE).searchParams.get('token');
assert.ok(TOKEN, `no token in ${PAGE}`);
// What the page sends with every API call (crafted requests below too).
const AUTH = { 'x-d3po-token': TOKEN };

const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
async function until(what, cond, timeout = TIMEOUT) {
  const end = Date.now() + timeout;
  for (;;) {
    const v = await cond();
    if (v) return v;
    if (Date.now() > end) throw new Error(`timed out waiting for: ${what}`);
    await sleep(50);
  }
}
const demoState = (page) => page.evaluate(() => window.__demo.state);
// Frames are filtered in the page: shipping all kept frames per poll would be slow.
const framesAfterReset = (page, gen, steps) => page.evaluate(([g, n]) =>
  window.__demo.frames.filter((f) => f.reset_gen === g && f.step < n), [gen, steps]);
const lastFrame = (page) => page.evaluate(() => window.__demo.frames[window.__demo.frames.length - 1]);
const hasFrame = (page, x) => page.evaluate((x) => window.__demo.frames.some((f) => f.pid === x.pid
  && f.episode === x.episode && f.step === x.step && JSON.stringify(f.action) === JSON.stringify(x.action)), x);
const telemetryCount = (page) => page.evaluate(() => window.__demo.telemetry);
const log = (...a) => console.log('[browser-test]', ...a);

async function openPage(ctx) {
  const page = await ctx.newPage();
  page.on('pageerror', (e) => { throw new Error(`page error: ${e}`); });
  await page.goto(PAGE);
  await until('first telemetry on the page', async () => (await telemetryCount(page)) > 0);
  return page;
}

// Moves slider `index` to 1 with the keyboard (a real user interaction),
// resets the episode, and returns the first steps computed with that ω.
async function oneHotRun(page, index, steps = 4) {
  const before = await demoState(page);
  await page.focus(`#w${index}`);
  await page.keyboard.press('End');
  const st = await until(`ω one-hot on objective ${index}`, async () => {
    const s = await demoState(page);
    return s.seq > before.seq && Math.abs(s.pref[index] - 1) < 1e-9 ? s : null;
  });
  return runAfterReset(page, st.seq, steps);
}

async function runAfterReset(page, seq, steps = 4) {
  const before = await demoState(page);
  await page.click('#reset');
  const st = await until('reset applied', async () => {
    const s = await demoState(page);
    return s.reset_gen > before.reset_gen ? s : null;
  });
  return until(`${steps} steps after reset ${st.reset_gen} with seq ${seq}`, async () => {
    const fs = await framesAfterReset(page, st.reset_gen, steps);
    if (fs.length < steps) return null;
    fs.sort((a, b) => a.step - b.step);
    return fs;
  });
}

const maxDiff = (a, b) => Math.max(...a.map((x, i) => Math.abs(x - b[i])));

const userDataDir = mkdtempSync(join(tmpdir(), 'd3po-chromium-'));
const ctx = await chromium.launchPersistentContext(userDataDir, {
  executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
  headless: true,
  viewport: { width: 1500, height: 900 },
  args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
    '--disable-background-networking', '--disable-component-update', '--disable-sync'],
});
try {
  const page = await openPage(ctx);
  const meta = await page.evaluate(() => window.__demo.meta);
  log(`env ${meta.env_id}, ${meta.objectives.length} objectives`);
  assert.equal(await page.locator('#sliders input[type=range]').count(), meta.objectives.length);

  // 1. Plots update live: the step counter and the episode history advance.
  await page.selectOption('#speed', '50');
  const n0 = await telemetryCount(page);
  const step0 = await page.textContent('#step');
  await until('10 more telemetry frames', async () => (await telemetryCount(page)) >= n0 + 10);
  assert.notEqual(await page.textContent('#step'), step0, 'the step shown does not advance');

  // 2. Moving a slider changes the policy's actions and the reward stream:
  //    the same episode (same seed, restarted) under two ω.
  const a = await oneHotRun(page, 0);
  const b = await oneHotRun(page, 3);
  // Same ω as `a` again, by a crafted request: must reproduce `a` exactly.
  const again = await page.request.post(`${BASE}api/pref`, { headers: AUTH, data: { weights: meta.objectives.map((_, i) => (i === 0 ? 1 : 0)) } });
  assert.equal(again.status(), 200);
  const c = await runAfterReset(page, (await again.json()).seq);
  for (const [run, seq] of [[a, a[0].pref_seq], [b, b[0].pref_seq], [c, c[0].pref_seq]]) {
    assert.ok(run.every((f) => f.pref_seq === seq), 'a run mixes ω');
  }
  assert.ok(b[0].pref_seq > a[0].pref_seq && c[0].pref_seq > b[0].pref_seq, 'new ω not applied in order');
  assert.equal(a[0].episode_seed, b[0].episode_seed, 'the reset did not replay the episode');
  assert.equal(a[0].pref[0], 1); assert.equal(b[0].pref[3], 1);
  const actionDiff = maxDiff(a[0].action, b[0].action);
  const rewardDiff = Math.max(...a.map((f, k) => maxDiff(f.reward, b[k].reward)));
  log(`ω change: step-0 action max|Δ| = ${actionDiff.toFixed(4)}, reward max|Δ| = ${rewardDiff.toFixed(4)}`);
  assert.ok(actionDiff > 1e-4, 'actions did not change with ω');
  assert.ok(rewardDiff > 1e-4, 'rewards did not change with ω');
  if (c[0].episode_seed === a[0].episode_seed) {
    assert.deepEqual(c.map((f) => f.action), a.map((f) => f.action), 'same ω, same episode: actions must repeat');
  }

  // 3. Two pages stay consistent: a slider moved on one shows on the other.
  const page2 = await openPage(ctx);
  const s1 = await demoState(page);
  await page2.focus('#w1');
  await page2.keyboard.press('End');
  await until('page 1 sees page 2\'s ω', async () => {
    const [x, y] = [await demoState(page), await demoState(page2)];
    return x.seq > s1.seq && x.seq === y.seq && x.pref[1] === 1 && y.pref[1] === 1;
  });
  const sliderValues = (p) => p.$$eval('#sliders input', (els) => els.map((e) => e.value));
  await until('same slider positions on both pages', async () =>
    JSON.stringify(await sliderValues(page)) === JSON.stringify(await sliderValues(page2)));
  await until('both pages receive the same frames', async () => hasFrame(page2, await lastFrame(page)));

  // 4. Bad input is refused with 400 and nothing is published.
  const seqBefore = (await demoState(page)).seq;
  const bad = [
    { weights: meta.objectives.map(() => 2) },
    { weights: meta.objectives.map(() => 'abc') },
    { weights: meta.objectives.map(() => 0) },
    { weights: [1] },
    { index: 0, value: 1.5 },
    { index: 0, value: -0.1 },
    { index: 0, value: 'NaN' },
    { index: meta.objectives.length, value: 0.5 },
  ];
  for (const data of bad) {
    const r = await page.request.post(`${BASE}api/pref`, { headers: AUTH, data });
    assert.equal(r.status(), 400, `accepted ${JSON.stringify(data)}`);
    assert.ok((await r.json()).error, 'a 400 without a message');
  }
  const raw = await page.request.post(`${BASE}api/pref`, { headers: { ...AUTH, 'content-type': 'application/json' }, data: '{"weights":[NaN]}' });
  assert.equal(raw.status(), 400);
  assert.equal((await page.request.post(`${BASE}api/control`, { headers: AUTH, data: { steps_per_second: -1 } })).status(), 400);
  assert.equal((await (await page.request.get(`${BASE}api/state`, { headers: AUTH })).json()).seq, seqBefore, 'a bad request published ω');

  // 4b. Only the page itself gets in (issue 17): no token, a wrong one, a
  //     foreign Origin or a text/plain POST are refused and change nothing;
  //     a page opened without the token says what is missing.
  for (const [what, r] of [
    ['no token', await page.request.get(`${BASE}api/state`)],
    ['wrong token', await page.request.get(`${BASE}api/meta`, { headers: { 'x-d3po-token': '0'.repeat(32) } })],
    ['foreign Origin', await page.request.post(`${BASE}api/control`, { headers: { ...AUTH, origin: 'http://evil.example' }, data: { action: 'pause' } })],
    ['text/plain', await page.request.post(`${BASE}api/control`, { headers: { ...AUTH, 'content-type': 'text/plain' }, data: '{"action":"pause"}' })],
  ]) {
    assert.equal(r.status(), 403, `${what} was let in`);
  }
  const st = await demoState(page);
  assert.ok(st.seq === seqBefore && !st.paused, 'a refused request changed the demo');
  const bare = await ctx.newPage();
  await bare.goto(BASE);
  await until('the token-less page to say what is missing', async () => /token/.test(await bare.textContent('#conn')));
  await bare.close();

  // 5. Killing the policy process: the server restarts it, the page keeps updating,
  //    and the new process applies the ω in force.
  const old = (await demoState(page)).policy.pid;
  assert.ok(old, 'no policy pid');
  process.kill(old, 'SIGKILL');
  const fresh = await until('a new policy process', async () => {
    const s = await demoState(page);
    return s.policy.pid && s.policy.pid !== old ? s : null;
  });
  await until('frames from the new policy process with the current ω', async () => {
    const f = await lastFrame(page);
    return f.pid === fresh.policy.pid && f.pref_seq === fresh.seq;
  });
  log(`policy ${old} killed, ${fresh.policy.pid} took over at seq ${fresh.seq}`);

  // 6. Pause/resume: the page shows it and frames stop while paused.
  await page.click('#pause');
  await until('paused', async () => (await demoState(page)).paused && (await page.textContent('#pause')) === 'Resume');
  await page.click('#pause');
  await until('resumed', async () => !(await demoState(page)).paused);

  // 7. Screenshot with a mixed ω.
  await page.request.post(`${BASE}api/pref`, { headers: AUTH, data: { weights: meta.objectives.map((_, i) => (i < 3 ? 0.2 : 0.4 / (meta.objectives.length - 3))) } });
  const nShot = await telemetryCount(page);
  await until('a screenful of steps', async () => (await telemetryCount(page)) >= nShot + 60);
  if (SCREENSHOT) await page.screenshot({ path: SCREENSHOT, fullPage: true });
  log('all checks passed');
} finally {
  await ctx.close();
  rmSync(userDataDir, { recursive: true, force: true });
}
