// Headless Chromium on the web build, driven as a user would: the app's
// state and widgets come from `window.travlab` (the page opened with
// `?automation`), input from synthetic mouse and keyboard events.
const fs = require("fs");
const path = require("path");
const tools = process.env.TRAVLAB_TOOLS || path.join(process.env.HOME, ".cache/travlab-tools");
const { chromium } = require(path.join(tools, "node_modules/playwright-core"));

function fail(msg) {
  throw new Error(msg);
}

// A browser and a page whose console errors land in `errors`.
async function open(errors) {
  const browser = await chromium.launch({
    executablePath: process.env.CHROMIUM || "/usr/bin/chromium",
    headless: true,
    args: ["--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--ignore-gpu-blocklist"],
  });
  const context = await browser.newContext({ viewport: { width: 1280, height: 800 }, acceptDownloads: true });
  const page = await context.newPage();
  const watch = (what) => (m) => {
    if (m.type() === "error") errors.push(`${what}: ${m.text()}`);
  };
  page.on("console", watch("page"));
  page.on("pageerror", (e) => errors.push(`page: ${e}`));
  page.on("worker", (w) => w.on("console", watch("worker")));
  return { browser, page, app: new App(page) };
}

class App {
  constructor(page) {
    this.page = page;
  }

  state() {
    return this.page.evaluate(() => (window.travlab && window.travlab.state) || null);
  }

  widgets() {
    return this.page.evaluate(() => (window.travlab && window.travlab.widgets) || []);
  }

  // Waits until `test` holds of the app's state; an error the app shows fails.
  async until(what, test, seconds) {
    const start = Date.now();
    for (;;) {
      const s = await this.state();
      if (s && test(s)) return s;
      if (s && s.errors.length) fail(`${what}: the app says ${JSON.stringify(s.errors)}`);
      if (Date.now() - start > seconds * 1000) fail(`${what}: not within ${seconds} s; state ${JSON.stringify(s)}`);
      await this.page.waitForTimeout(100);
    }
  }

  // The `nth` widget labelled `label` (else whose label starts so), top to bottom.
  async widget(label, nth = 0, seconds = 5) {
    for (let i = 0; i < seconds * 10; i++) {
      const all = (await this.widgets()).sort((a, b) => a.y - b.y || a.x - b.x);
      const exact = all.filter((w) => w.label === label);
      const found = exact.length ? exact : all.filter((w) => w.label.startsWith(label));
      if (found.length > nth) return found[nth];
      await this.page.waitForTimeout(100);
    }
    fail(`no widget "${label}" among ${JSON.stringify((await this.widgets()).map((w) => w.label))}`);
  }

  async click(label, nth = 0, seconds = 5) {
    const w = await this.widget(label, nth, seconds);
    await this.page.mouse.click(w.x, w.y);
    await this.page.waitForTimeout(150);
  }

  // A click the frame in flight may miss (egui reads input once a frame)
  // is made again.
  async download(label) {
    for (let i = 0; i < 4; i++) {
      const got = this.page.waitForEvent("download", { timeout: 5000 }).catch(() => null);
      await this.click(label);
      const d = await got;
      if (d) return d;
    }
    fail(`"${label}" gave no download`);
  }

  // A press, a drag of (dx, dy) in 12 moves, a release.
  async drag(x0, y0, dx, dy) {
    const mouse = this.page.mouse;
    await mouse.move(x0, y0);
    await mouse.down();
    for (let i = 1; i <= 12; i++) {
      await mouse.move(x0 + (dx * i) / 12, y0 + (dy * i) / 12);
      await this.page.waitForTimeout(30);
    }
    await mouse.up();
  }

  // The keys of the autosaves the page keeps (IndexedDB "travlab", its
  // "meta" store).
  autosaveKeys() {
    return this.page.evaluate(
      () =>
        new Promise((resolve, reject) => {
          const open = indexedDB.open("travlab");
          open.onerror = () => reject(open.error);
          open.onsuccess = () => {
            const db = open.result;
            if (!db.objectStoreNames.contains("meta")) return resolve([]);
            const req = db.transaction("meta").objectStore("meta").getAllKeys();
            req.onsuccess = () => resolve(req.result);
            req.onerror = () => reject(req.error);
          };
        }),
    );
  }

  // Opens the training panel and sets the fine-tune to its least, one
  // epoch (its epochs are the second "epochs": a new model's is first),
  // by dragging the value far left.
  async oneEpochFineTune() {
    await this.click("Model");
    await this.click("Train / fine-tune");
    const epochs = await this.widget("epochs", 1);
    const mouse = this.page.mouse;
    await mouse.move(epochs.x, epochs.y);
    await mouse.down();
    for (let i = 1; i <= 10; i++) {
      await mouse.move(epochs.x - 40 * i, epochs.y);
      await this.page.waitForTimeout(30);
    }
    await mouse.up();
    await this.page.waitForTimeout(300);
    const set = await this.widget("epochs", 1);
    if (set.value !== 1) fail(`the fine-tune's epochs are ${set.value}, not 1`);
  }

  // The frames the page drew in `ms` and the longest wait between two
  // (while `during` runs, if given).
  async frames(ms = 3000, during = null) {
    const counted = this.page.evaluate(
      (ms) =>
        new Promise((resolve) => {
          let frames = 0;
          let longest = 0;
          const start = performance.now();
          let last = start;
          const tick = (now) => {
            longest = Math.max(longest, now - last);
            last = now;
            frames++;
            if (now - start < ms) requestAnimationFrame(tick);
            else resolve({ frames, longest_gap_ms: Math.round(longest), mean_frame_ms: Math.round((now - start) / frames) });
          };
          requestAnimationFrame(tick);
        }),
      ms,
    );
    if (during) await during();
    return counted;
  }
}

// Runs a test's `main`. Passing, it prints `passed(figures)`; failing, it
// says why with the console's errors, screenshots the page it was on
// (`page()`) as OUT/SHOT, writes the figures so far with the failure to
// OUT/FIGURES when given, and exits 1.
function run(main, { what, out, figures, errors, page, shot, figuresFile, passed = (f) => JSON.stringify(f) }) {
  main().then(
    () => console.log(passed(figures)),
    async (e) => {
      console.error(`${what} failed: ${e.message}`);
      const current = page();
      if (current) await current.screenshot({ path: path.join(out, shot) }).catch(() => {});
      console.error(`console: ${errors.join("\n")}`);
      if (figuresFile)
        fs.writeFileSync(
          path.join(out, figuresFile),
          JSON.stringify({ ...figures, failed: e.message, errors }, null, 2),
        );
      process.exit(1);
    },
  );
}

module.exports = { open, fail, run };
