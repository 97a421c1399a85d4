// Demonstrations from NGSIM text: an uploaded file or the drive recorded in the view, labelled
// in the Worker; the resulting set's demonstrations listed, and "Keep" makes the Worker drop the
// ones not picked. The form's "uploaded" source then trains on them.
import { $, recordedDrive } from './view/index.js';
import { showError } from './ui.js';
import { pageWorker, handle, handleError } from './page-worker.js';

const RECORDED = 'my-drive.csv'; // the name a recorded drive is labelled under
$('record-to-demos').addEventListener('click', () => {
  $('ngsim-summary').textContent = 'labelling the recorded drive in the Worker...';
  // one drive is too short to hold out validation and test periods (each needs 13 s windows
  // with their time limit after them): its demonstrations all train, and the model is measured on them
  pageWorker().postMessage({ type: 'ngsim', text: recordedDrive(), location: 'synthetic-i80', name: RECORDED,
    recipe: { validationShare: 0, testShare: 0 } });
});
$('ngsim-file').addEventListener('change', async (e) => {
  const f = e.target.files[0];
  if (!f) return;
  $('ngsim-summary').textContent = `reading ${f.name} in the Worker...`;
  pageWorker().postMessage({ type: 'ngsim', text: await f.text(), location: $('ngsim-location').value, name: f.name });
});

// The uploaded set's demonstrations, all selected.
function showPicker(m) {
  const list = $('ngsim-demos');
  list.replaceChildren(...m.demos.map((d, i) => {
    const o = document.createElement('option');
    o.value = String(i);
    o.selected = true;
    o.textContent = `#${i} ${d.skill} (${d.split}, ${d.frames} frames)`;
    return o;
  }));
  $('ngsim-pick-label').hidden = m.length === 0;
  $('ngsim-pick').hidden = m.length === 0;
  $('ngsim-pick').dataset.name = m.name;
}
$('ngsim-pick').addEventListener('click', () => {
  const indices = [...$('ngsim-demos').selectedOptions].map((o) => Number(o.value));
  $('ngsim-summary').textContent = `keeping ${indices.length} demonstrations...`;
  pageWorker().postMessage({ type: 'pick', indices, name: $('ngsim-pick').dataset.name });
});
handle('ngsim-ready', (m) => {
  showPicker(m);
  const c = m.counts;
  const n = (s) => s.left + s.keep + s.right;
  // a recorded drive: say whose demonstrations these are and why a drive can give none of its own
  const recorded = m.name === RECORDED;
  $('ngsim-summary').textContent = `${m.name}: ${m.length} demonstrations (left ${c.all.left}, keep ${c.all.keep}, right ${c.all.right}; `
    + `train ${n(c.train)}, validation ${n(c.validation)}, test ${n(c.test)})`
    + (recorded ? '. Every car of the recording is labelled, yours among them: a car gives one demonstration, '
      + 'the window before it reaches the end of the road, labelled left or right when that window holds exactly one '
      + 'lane change, keep when it holds none, and dropped otherwise (two changes, or a car that queued), '
      + 'so a drive with two changes near its end adds no demonstration of yours' : '');
  const opt = $('demo-source').querySelector('option[value=uploaded]');
  opt.disabled = m.length === 0;
  if (m.length > 0) $('demo-source').value = 'uploaded';
});
// the errors of the messages that name a file (a refused file, a refused pick): the ones the
// demonstrations and the training form do not own
handleError(null, (message, context) => {
  showError(message, context === 'ngsim' || context?.includes('.') ? context : 'training', $('ngsim-file'));
  $('ngsim-summary').textContent = context === 'pick' ? `nothing kept: ${message}` : `the file was refused: ${message}`;
});
