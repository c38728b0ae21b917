// The app: creates the shared context and installs one feature after another, each owning
// its DOM and listeners (features/). State lives in the context; this file only wires.

import { createApp, errorText } from './context.ts';
import { dropZone } from './dom.ts';
import { installAnnotationPanel } from './features/annotation-panel.ts';
import { installCanvasView } from './features/canvas-view.ts';
import { installEstimate } from './features/estimate.ts';
import { DEFAULT_ESTIMATE_SETTINGS, writeEstimateSettings } from './features/estimate-settings.ts';
import { installExportButtons } from './features/export-buttons.ts';
import { installLive } from './features/live.ts';
import { installPhoto } from './features/photo.ts';
import { installPointer } from './features/pointer.ts';
import { installSession } from './features/session.ts';
import { installSpecLibrary } from './features/spec-library.ts';

const app = createApp();
writeEstimateSettings(DEFAULT_ESTIMATE_SETTINGS);
installCanvasView(app);
installPointer(app);
installAnnotationPanel(app);
installExportButtons(app);
installEstimate(app);
const session = installSession(app);
const photos = installPhoto(app);
const specs = installSpecLibrary(app);
installLive(app);

// A dropped file: a spec when it is JSON, else a photo.
dropZone(app.stage, 'Files', 'dragover', (data) => {
  const f = data.files[0];
  if (f) void (f.name.endsWith('.json') ? specs.openSpecFile(f) : photos.openFile(f));
});

async function start(): Promise<void> {
  app.renderPanel();
  void specs.refreshLibrary();
  app.engine.ready.catch((e) => app.say(errorText(e), 'error'));
  if (new URLSearchParams(location.search).has('demo')) return photos.loadDemo(true);
  await session.restore();
}

if ('serviceWorker' in navigator && import.meta.env.PROD) {
  navigator.serviceWorker.register(`${import.meta.env.BASE_URL}sw.js`).catch((e) => console.warn('service worker not registered', e));
}

void start();
