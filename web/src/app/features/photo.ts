// Opening a photo: from the file input, a drop, a paste or the bundled demo. It is decoded
// in the worker (the same pixels as the command line); a photo that fails to decode leaves
// the previous one and the annotation as they were.

import { parseJson, validateSpec } from '../../contract/validate.ts';
import { fromSpec } from '../annotation.ts';
import { errorText, type App } from '../context.ts';
import { $ } from '../dom.ts';
import type { DecodedPhoto } from '../engine-client.ts';

/** Files above this size are refused before reading (a 50-megapixel JPEG is far smaller). */
const MAX_FILE_BYTES = 200 * 1024 * 1024;

const tooLarge = (name: string, bytes: number) => `${name}: the file is ${(bytes / 1e6).toFixed(0)} MB, more than the ${MAX_FILE_BYTES / 1e6} MB this app opens`;

export function installPhoto(app: App): { openFile(file: File): Promise<void>; loadDemo(run: boolean): Promise<void> } {
  const { state, history } = app;

  app.openPhoto = async (bytes, name, opts = {}) => {
    if (bytes.length > MAX_FILE_BYTES) {
      app.say(tooLarge(name, bytes.length), 'error');
      return false;
    }
    app.say(`decoding ${name}…`);
    let decoded: DecodedPhoto;
    try {
      // Decoding needs only the core, not opencv.js, which may still be loading.
      decoded = await app.engine.decode(bytes);
    } catch (e) {
      // The worker keeps the previous photo when a new one fails to decode.
      app.say(`${name}: ${errorText(e)}`, 'error');
      return false;
    }
    const bitmap = await createImageBitmap(new ImageData(decoded.rgba as Uint8ClampedArray<ArrayBuffer>, decoded.width, decoded.height));
    state.photo?.bitmap.close();
    state.photo = { ...decoded, name, bytes, bitmap };
    state.output = null;
    state.outputSpec = null;
    state.liveCorners = null;
    state.liveStarts = null;
    app.setExportsEnabled(false);
    $('result-summary').textContent = '';
    $('drop-hint').hidden = true;
    // The annotation stays (a harness type is often photographed again); only the image name follows the photo.
    if (!opts.keepAnnotation) history.apply((a) => ({ ...a, image: name }));
    app.fit();
    app.say(`${name}: ${decoded.width} × ${decoded.height} px${decoded.orientation > 1 ? `, EXIF orientation ${decoded.orientation} applied` : ''}`);
    app.persist();
    app.renderPanel();
    return true;
  };

  const openFile = async (file: File) => {
    if (file.type && !file.type.startsWith('image/')) return app.say(`${file.name}: not an image (${file.type}); open a JPEG, PNG or WebP photo`, 'error');
    if (file.size > MAX_FILE_BYTES) return app.say(tooLarge(file.name, file.size), 'error');
    await app.openPhoto(new Uint8Array(await file.arrayBuffer()), file.name);
  };

  /** The bundled demo: `demo` (a harness) or `free-demo` (free cables). */
  const loadDemo = async (run: boolean, name: 'demo' | 'free-demo' = 'demo') => {
    try {
      const base = import.meta.env.BASE_URL;
      const [img, spec] = await Promise.all([fetch(`${base}samples/${name}.png`), fetch(`${base}samples/${name}.harness.json`)]);
      if (!img.ok || !spec.ok) throw new Error('the bundled demo files are missing from this site');
      const specValue = validateSpec(parseJson(await spec.text(), `${name}.harness.json`));
      if (!(await app.openPhoto(new Uint8Array(await img.arrayBuffer()), `${name}.png`, { keepAnnotation: true }))) return;
      history.replace(fromSpec(specValue));
      if (run) await app.runEstimate();
    } catch (e) {
      app.say(`demo: ${errorText(e)}`, 'error');
    }
  };

  $<HTMLInputElement>('image-input').addEventListener('change', async (ev) => {
    const input = ev.target as HTMLInputElement;
    const f = input.files?.[0];
    if (f) await openFile(f);
    input.value = '';
  });
  $('load-demo').addEventListener('click', () => void loadDemo(true));
  $('load-free-demo').addEventListener('click', () => void loadDemo(true, 'free-demo'));
  window.addEventListener('paste', (ev) => {
    const f = [...(ev.clipboardData?.items ?? [])].find((i) => i.kind === 'file')?.getAsFile();
    if (f) void openFile(f);
  });
  return { openFile, loadDemo };
}
