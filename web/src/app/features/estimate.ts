// Running the estimation: the Run and Cancel buttons, the progress bar per cable and per
// critique iteration, and the result summary. One AbortSignal per run; cancelling stops
// the worker, which the next run replaces without decoding the photo again.

import { CancelledError, PAPER_PIPELINE } from '../../engine/driver.ts';
import { errorText, type App } from '../context.ts';
import { $ } from '../dom.ts';
import type { WorkerOptions } from '../protocol.ts';
import { readEstimateSettings, workerOptions } from './estimate-settings.ts';

export function installEstimate(app: App): void {
  const { state } = app;
  let runAbort: AbortController | null = null;

  const setRunning = (on: boolean) => {
    $<HTMLButtonElement>('run').disabled = on;
    $<HTMLButtonElement>('cancel').disabled = !on;
  };

  app.runEstimate = async () => {
    if (runAbort) return;
    if (!state.photo) return app.say('open a photo first', 'error');
    const spec = app.currentSpec();
    if (!spec) return;
    let options: WorkerOptions;
    try {
      options = workerOptions(readEstimateSettings());
    } catch (e) {
      return app.say(errorText(e), 'error');
    }
    const abort = (runAbort = new AbortController());
    setRunning(true);
    const total = spec.cables.length - (spec.exclude?.length ?? 0);
    const progress = $<HTMLProgressElement>('progress');
    const progressText = $('progress-text');
    progress.hidden = false;
    progress.max = total;
    progress.value = 0;
    progressText.textContent = `estimating 0 / ${total}…`;
    app.say('');
    try {
      const out = await app.engine.estimate(spec, options, (p) => {
        if (p.type === 'iteration') {
          // Within a cable: a sixth of the bar per critique iteration (at most 6, Section 3.4).
          progress.value = p.index + Math.min(p.iteration, 6) / 6;
          progressText.textContent = `cable ${p.index + 1} / ${p.total} (${p.id}): iteration ${p.iteration}${p.problem ? `, ${p.problem} → ${p.action || 'no action'}` : ', no problem found'}`;
          return;
        }
        progress.value = p.done;
        progressText.textContent = `cable ${p.done} / ${p.total}: ${p.id} ${p.status} after ${p.iterations} iteration(s)`;
      }, abort.signal);
      state.output = out;
      state.outputSpec = spec;
      const ok = out.result.cables.filter((c) => c.status === 'ok').length;
      $('result-summary').textContent = `${ok} / ${out.result.cables.length} cables ok`;
      // Free cables are always followed forward along their tangent (the result says fwp).
      const algorithm = out.result.free_cables ? 'free cables, FWP along the tangent' : options.algorithm.toUpperCase();
      const mode = `${algorithm}${options.critique ? '-C' : ''}, ${options.pxPerD} px/D${options.pipeline === PAPER_PIPELINE ? ", the paper's method" : ''}`;
      progressText.textContent = `done in ${out.result.elapsed_ms.toFixed(0)} ms (${mode})`;
      if (out.result.notices?.length) app.say(out.result.notices.join('; '));
      app.setExportsEnabled(true);
    } catch (e) {
      if (e instanceof CancelledError) progressText.textContent = 'cancelled';
      else app.say(`estimation failed: ${errorText(e)}`, 'error');
    } finally {
      runAbort = null;
      setRunning(false);
      progress.hidden = true;
      app.renderPanel();
      app.redraw();
    }
  };

  $('run').addEventListener('click', () => void app.runEstimate());
  $('cancel').addEventListener('click', () => runAbort?.abort());
  for (const id of ['algorithm', 'critique', 'px-per-d', 'thr1', 'thr2', 'thr3', 'canny-low', 'canny-high', 'paper']) $(id).addEventListener('change', () => app.persist());
}
