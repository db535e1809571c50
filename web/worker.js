// A job's web worker, handed the page's messages. Where the page is
// cross-origin isolated (shared memory), the threaded module runs the job
// on a pool of workers, one a core; elsewhere, or if that module cannot
// start, the single-threaded one does. Messages that come while a module
// loads wait their turn.
const early = [];
self.onmessage = (e) => early.push(e.data);

// `worker.js?one`: a job that does not compute on threads (reading a
// file); `?threads=N`: a pool of N (the page's own `?threads=N`).
const params = new URL(self.location.href).searchParams;
const one = params.has("one");

async function threaded() {
  const cores = Number(params.get("threads")) || navigator.hardwareConcurrency || 1;
  if (one || !self.crossOriginIsolated || cores < 2) return null;
  try {
    const m = await import("./travlab_worker_mt.js");
    await m.default();
    await m.initThreadPool(cores);
    return m;
  } catch (e) {
    console.warn("travlab: the threaded worker did not start, one thread instead:", e);
    return null;
  }
}

async function single() {
  const m = await import("./travlab_worker.js");
  await m.default();
  return m;
}

const wasm = (await threaded()) ?? (await single());
self.onmessage = (e) => wasm.worker_message(e.data);
for (const data of early) wasm.worker_message(data);
