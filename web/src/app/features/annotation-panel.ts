// The connector and cable annotation panel: connector width and cable diameter, the corner
// readout, exit side, the cable table with the selected cable's details, undo and redo.

import { addCable, clearViaPoints, flipExitSide, moveCable, removeCable, setDiameter, setDiameterPx, setKind, setWidth, updateCable, type Annotation, type AnnotationKind } from '../annotation.ts';
import type { App } from '../context.ts';
import { $, el } from '../dom.ts';
import { cableDetails, cableRow } from './cable-table.ts';

export function installAnnotationPanel(app: App): void {
  const { history, state } = app;

  const select = (id: string | null) => {
    state.selected = id;
    app.renderPanel();
    app.redraw();
  };

  const renderDetails = () => {
    const details = $('details');
    const res = state.output?.result.cables.find((c) => c.id === state.selected);
    if (!state.selected) details.textContent = 'Select a cable row to see its status, iterations and the critique\'s history.';
    else if (!res) details.textContent = `${state.selected}: not estimated yet.`;
    else {
      const draft = history.state.cables.find((c) => c.id === state.selected);
      const id = state.selected;
      const fixing = state.mode === 'via';
      const free = history.state.kind === 'free';
    const fix = el('button', { type: 'button', 'data-testid': 'via-mode', title: 'click on the photo where this cable really runs; it is estimated again through each point' }, fixing ? 'Done fixing' : 'Fix through a point…');
      fix.addEventListener('click', () => app.setMode(fixing ? 'idle' : 'via'));
      const row = el('div', { class: 'via' }, ...(free ? [] : [fix]));
      const n = draft?.via_px.length ?? 0;
      if (n) {
        const clear = el('button', { type: 'button', 'data-testid': 'via-clear' }, `Clear ${n} point${n > 1 ? 's' : ''}`);
        clear.addEventListener('click', () => {
          history.apply(clearViaPoints(id));
          void app.runEstimate();
        });
        row.append(' ', clear);
      }
      details.replaceChildren(...cableDetails(res), row);
    }
  };

  const render = (a: Annotation) => {
    const width = $<HTMLInputElement>('width-mm');
    const diameter = $<HTMLInputElement>('diameter-mm');
    if (document.activeElement !== width) width.value = String(a.width_mm);
    if (document.activeElement !== diameter) diameter.value = String(a.cable_diameter_mm);
    const diameterPx = $<HTMLInputElement>('diameter-px');
    if (document.activeElement !== diameterPx) diameterPx.value = String(a.cable_diameter_px);
    $<HTMLSelectElement>('kind').value = a.kind;
    $('free-fields').hidden = a.kind !== 'free';
    $('harness-fields').hidden = a.kind === 'free';
    const f = a.first_corner;
    const s = a.second_corner;
    $('corners-readout').textContent =
      `first corner ${f ? `(${f[0].toFixed(0)}, ${f[1].toFixed(0)})` : '—'}, second ${s ? `(${s[0].toFixed(0)}, ${s[1].toFixed(0)})` : '—'}; exit side: ${a.exit_side}`;
    $<HTMLButtonElement>('undo').disabled = !history.canUndo;
    $<HTMLButtonElement>('redo').disabled = !history.canRedo;

    const tbody = $('cable-rows');
    const focusKey = (document.activeElement as HTMLElement | null)?.dataset.key;
    tbody.replaceChildren(
      ...a.cables.map((c, index) =>
        cableRow(c, index, {
          result: state.output?.result.cables.find((r) => r.id === c.id),
          selected: c.id === state.selected,
          picking: state.pickTarget === c.id,
          select: () => select(state.selected === c.id ? null : c.id),
          edit: (change) => history.apply(updateCable(c.id, change)),
          remove: () => history.apply(removeCable(c.id)),
          move: (from) => history.apply(moveCable(from, index)),
          pick: () => {
            if (!state.photo) return app.say('open a photo first to pick colours on it', 'error');
            state.pickTarget = state.pickTarget === c.id ? null : c.id;
            app.setMode(state.pickTarget ? 'pick' : 'idle');
            app.renderPanel();
          },
          refuse: (message) => app.say(message, 'error'),
        }),
      ),
    );
    if (focusKey) [...tbody.querySelectorAll<HTMLElement>('[data-key]')].find((e) => e.dataset.key === focusKey)?.focus();
    renderDetails();
  };
  app.renderPanel = () => render(history.state);

  history.subscribe((a) => {
    render(a);
    app.persist();
    app.redraw();
  });

  const numberField = (id: string, edit: (v: number) => ReturnType<typeof setWidth>, what: string) =>
    $<HTMLInputElement>(id).addEventListener('change', (ev) => {
      const input = ev.target as HTMLInputElement;
      const v = Number(input.value);
      if (!(v > 0)) return app.say(`${what} must be a positive number of mm, got "${input.value}"`, 'error');
      history.apply(edit(v));
    });
  numberField('width-mm', setWidth, 'the connector width');
  numberField('diameter-mm', setDiameter, 'the cable diameter');
  $<HTMLInputElement>('diameter-px').addEventListener('change', (ev) => {
    const input = ev.target as HTMLInputElement;
    const v = Number(input.value);
    if (!(v > 0)) return app.say(`the cable diameter must be a positive number of px, got "${input.value}"`, 'error');
    history.apply(setDiameterPx(v));
  });
  $<HTMLSelectElement>('kind').addEventListener('change', (ev) => {
    app.setMode('idle');
    history.apply(setKind((ev.target as HTMLSelectElement).value as AnnotationKind));
  });
  $('mode-ends').addEventListener('click', () => {
    if (!state.photo) return app.say('open a photo first, then click the cables\' ends on it', 'error');
    app.setMode(state.mode === 'ends' ? 'idle' : 'ends');
  });
  $('flip-exit').addEventListener('click', () => history.apply(flipExitSide));
  $('add-cable').addEventListener('click', () => history.apply(addCable()));
  $('undo').addEventListener('click', () => history.undo());
  $('redo').addEventListener('click', () => history.redo());
  window.addEventListener('keydown', (ev) => {
    if ((ev.target as HTMLElement).closest('input,textarea,select')) return;
    const mod = ev.ctrlKey || ev.metaKey;
    if (mod && ev.key.toLowerCase() === 'z') {
      ev.preventDefault();
      if (ev.shiftKey) history.redo();
      else history.undo();
    } else if (mod && ev.key.toLowerCase() === 'y') {
      ev.preventDefault();
      history.redo();
    }
  });
}
