// Page-wide UI helpers: the error panel every exception reaches, and saving a model file.

const panel = () => document.getElementById('error-panel');

/** Show `message` (with an optional context) in the error panel. */
export function showError(message, context = '') {
  const p = panel();
  const li = document.createElement('li');
  li.textContent = context ? `${context}: ${message}` : message;
  p.querySelector('ul').append(li);
  p.hidden = false;
}

/** Route uncaught exceptions and rejected promises to the error panel. */
export function catchAll() {
  window.addEventListener('error', (e) => showError(e.message || String(e.error), 'uncaught'));
  window.addEventListener('unhandledrejection', (e) => showError(e.reason?.message ?? String(e.reason), 'unhandled'));
  panel().querySelector('button').addEventListener('click', () => {
    panel().querySelector('ul').replaceChildren();
    panel().hidden = true;
  });
}

/** Offer `bytes` as a download called `name`. */
export function download(bytes, name) {
  const url = URL.createObjectURL(new Blob([bytes], { type: 'application/octet-stream' }));
  const a = document.createElement('a');
  a.href = url;
  a.download = name;
  document.body.append(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(url), 1000);
}
