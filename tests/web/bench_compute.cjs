// The worker's compute at each pool size, in headless Chromium on a page
// served cross-origin isolated: the model's run on each scene and the
// steps of a one-epoch fine-tune of the sample, with `?threads=N`.
// node tests/web/bench_compute.cjs BASE_URL "1 2 ..." [SCENE.ply...]
// (a scene "sample" is the bundled sample's first scene)
const { open, fail } = require("./page.cjs");

function median(v) {
  const s = [...v].sort((a, b) => a - b);
  return s.length ? s[Math.floor(s.length / 2)] : null;
}

async function main() {
  const [base, threadList, ...given] = process.argv.slice(2);
  const scenes = given.length ? given : ["sample"];
  const errors = [];
  const { browser, page, app } = await open(errors);
  for (const threads of threadList.split(/\s+/).filter(Boolean)) {
    for (const scene of scenes) {
      const q = scene === "sample" ? "" : `&scene=${encodeURIComponent(scene)}`;
      await page.goto(`${base}?automation&threads=${threads}${q}`);
      let s = await app.until(`${scene} and the model`, (s) => s.scenes >= 1 && s.model && s.first_draw_ms != null, 600);
      const start = Date.now();
      await app.click("Run model (Ctrl+R)");
      s = await app.until("the prediction", (s) => s.prediction, 1200);
      const row = { what: "inference", threads: Number(threads), worker_threads: s.worker_threads, scene, points: s.points, seconds: (Date.now() - start) / 1000 };
      console.log(JSON.stringify(row));
    }
    await page.goto(`${base}?automation&threads=${threads}`);
    await app.until("the sample, model and query scenes", (s) => s.scenes >= 1 && s.model && s.query_scenes > 0, 600);
    await app.oneEpochFineTune();
    await app.click("Fine-tune");
    const s = await app.until("the fine-tune's end", (s) => s.training && s.training.ended, 1200);
    if (s.training.ended.startsWith("error")) fail(s.training.ended);
    // Each step as the worker timed it, after the first (which warms the
    // worker's allocator) and less the epoch's last (norm calibration).
    const all = s.training.step_seconds;
    const steps = all.slice(1, -1);
    console.log(JSON.stringify({ what: "fine-tune step", threads: Number(threads), worker_threads: s.worker_threads, steps, median_s: median(steps), epoch_end_s: all[all.length - 1] }));
  }
  await browser.close();
  if (errors.length) console.error(`console errors: ${errors.join("\n")}`);
}

main().catch((e) => {
  console.error(`web compute bench failed: ${e.message}`);
  process.exit(1);
});
