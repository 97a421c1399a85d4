// Page-wide UI helpers: the error panel every exception reaches, and saving a model file.

const panel = () => document.getElementById('error-panel');

/** Show `message` (with an optional context) in the error panel, and beside the control `near`
 * that caused it where given (where the user is looking). */
export function showError(message, context = '', near = null) {
  const p = panel();
  const text = context ? `${context}: ${message}` : message;
  // the same error again is counted on its line, not listed twice
  const same = [...p.querySelectorAll('li')].find((l) => l.dataset.text === text);
  if (same) {
    same.dataset.count = String(Number(same.dataset.count) + 1);
    same.textContent = `${text} (${same.dataset.count} times)`;
  } else {
    const li = document.createElement('li');
    li.dataset.text = text;
    li.dataset.count = '1';
    li.textContent = text;
    p.querySelector('ul').append(li);
  }
  p.hidden = false;
  if (near) {
    let e = near.nextElementSibling;
    if (!e?.classList.contains('field-error')) {
      e = document.createElement('span');
      e.className = 'field-error';
      e.setAttribute('role', 'alert');
      near.after(e);
    }
    e.textContent = message;
  }
}

/** Clear the message beside `near` (its action has since worked). */
export function clearError(near) {
  const e = near.nextElementSibling;
  if (e?.classList.contains('field-error')) e.remove();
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

/** The model kept across reloads, in IndexedDB (`triple-gail` / `models` / `last`). */
function db() {
  return new Promise((ok, fail) => {
    const r = indexedDB.open('triple-gail', 1);
    r.onupgradeneeded = () => r.result.createObjectStore('models');
    r.onsuccess = () => ok(r.result);
    r.onerror = () => fail(r.error);
  });
}

/** Keep `bytes` (with a `label` saying what it is) as the last model. */
export async function keepModel(bytes, label) {
  const d = await db();
  await new Promise((ok, fail) => {
    const tx = d.transaction('models', 'readwrite');
    tx.objectStore('models').put({ bytes, label, savedAt: Date.now() }, 'last');
    tx.oncomplete = ok;
    tx.onerror = () => fail(tx.error);
  });
  d.close();
}

/** The last kept model, `{ bytes, label, savedAt }`, or null. */
export async function keptModel() {
  const d = await db();
  const v = await new Promise((ok, fail) => {
    const r = d.transaction('models').objectStore('models').get('last');
    r.onsuccess = () => ok(r.result ?? null);
    r.onerror = () => fail(r.error);
  });
  d.close();
  return v;
}
