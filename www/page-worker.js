// The driving panel's one Worker, shared by the demonstrations (demos.js), the training form
// (training.js) and the uploads (uploads.js): each registers the messages and the errors it
// owns, and the Worker starts at the first use.
import { openWorker } from './worker-client.js';
import { showError } from './ui.js';

const handlers = new Map(); // message type -> handler
const errorHandlers = []; // [does this context belong to it, handler]
let fallback = null; // the errors no other handler owns
let worker = null;

/** Route the Worker's messages of `type` to `fn(message)`. */
export function handle(type, fn) {
  handlers.set(type, fn);
}
/** Route the Worker's errors whose context passes `owns(context)` to `fn(message, context)`
 * (the first owner wins); with `owns` null, `fn` takes the errors no owner claims (else they go
 * to the error panel). */
export function handleError(owns, fn) {
  if (owns) errorHandlers.push([owns, fn]); else fallback = fn;
}
/** The Worker, started on the first call. */
export function pageWorker() {
  if (!worker) {
    worker = openWorker((m) => handlers.get(m.type)?.(m), (message, context) => {
      const owner = errorHandlers.find(([owns]) => owns(context))?.[1] ?? fallback;
      if (owner) owner(message, context); else showError(message, context ?? 'worker');
    });
  }
  return worker;
}
/** Whether the Worker has started (a kept trainer can only live in a started one). */
export const workerStarted = () => worker != null;
