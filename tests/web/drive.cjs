// Drives the web build in headless Chromium as a user would: waits for the
// sample scene, paints strokes with the mouse, reloads and recovers them,
// downloads the labels, runs the model, fine-tunes on the strokes and
// downloads the model, then takes a screenshot. Every figure it measures
// goes to OUT/web-figures.json.
//
// node tests/web/drive.cjs URL OUT_DIR   (TRAVLAB_TOOLS: where playwright-core is)
const path = require("path");
const fs = require("fs");
const { open, fail, run } = require("./page.cjs");

const [url, out] = process.argv.slice(2);
const figures = {};
const errors = [];
let current = null;

async function main() {
  const { browser, page, app } = await open(errors);
  current = page;
  const until = app.until.bind(app);
  const widget = app.widget.bind(app);
  const click = app.click.bind(app);
  const stroke = app.drag.bind(app);
  const countFrames = () => app.frames();

  // Load: the sample scene is drawn and the model and query scenes arrive.
  const loadStart = Date.now();
  await page.goto(url);
  let s = await until("the sample scene", (s) => s.scenes >= 1 && s.first_draw_ms != null, 60);
  figures.first_draw_ms = Math.round(s.first_draw_ms);
  figures.points = s.points;
  s = await until("the bundled model and query scenes", (s) => s.model && s.query_scenes > 0, 60);
  figures.everything_loaded_ms = Date.now() - loadStart;

  // Labelling: a positive stroke and a negative one, with the mouse.
  await page.keyboard.press("b");
  await page.waitForTimeout(200);
  const { width, height } = page.viewportSize();
  const cx = width / 2;
  const cy = height / 2;
  const before = s;
  await stroke(cx - 40, cy + 40, 120, 10);
  s = await until("the positive stroke", (s) => s.positive > before.positive, 10);
  const afterPositive = s;
  await page.keyboard.press("2");
  await page.waitForTimeout(200);
  // Try strokes until one lands on points (the view has gaps).
  for (const [x, y] of [[-60, -60], [150, -120], [-200, 120], [200, 150], [-250, -150]]) {
    await stroke(cx + x, cy + y, 80, -20);
    await page.waitForTimeout(300);
    s = await app.state();
    if (s.negative > afterPositive.negative) break;
  }
  s = await until("the negative stroke", (s) => s.negative > afterPositive.negative, 10);
  const painted = s;
  figures.painted = { positive: s.positive, negative: s.negative };

  // The autosave is written a moment after the stroke; a reload offers it back.
  await page.waitForTimeout(2500);
  const keys = await app.autosaveKeys();
  if (!keys.some((k) => k.startsWith("travlab.autosave/"))) fail(`no autosave in IndexedDB: ${keys}`);
  await page.reload();
  s = await until("the recovery offer after a reload", (s) => s.recovery_offered, 60);
  if (s.positive !== before.positive) fail(`a reload should start from the scan's own labels: ${s.positive} positive, not ${before.positive}`);
  await click("Recover");
  s = await until("the recovered strokes", (s) => s.positive === painted.positive && s.negative === painted.negative, 10);

  // Labels download as NAME.support.ply.
  const labels = await app.download("Save (Ctrl+S)");
  figures.labels_download = labels.suggestedFilename();
  if (figures.labels_download !== "support_000.support.ply") fail(`labels downloaded as ${figures.labels_download}`);
  const labelsPath = path.join(out, figures.labels_download);
  await labels.saveAs(labelsPath);
  figures.labels_bytes = fs.statSync(labelsPath).size;

  // Inference in a worker: the page keeps drawing meanwhile.
  await until("the model and query scenes after the reload", (s) => s.model && s.query_scenes > 0, 60);
  figures.frames_idle = await countFrames();
  const inferStart = Date.now();
  await click("Run model (Ctrl+R)");
  await until("the model to start", (s) => s.model_running || s.prediction, 10);
  figures.frames_inferring = await countFrames();
  if (figures.frames_inferring.longest_gap_ms > 2500) fail(`the page froze for ${figures.frames_inferring.longest_gap_ms} ms while the model ran`);
  s = await until("the prediction", (s) => s.prediction, 300);
  figures.inference_s = (Date.now() - inferStart) / 1000;
  if (s.color_mode !== "Prediction") fail(`after a run the view shows ${s.color_mode}`);
  // A second run, cancelled: the worker stops within its grace.
  await click("Run model (Ctrl+R)");
  await until("the second run", (s) => s.model_running, 10);
  const cancelAt = Date.now();
  await click("Cancel model");
  await until("the cancel", (s) => !s.model_running, 15);
  figures.cancel_s = (Date.now() - cancelAt) / 1000;

  // Fine-tuning in a worker on the strokes, one epoch, with live losses.
  await app.oneEpochFineTune();
  const trainStart = Date.now();
  await click("Fine-tune");
  s = await until("the fine-tune's first step", (s) => s.training && s.training.steps >= 1, 300);
  figures.first_step_s = (Date.now() - trainStart) / 1000;
  // Each step's seconds as the worker timed them, and the page's frames
  // meanwhile.
  const framesTraining = app.frames(12000);
  s = await until("the fine-tune's end", (s) => s.training && s.training.ended, 900);
  figures.step_s = s.training.step_seconds.slice(1);
  figures.frames_training = await framesTraining;
  // On the page, the epoch's last step (seconds) would stop every frame.
  const longestStep = Math.max(...figures.step_s) * 1000;
  if (figures.frames_training.longest_gap_ms > Math.max(2500, longestStep / 2))
    fail(`the page froze for ${figures.frames_training.longest_gap_ms} ms while training (steps: ${figures.step_s} s)`);
  if (s.training.ended.startsWith("error")) fail(s.training.ended);
  figures.training = { steps: s.training.steps, losses: s.training.losses, seconds: (Date.now() - trainStart) / 1000 };
  const losses = s.training.losses;
  if (losses.length < 2 || losses.every((l) => l === losses[0])) fail(`the loss curve did not move: ${losses}`);
  if (!s.training.model_files) fail("the trained model is not held for download");
  figures.model_download = (await app.download("Download model")).suggestedFilename();

  await page.waitForTimeout(1000);
  await page.screenshot({ path: path.join(out, "web.png") });
  figures.console_errors = errors;
  fs.writeFileSync(path.join(out, "web-figures.json"), JSON.stringify(figures, null, 2));
  await browser.close();
  if (errors.length) fail(`console errors: ${errors.join("\n")}`);
}

run(main, { what: "web test", out, figures, errors, page: () => current, shot: "failure.png", figuresFile: "web-figures.json" });
