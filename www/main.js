// The page's boot: the wasm package and the core's names, the simulation view (view/), the
// training form (training.js), models (models.js), the view's demonstrations (demos.js),
// uploads (uploads.js) and the Mini-RTS panel (rts.js); and the first screen's three actions.
import init, { variants } from '../pkg/triple_gail.js';
import { $, startView } from './view/index.js';
import { initRts } from './rts.js';
import { catchAll, showError } from './ui.js';
import { loadCore } from './core.js';
import { loadDemos } from './demos.js';
import { modelBytes, watchPretrained, restoreKept } from './models.js';
import { initTraining, isTraining } from './training.js';
import './uploads.js';

catchAll();
const status = $('status');

let booted = false;
try {
  await init();
  const core = loadCore();
  initTraining(core.ranges, variants());
  startView(modelBytes);
  initRts();
  booted = true;
} catch (e) {
  status.textContent = `error: ${e.message}`;
  showError(e.message, 'start');
}

// The first screen's three actions. A Watch click is acknowledged beside the button, with the
// seconds it has waited, until the car moves (it drives the shipped first-drive demonstrations
// while the Worker builds the benchmark).
const watchHint = $('start-watch').nextElementSibling;
const watchHintText = watchHint.textContent;
let watchWaiting = false;
$('start-watch').addEventListener('click', async () => {
  if (watchWaiting) return;
  watchWaiting = true;
  const t0 = performance.now();
  const tick = () => {
    watchHint.textContent = `starting: reading the model and its first test demonstrations `
      + `(${((performance.now() - t0) / 1000).toFixed(0)} s so far)`;
  };
  tick();
  const timer = setInterval(tick, 250);
  try {
    await watchPretrained();
  } catch (e) {
    showError(e.message, 'pretrained model', $('start-watch'));
  } finally {
    clearInterval(timer);
    watchWaiting = false;
    watchHint.textContent = watchHintText;
  }
});
$('start-train').addEventListener('click', () => {
  $('preset').value = 'web';
  $('iterations').value = '30';
  // no scroll: the run's progress shows under this button, beside the road
  if (!isTraining()) $('train').click();
});
$('start-drive').addEventListener('click', () => {
  if ($('drive-keyboard').getAttribute('aria-pressed') !== 'true') $('drive-keyboard').click();
});

// The last model trained or loaded here survives a reload (IndexedDB); the page is ready after.
if (booted) {
  await restoreKept();
  status.textContent = 'ready';
  // the demonstrations the first action needs are built now, in the Worker, not after its click
  // (Watch does not wait for them: it drives the shipped first six until they arrive)
  loadDemos(false, true).catch((e) => {
    watchHint.textContent = `the demonstrations could not be built: ${e.message}`;
    showError(e.message, 'demonstrations');
  });
}
