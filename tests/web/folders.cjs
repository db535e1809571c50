// Folders in the web build, in headless Chromium, as a user gives them:
// the bundled scene set picked as a folder (`<input webkitdirectory>`),
// counted, trained-from and one of its scenes opened from the list; then a
// folder of scans dropped on the page (its entries walked as
// `webkitGetAsEntry` gives them), walked with PageDown and PageUp, the
// scan left keeping its labels and the next one showing the model's
// suggestions. Figures go to OUT/web-folders.json.
//
// node tests/web/folders.cjs URL OUT_DIR SCENE_SET_DIR
const path = require("path");
const fs = require("fs");
const { open, fail, run } = require("./page.cjs");

const [url, out, setDir] = process.argv.slice(2);
const figures = {};
const errors = [];
let current = null;

// Drops a folder "drive" of three of the sample's scans, a note and a
// subfolder, as a browser's drop hands a folder over: an entry to walk.
function dropFolder() {
  return current.evaluate(async () => {
    const get = async (u) => new File([await (await fetch(u)).arrayBuffer()], u.split("/").pop());
    const scans = await Promise.all([0, 1, 2].map((i) => get(`sample/query/query_00${i}.ply`)));
    const file = (f) => ({ isFile: true, isDirectory: false, name: f.name, file: (ok) => ok(f) });
    const dir = (name, children) => ({
      isFile: false,
      isDirectory: true,
      name,
      createReader() {
        let given = false;
        return {
          readEntries(ok) {
            ok(given ? [] : children);
            given = true;
          },
        };
      },
    });
    const root = dir("drive", [
      ...scans.map(file),
      file(new File(["x"], "notes.txt")),
      dir("deeper", [file(new File(["y"], "other.ply"))]),
    ]);
    // As a browser's: the folder among the files too, as a file no one can read.
    const transfer = {
      items: [{ kind: "file", type: "", webkitGetAsEntry: () => root }],
      files: [new File([], "drive")],
      types: ["Files"],
    };
    const e = new Event("drop", { bubbles: true, cancelable: true });
    Object.defineProperty(e, "dataTransfer", { value: transfer });
    document.querySelector("canvas").dispatchEvent(e);
  });
}

async function main() {
  const { browser, page, app } = await open(errors);
  current = page;
  const until = app.until.bind(app);
  await page.goto(url);
  let s = await until("the sample and its model", (s) => s.scenes >= 1 && s.model && s.query_scenes > 0, 60);

  // A scene set, picked as a folder.
  const pickStart = Date.now();
  const chooser = page.waitForEvent("filechooser", { timeout: 15000 });
  await app.click("Open folder… (Ctrl+Shift+O)");
  await (await chooser).setFiles(path.resolve(setDir));
  s = await until("the picked scene set, every scene counted", (s) => s.scene_set && s.scene_set.counted === 10, 60);
  figures.scene_set_read_s = (Date.now() - pickStart) / 1000;
  if (JSON.stringify(s.scene_set.scenes) !== "[6,2,2]") fail(`the set lists ${s.scene_set.scenes} query, support, eval scenes`);
  if (s.query_scenes !== 6 || s.support_scenes !== 2)
    fail(`training would learn from ${s.query_scenes} query and ${s.support_scenes} support scenes, not 6 and 2`);
  await app.click("eval/eval_000.ply");
  s = await until("a listed scene opened", (s) => s.scene === "eval_000.ply", 30);
  figures.listed_scene_points = s.points;

  // A folder of scans, dropped: a sequence.
  await dropFolder();
  s = await until("the dropped folder as a sequence", (s) => s.sequence === "scan 1 of 3: query_000.ply" && s.scene === "query_000.ply", 30);
  const before = s;
  await page.keyboard.press("b");
  await page.waitForTimeout(200);
  const { width, height } = page.viewportSize();
  await app.drag(width / 2 - 40, height / 2 + 40, 120, 10);
  s = await until("a stroke on the first scan", (s) => s.positive > before.positive, 10);
  const painted = s;
  const stepStart = Date.now();
  await page.keyboard.press("PageDown");
  s = await until("the next scan, with the model's suggestions", (s) => s.sequence.startsWith("scan 2 of 3") && s.suggested > 0, 300);
  figures.step_to_suggestions_s = (Date.now() - stepStart) / 1000;
  figures.suggested = s.suggested;
  const keys = await app.autosaveKeys();
  if (!keys.includes("travlab.autosave/drive/query_000.ply")) fail(`the scan left kept no labels: ${keys}`);
  await page.keyboard.press("PageUp");
  s = await until("back on the first scan, its labels offered", (s) => s.sequence.startsWith("scan 1 of 3") && s.recovery_offered, 30);
  await app.click("Recover");
  await until("the first scan's stroke back", (s) => s.positive === painted.positive, 10);
  // The frame after the recovery, for the screenshot.
  await page.waitForTimeout(1000);

  await page.screenshot({ path: path.join(out, "web-folders.png") });
  figures.console_errors = errors;
  fs.writeFileSync(path.join(out, "web-folders.json"), JSON.stringify(figures, null, 2));
  await browser.close();
  if (errors.length) fail(`console errors: ${errors.join("\n")}`);
}

run(main, { what: "web folders test", out, figures, errors, page: () => current, shot: "folders-failure.png", passed: (f) => `web folders test passed: ${JSON.stringify(f)}` });
