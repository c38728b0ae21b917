// The session kept in this browser (IndexedDB): the photo, the annotation, the estimation
// settings and the layers, saved a moment after each change and restored on the next visit.

import { restoredAnnotation } from '../annotation.ts';
import type { App } from '../context.ts';
import { DEFAULT_LAYERS, type Layers } from '../overlay.ts';
import { loadSession, saveSession } from '../storage.ts';
import { renderLayers } from './canvas-view.ts';
import { readEstimateSettings, writeEstimateSettings, type EstimateSettings } from './estimate-settings.ts';

/** What a session keeps: the estimation settings and the layers. */
type Settings = EstimateSettings & { layers?: Layers };

export function installSession(app: App): { restore(): Promise<void> } {
  const { state, history } = app;
  let timer: ReturnType<typeof setTimeout> | undefined;
  let chain: Promise<void> = Promise.resolve();
  app.persist = () => {
    clearTimeout(timer);
    timer = setTimeout(() => {
      const photo = state.photo;
      const settings: Settings = { ...readEstimateSettings(), layers: state.layers };
      const session = { photo: photo ? { name: photo.name, bytes: photo.bytes } : null, annotation: history.state, settings };
      chain = chain.then(() => saveSession(session)).catch((e) => app.say(`could not keep the session in this browser: ${(e as Error).message}`, 'error'));
    }, 250);
  };

  const restore = async () => {
    const session = await loadSession().catch(() => undefined);
    if (!session) return;
    const settings = session.settings as Partial<Settings> | undefined;
    if (settings) {
      writeEstimateSettings(settings);
      if (settings.layers) state.layers = { ...DEFAULT_LAYERS, ...settings.layers };
      renderLayers(app);
    }
    history.reset(restoredAnnotation(session.annotation));
    if (session.photo) await app.openPhoto(session.photo.bytes, session.photo.name, { keepAnnotation: true });
    app.say(session.photo ? `restored ${session.photo.name} and its annotation` : 'restored the annotation');
  };
  return { restore };
}
