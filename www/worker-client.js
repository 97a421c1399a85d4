// The one way the page starts the module Worker (trainer-worker.js, whose head comment is the
// protocol). Each panel opens its own (the driving form and the Mini-RTS panel can train at once)
// and gets the Worker's messages, its reported errors and its crashes through the same routing.
const URL_OF_WORKER = new URL('./trainer-worker.js', import.meta.url);

/**
 * Start a Worker: `onMessage(m)` receives every message but errors, `onError(message, context)`
 * both the errors the Worker reports ({ type: 'error' }) and a Worker that fails to load or run.
 */
export function openWorker(onMessage, onError) {
  const w = new Worker(URL_OF_WORKER, { type: 'module' });
  w.onmessage = (e) => (e.data.type === 'error' ? onError(e.data.message, e.data.context) : onMessage(e.data));
  w.onerror = (e) => onError(e.message || 'the Worker failed to start', 'worker');
  return w;
}
