// The page's autosave in IndexedDB, in headless Chromium: a 4M-point scene
// brushed, reloaded and its labels recovered; then, on a fresh page whose
// storage quota is made small (Chrome DevTools Protocol), a stroke whose
// autosave the browser refuses: one line says so, the labels stay on
// screen, and Save downloads them; last, an older page's autosave in
// localStorage moved over and recovered. Figures go to OUT/store-figures.json.
//
// node tests/web/store.cjs URL OUT_DIR BIG_SCENE   (BIG_SCENE: a path under the served folder)
const path = require("path");
const fs = require("fs");
const { open, fail, run } = require("./page.cjs");

const [url, out, big] = process.argv.slice(2);
const figures = {};
const errors = [];
let current = null;

// Waits for `test` of the state, whatever errors the app shows.
async function waitFor(app, what, test, seconds) {
  const start = Date.now();
  for (;;) {
    const s = await app.state();
    if (s && test(s)) return s;
    if (Date.now() - start > seconds * 1000) fail(`${what}: not within ${seconds} s; state ${JSON.stringify(s)}`);
    await app.page.waitForTimeout(200);
  }
}

// A stroke across the middle of the view that lands on points.
async function stroke(app, page, before) {
  const { width, height } = page.viewportSize();
  for (const [x, y] of [[0, 40], [-60, -60], [150, -120], [-200, 120]]) {
    await app.drag(width / 2 - 40 + x, height / 2 + y, 120, 10);
    // The release ends the stroke a frame or two later: until then the
    // autosave holds off, and the count is of the stroke so far.
    const start = Date.now();
    for (;;) {
      const s = await app.state();
      if (s && s.positive > before.positive && !s.stroke_open) return s;
      if (Date.now() - start > 10000) break;
      await page.waitForTimeout(200);
    }
  }
  fail("no stroke landed on points");
}

async function main() {
  let { browser, page, app } = await open(errors);
  current = page;

  // A 4M-point scene: brushed, autosaved, reloaded, recovered.
  const bigUrl = `${url}&scene=${encodeURIComponent(big)}`;
  const loadStart = Date.now();
  await page.goto(bigUrl, { timeout: 300000 });
  let s = await app.until("the 4M-point scene", (s) => s.scenes >= 1 && s.first_draw_ms != null, 300);
  figures.big_points = s.points;
  figures.big_load_s = (Date.now() - loadStart) / 1000;
  if (s.points < 4000000) fail(`the big scene has ${s.points} points`);
  await page.keyboard.press("b");
  await page.waitForTimeout(500);
  const painted = await stroke(app, page, s);
  figures.big_painted = painted.positive;
  const savedAt = Date.now();
  for (;;) {
    const keys = await app.autosaveKeys();
    if (keys.some((k) => k.endsWith(path.basename(big)))) break;
    if (Date.now() - savedAt > 60000) fail(`no autosave of the big scene in IndexedDB: ${keys}`);
    await page.waitForTimeout(250);
  }
  figures.big_autosave_s = (Date.now() - savedAt) / 1000;
  await page.waitForTimeout(500);
  // A page drawing millions of points on SwiftShader unloads slowly.
  await page.reload({ timeout: 300000 });
  s = await app.until("the recovery offer after a reload", (s) => s.recovery_offered, 300);
  if (s.positive === painted.positive) fail("a reload should start from the scan's own labels");
  // A frame of 4M points takes seconds on SwiftShader: the offer's
  // window comes a frame or two after the state says so.
  await app.click("Recover", 0, 120);
  s = await app.until("the recovered stroke", (s) => s.positive === painted.positive, 120);
  figures.big_recovered = s.positive;
  await browser.close();

  // A small quota: the autosave is refused, the labels stay, Save downloads.
  ({ browser, page, app } = await open(errors));
  current = page;
  const cdp = await page.context().newCDPSession(page);
  await cdp.send("Storage.overrideQuotaForOrigin", { origin: new URL(url).origin, quotaSize: 20000 });
  await page.goto(url);
  s = await app.until("the sample scene", (s) => s.scenes >= 1 && s.first_draw_ms != null, 60);
  await page.keyboard.press("b");
  await page.waitForTimeout(300);
  const small = await stroke(app, page, s);
  s = await waitFor(app, "the refused autosave's line", (s) => s.errors.some((e) => e.includes("not kept in the browser")), 30);
  const said = s.errors.filter((e) => e.includes("not kept in the browser"));
  figures.refused = said[0];
  if (said.length !== 1) fail(`the refusal said ${said.length} times: ${JSON.stringify(said)}`);
  await page.waitForTimeout(3000);
  s = await app.state();
  if (s.errors.filter((e) => e.includes("not kept in the browser")).length !== 1) fail(`the refusal repeats: ${JSON.stringify(s.errors)}`);
  if (s.positive !== small.positive) fail(`the labels on screen changed: ${s.positive}, not ${small.positive}`);
  const d = await app.download("Save (Ctrl+S)");
  const saved = path.join(out, `refused-${d.suggestedFilename()}`);
  await d.saveAs(saved);
  figures.refused_download = { name: d.suggestedFilename(), bytes: fs.statSync(saved).size };
  s = await app.state();
  if (s.positive !== small.positive) fail("the labels changed after Save");

  await browser.close();

  // An older page's autosave in localStorage (hex text: every point
  // positive) moves to IndexedDB at load and is offered back.
  ({ browser, page, app } = await open(errors));
  current = page;
  await page.goto(url);
  s = await app.until("the sample scene", (s) => s.scenes >= 1 && s.first_draw_ms != null, 60);
  const key = "travlab.autosave/support/support_000.ply";
  await page.evaluate(
    ({ key, n }) => localStorage.setItem(key, `travlab-labels 1 ${n} ${Math.round(Date.now() / 1000)} ${"5".repeat(Math.ceil(n / 2))}`),
    { key, n: s.points },
  );
  await page.reload();
  s = await app.until("the migrated autosave offered", (s) => s.recovery_offered, 60);
  await app.click("Recover");
  s = await app.until("every point positive", (s) => s.positive === s.points, 30);
  const left = await page.evaluate((key) => localStorage.getItem(key), key);
  if (left !== null) fail("the migrated autosave is still in localStorage");
  if (!(await app.autosaveKeys()).includes(key)) fail("the migrated autosave is not in IndexedDB");
  figures.migrated = `${key}: ${s.positive} of ${s.points} positive, recovered from IndexedDB`;

  figures.console_errors = errors;
  fs.writeFileSync(path.join(out, "store-figures.json"), JSON.stringify(figures, null, 2));
  await browser.close();
  if (errors.length) fail(`console errors: ${errors.join("\n")}`);
}

run(main, { what: "web store test", out, figures, errors, page: () => current, shot: "store-failure.png", figuresFile: "store-figures.json" });
