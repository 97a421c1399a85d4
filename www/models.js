// The current model of the driving panel: trained in the page, loaded from a file, the shipped
// pretrained one, or the one kept across reloads (IndexedDB); its download, and what drives
// with it (Drive, drive this demo, Compare with the shipped GAIL).
import { Agent } from '../pkg/triple_gail.js';
import { $, viewDemos, driveModel, compareModels, setCommandMeasure } from './view/index.js';
import { showError, download, keepModel, keptModel } from './ui.js';
import { loadDemos, demosForWatch } from './demos.js';

const model = { bytes: null, name: null }; // name: its algorithm or file, the download's name

/** The current model's bytes, or null. */
export const modelBytes = () => model.bytes;

/** Make `bytes` the current model, called `name` (its download is `name.bin`), with `status`
 * on the training line; `keep` keeps it across reloads under that label; `commanded` is its
 * commanded report where its training ended with one (i80-intent), shown beside the command
 * buttons while it drives. */
export function setModel(bytes, name, status, keep = null, commanded = null) {
  model.bytes = bytes;
  model.name = name;
  setCommandMeasure(commanded);
  $('drive').disabled = false;
  $('drive-this').disabled = viewDemos() == null || $('demo').disabled; // the picker's set
  $('save-model').disabled = false;
  $('train-status').textContent = status;
  if (keep) keepModel(bytes, keep).catch((e) => showError(e.message, 'keeping the model'));
}

$('save-model').addEventListener('click', () => download(model.bytes, `${model.name ?? 'model'}.bin`));
$('load-model').addEventListener('change', async (e) => {
  const f = e.target.files[0];
  if (!f) return;
  try {
    const bytes = new Uint8Array(await f.arrayBuffer());
    Agent.load(bytes).free(); // throws on a corrupted or foreign file
    setModel(bytes, f.name.replace(/\.bin$/, ''), `loaded ${f.name} (${bytes.length} bytes)`, f.name);
  } catch (err) {
    showError(err.message, f.name, $('load-model'));
  }
});

/** A shipped model's bytes (www/models/, see its README). */
async function shipped(file) {
  const r = await fetch(new URL(`./models/${file}`, import.meta.url));
  if (!r.ok) throw new Error(`models/${file}: HTTP ${r.status}`);
  return new Uint8Array(await r.arrayBuffer());
}

/** The current model drives the set it was trained on (if the page trained it), from the
 * first test demonstration. */
export async function driveCurrent() {
  await loadDemos(true);
  driveModel(model.bytes);
}
/** The pretrained model (trained by the documented command, www/models/README.md) becomes the
 * current one and drives the synthetic benchmark's test demonstrations (the shipped first ones
 * until the Worker has built the rest), so a visitor sees a good driver without training first. */
export async function watchPretrained() {
  const [bytes] = await Promise.all([shipped('triple-gail-web.bin'), demosForWatch()]);
  setModel(bytes, 'triple-gail-web', `pretrained model (${bytes.length} bytes): Triple-GAIL, web preset, seed 1`);
  driveModel(bytes);
}
$('pretrained').addEventListener('click', () => {
  watchPretrained().catch((e) => showError(e.message, 'pretrained model', $('pretrained')));
});
$('drive').addEventListener('click', () => {
  driveCurrent().catch((e) => showError(e.message, 'drive', $('drive')));
});
$('drive-this').addEventListener('click', () => {
  try {
    driveModel(model.bytes, Number($('demo').value));
  } catch (e) {
    showError(e.message, 'drive this demo', $('drive-this'));
  }
});
// Compare: the two shipped models on the same test demonstrations, Triple-GAIL on the road and
// GAIL as its ghost.
$('compare').addEventListener('click', async () => {
  try {
    const [tg, gail] = await Promise.all([shipped('triple-gail-web.bin'), shipped('gail-web.bin')]);
    await loadDemos();
    compareModels([{ name: 'Triple-GAIL', bytes: tg }, { name: 'GAIL', bytes: gail }]);
  } catch (e) {
    showError(e.message, 'compare', $('compare'));
  }
});

/** The model kept by the last visit becomes the current one, if there is one and it loads. */
export async function restoreKept() {
  const kept = await keptModel().catch(() => null);
  if (!kept) return;
  try {
    Agent.load(kept.bytes).free();
    const name = String(kept.label).split(',')[0].replace(/\.bin$/, '');
    setModel(kept.bytes, name, `restored the last model (${kept.label}, ${kept.bytes.length} bytes)`);
  } catch (e) {
    showError(e.message, 'the kept model');
  }
}
