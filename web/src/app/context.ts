// What the app's features share: the annotation history, the engine worker, the state of
// the page (photo, view, result, selection, layers, mode), and the few actions one feature
// asks of another. Each feature module owns its DOM and listeners and fills in the actions
// it provides; `main.ts` creates the context and installs the features.

import type { AnySpec, Vec2 } from '../contract/types.ts';
import { ContractError } from '../contract/validate.ts';
import { errorMessage, type EstimateOutput } from '../engine/driver.ts';
import { AnnotationHistory, EMPTY_ANNOTATION, type LiveStarts } from './annotation.ts';
import { $ } from './dom.ts';
import { EngineClient, type DecodedPhoto } from './engine-client.ts';
import { DEFAULT_LAYERS, LayerCache, type Layers } from './overlay.ts';
import type { Viewport } from './viewport.ts';

export interface PhotoState extends DecodedPhoto {
  name: string;
  bytes: Uint8Array;
  bitmap: ImageBitmap;
}

/** `via`: a click adds a point the selected cable passes through (`via_px`). */
export type Mode = 'idle' | 'corners' | 'pick' | 'via' | 'ends';

export interface AppState {
  photo: PhotoState | null;
  view: Viewport;
  /** The last estimation and the spec it was made for. */
  output: EstimateOutput | null;
  outputSpec: AnySpec | null;
  /** While live mode follows a connector that moved: its corners, drawn instead of the
   *  annotation's (`withLiveCorners`). */
  liveCorners: [Vec2, Vec2] | null;
  /** So with free cables' starts, by cable id. */
  liveStarts: LiveStarts | null;
  selected: string | null;
  layers: Layers;
  mode: Mode;
  /** The cable whose colour the next click on the photo picks. */
  pickTarget: string | null;
}

/** Actions a feature provides to the others (filled in by `install` of each feature). */
export interface AppActions {
  redraw(): void;
  fit(): void;
  renderPanel(): void;
  setMode(m: Mode): void;
  persist(): void;
  openPhoto(bytes: Uint8Array, name: string, opts?: { keepAnnotation?: boolean }): Promise<boolean>;
  runEstimate(): Promise<void>;
  /** The annotation as a spec, or null after saying what is missing (`quiet`: null without
   *  a word). */
  currentSpec(opts?: { quiet?: boolean }): AnySpec | null;
  setExportsEnabled(on: boolean): void;
}

export interface App extends AppActions {
  readonly history: AnnotationHistory;
  readonly engine: EngineClient;
  /** Rendered overlay layers, reused between frames. */
  readonly cache: LayerCache;
  readonly state: AppState;
  readonly canvas: HTMLCanvasElement;
  readonly stage: HTMLElement;
  say(text: string, kind?: 'info' | 'error'): void;
  /** The photo's name without its extension, for file names. */
  baseName(): string;
}

export const errorText = (e: unknown) => (e instanceof ContractError ? `${e.field}: ${e.reason}` : errorMessage(e));

const unset = (name: string) => () => {
  throw new Error(`app action ${name} used before the feature providing it was installed`);
};

export function createApp(): App {
  const state: AppState = {
    photo: null,
    view: { scale: 1, offsetX: 0, offsetY: 0 },
    output: null,
    outputSpec: null,
    liveCorners: null,
    liveStarts: null,
    selected: null,
    layers: { ...DEFAULT_LAYERS },
    mode: 'idle',
    pickTarget: null,
  };
  return {
    history: new AnnotationHistory(EMPTY_ANNOTATION),
    engine: new EngineClient(() => new Worker(new URL('./worker.ts', import.meta.url), { type: 'module' })),
    cache: new LayerCache(),
    state,
    canvas: $<HTMLCanvasElement>('view'),
    stage: $<HTMLElement>('stage'),
    say(text, kind = 'info') {
      const m = $('message');
      m.textContent = text;
      m.className = `message ${text ? kind : ''}`;
    },
    baseName: () => (state.photo?.name ?? 'harness').replace(/\.[^.]+$/, ''),
    redraw: unset('redraw'),
    fit: unset('fit'),
    renderPanel: unset('renderPanel'),
    setMode: unset('setMode'),
    persist: unset('persist'),
    openPhoto: unset('openPhoto'),
    runEstimate: unset('runEstimate'),
    currentSpec: unset('currentSpec'),
    setExportsEnabled: unset('setExportsEnabled'),
  };
}
