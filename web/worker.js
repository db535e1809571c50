// A job's web worker: the same wasm module as the page, handed the page's
// messages. Messages that come while the module loads wait their turn.
import init, { worker_message } from "./travlab_worker.js";

const early = [];
self.onmessage = (e) => early.push(e.data);
await init();
self.onmessage = (e) => worker_message(e.data);
for (const data of early) worker_message(data);
