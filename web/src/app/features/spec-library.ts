// Specs in and out: open a harness spec file, save the annotation as one, and the library of
// harness types kept in this browser. A spec that fails validation changes nothing.

import { isFreeSpec, type AnySpec } from '../../contract/types.ts';
import { parseJson, validateSpec } from '../../contract/validate.ts';
import { fromSpec, toSpec } from '../annotation.ts';
import { errorText, type App } from '../context.ts';
import { $ } from '../dom.ts';
import { download } from '../exports.ts';
import { deleteSpec, listSpecs, loadSpec, saveSpec } from '../storage.ts';

export function installSpecLibrary(app: App): { openSpecFile(file: File): Promise<void>; refreshLibrary(): Promise<void> } {
  const { history, state } = app;
  const library = $<HTMLSelectElement>('library');

  const applySpec = (spec: AnySpec, source: string) => {
    const photo = state.photo;
    const points = isFreeSpec(spec) ? spec.cables.map((c) => c.start_px) : [spec.connector.first_corner, spec.connector.second_corner];
    const outside = photo && points.some(([x, y]) => x < 0 || y < 0 || x >= photo.width || y >= photo.height);
    const what = isFreeSpec(spec) ? 'cable starts' : 'connector corners';
    if (photo && outside) app.say(`${source}: loaded, but its ${what} lie outside this ${photo.width} × ${photo.height} photo — move them`, 'error');
    else app.say(`${source}: ${spec.cables.length} ${isFreeSpec(spec) ? 'free ' : ''}cables loaded`);
    history.replace({ ...fromSpec(spec), image: photo?.name ?? spec.image ?? null });
  };

  const openSpecFile = async (file: File) => {
    try {
      applySpec(validateSpec(parseJson(await file.text(), file.name)), file.name);
    } catch (e) {
      app.say(`${file.name}: ${errorText(e)} — the current annotation is unchanged`, 'error');
    }
  };

  app.currentSpec = (opts) => {
    try {
      return toSpec(history.state);
    } catch (e) {
      if (!opts?.quiet) app.say(`the spec is not complete: ${errorText(e)}`, 'error');
      return null;
    }
  };

  const refreshLibrary = async () => {
    const names = await listSpecs().catch(() => [] as string[]);
    library.replaceChildren(new Option('Library…', ''), ...names.map((n) => new Option(n, n)));
  };

  $<HTMLInputElement>('spec-input').addEventListener('change', async (ev) => {
    const input = ev.target as HTMLInputElement;
    const f = input.files?.[0];
    if (f) await openSpecFile(f);
    input.value = '';
  });
  $('save-spec').addEventListener('click', () => {
    const spec = app.currentSpec();
    if (spec) download(`${app.baseName()}.harness.json`, JSON.stringify(spec, null, 2) + '\n', 'application/json');
  });
  $('library-save').addEventListener('click', async () => {
    const spec = app.currentSpec();
    if (!spec) return;
    const name = prompt('Name for this harness type in the library:', library.value || app.baseName());
    if (!name) return;
    await saveSpec(name, spec).then(
      () => app.say(`kept "${name}" in the library`),
      (e) => app.say(`could not keep the spec: ${(e as Error).message}`, 'error'),
    );
    await refreshLibrary();
    library.value = name;
  });
  library.addEventListener('change', async () => {
    const name = library.value;
    if (!name) return;
    const spec = await loadSpec(name).catch(() => undefined);
    if (!spec) return app.say(`"${name}" is not in the library any more`, 'error');
    try {
      applySpec(validateSpec(spec), `library "${name}"`);
    } catch (e) {
      app.say(`library "${name}": ${errorText(e)}`, 'error');
    }
  });
  $('library-delete').addEventListener('click', async () => {
    const name = library.value;
    if (!name) return app.say('choose a spec in the library first', 'error');
    await deleteSpec(name);
    await refreshLibrary();
    app.say(`removed "${name}" from the library`);
  });
  return { openSpecFile, refreshLibrary };
}
