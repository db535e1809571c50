// The worker's threads, in headless Chromium: the page served
// cross-origin isolated runs the model on a pool of every core; the same
// page served without the headers falls back to one thread and its status
// bar says why. Each runs the model on the sample and times it; a corrupt
// LAZ then dropped on the isolated page, which has labels, leaves it
// running with its scene and labels. Figures go to OUT/threads-figures.json.
//
// node tests/web/threads.cjs ISOLATED_URL PLAIN_URL OUT_DIR CORRUPT_LAZ
const path = require("path");
const fs = require("fs");
const { open, fail, run } = require("./page.cjs");

const [isolatedUrl, plainUrl, out, corruptLaz] = process.argv.slice(2);
const figures = {};
const errors = [];
let current = null;

// Loads `url`, runs the model on the sample, and says how long it took and
// on how many threads.
async function infer(app, page, url) {
  await page.goto(url);
  await app.until("the sample and its model", (s) => s.scenes >= 1 && s.model && s.first_draw_ms != null, 60);
  const start = Date.now();
  await app.click("Run model (Ctrl+R)");
  const s = await app.until("the prediction", (s) => s.prediction, 300);
  return { s, inference_s: (Date.now() - start) / 1000 };
}

// Drops a file of these bytes on the page's canvas, as a user would.
async function dropFile(page, name, bytes) {
  await page.evaluate(
    ({ name, data }) => {
      const bin = atob(data);
      const buf = new Uint8Array(bin.length);
      for (let i = 0; i < bin.length; i++) buf[i] = bin.charCodeAt(i);
      const dt = new DataTransfer();
      dt.items.add(new File([buf], name));
      const canvas = document.getElementById("travlab_canvas");
      for (const type of ["dragenter", "dragover", "drop"])
        canvas.dispatchEvent(new DragEvent(type, { dataTransfer: dt, bubbles: true, cancelable: true }));
    },
    { name, data: Buffer.from(bytes).toString("base64") },
  );
}

async function main() {
  const { browser, page, app } = await open(errors);
  current = page;

  const isolated = await infer(app, page, isolatedUrl);
  figures.isolated = {
    cores: await page.evaluate(() => navigator.hardwareConcurrency),
    cross_origin_isolated: await page.evaluate(() => self.crossOriginIsolated),
    worker_threads: isolated.s.worker_threads,
    inference_s: isolated.inference_s,
  };
  if (!figures.isolated.cross_origin_isolated) fail("the page served with COOP and COEP is not cross-origin isolated");
  if (!(isolated.s.worker_threads > 1)) fail(`the isolated page's worker computes on ${isolated.s.worker_threads} threads`);

  // A corrupt LAZ dropped on a page with labels: one error line, and the
  // scene and its labels stay.
  await page.keyboard.press("b");
  const { width, height } = page.viewportSize();
  const before = await app.state();
  await app.drag(width / 2 - 40, height / 2 + 40, 120, 10);
  const painted = await app.until("a stroke", (s) => s.positive > before.positive, 10);
  await dropFile(page, "corrupt.laz", fs.readFileSync(corruptLaz));
  const start = Date.now();
  let s;
  for (;;) {
    s = await app.state();
    if (s && s.errors.some((e) => e.includes("corrupt.laz"))) break;
    if (Date.now() - start > 30000) fail(`no error line for the corrupt LAZ: ${JSON.stringify(s)}`);
    await page.waitForTimeout(100);
  }
  figures.corrupt_laz = s.errors.find((e) => e.includes("corrupt.laz"));
  if (figures.corrupt_laz.includes("\n")) fail(`the corrupt LAZ's error is not one line: ${figures.corrupt_laz}`);
  await page.waitForTimeout(500);
  s = await app.state();
  if (s.scenes !== painted.scenes || s.positive !== painted.positive)
    fail(`after the corrupt LAZ: ${s.scenes} scenes, ${s.positive} positive (was ${painted.scenes}, ${painted.positive})`);
  // The page still works: another stroke lands.
  await app.drag(width / 2 + 60, height / 2 - 60, 100, -10);
  for (let i = 0; ; i++) {
    s = await app.state();
    if (s.positive > painted.positive) break;
    if (i > 100) fail(`no stroke after the corrupt file: ${JSON.stringify(s)}`);
    await page.waitForTimeout(100);
  }
  figures.after_corrupt = "the scene and its labels stayed; the brush still paints";
  // Its error is the app's, not a console error of the test's to fail on.
  errors.splice(0, errors.length, ...errors.filter((e) => !e.includes("travlab worker") && !e.includes("unreachable")));

  const plain = await infer(app, page, plainUrl);
  figures.plain = {
    cross_origin_isolated: await page.evaluate(() => self.crossOriginIsolated),
    worker_threads: plain.s.worker_threads,
    threads_note: plain.s.threads_note,
    inference_s: plain.inference_s,
  };
  if (plain.s.worker_threads !== 1) fail(`the page without the headers says ${plain.s.worker_threads} threads`);
  if (!(plain.s.threads_note || "").includes("not cross-origin isolated"))
    fail(`the status bar does not say why there is one thread: ${plain.s.threads_note}`);

  figures.console_errors = errors;
  fs.writeFileSync(path.join(out, "threads-figures.json"), JSON.stringify(figures, null, 2));
  await browser.close();
  if (errors.length) fail(`console errors: ${errors.join("\n")}`);
}

run(main, { what: "web threads test", out, figures, errors, page: () => current, shot: "threads-failure.png", figuresFile: "threads-figures.json" });
