// The web build's figures on scenes of growing size, in headless Chromium:
// load to first draw, the frames while orbiting, a brush stroke's select
// time. node tests/web/bench.cjs BASE_URL SCENE.ply...
const { open } = require("./page.cjs");

async function main() {
  const [base, ...scenes] = process.argv.slice(2);
  const errors = [];
  const { browser, page, app } = await open(errors);
  const rows = [];
  for (const scene of scenes) {
    await page.goto(`${base}?automation&scene=${encodeURIComponent(scene)}`);
    const s = await app.until(`${scene} drawn`, (s) => s.scenes >= 1 && s.first_draw_ms != null, 600);
    const { width, height } = page.viewportSize();
    const [cx, cy] = [width / 2, height / 2];
    const orbit = await app.frames(3000, () => app.drag(cx - 100, cy, 200, 40));
    await page.keyboard.press("b");
    await page.waitForTimeout(300);
    await app.drag(cx - 50, cy, 100, 10);
    await page.waitForTimeout(500);
    const after = await app.state();
    rows.push({ scene, points: s.points, first_draw_ms: Math.round(s.first_draw_ms), orbit, brush_select_ms: after.select_ms });
    console.log(JSON.stringify(rows[rows.length - 1]));
  }
  await browser.close();
  if (errors.length) console.error(`console errors: ${errors.join("\n")}`);
}

main().catch((e) => {
  console.error(`web bench failed: ${e.message}`);
  process.exit(1);
});
