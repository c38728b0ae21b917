/// <reference types="vite/client" />

/** opencv.js split into its script and its module (vite.config.ts, engine/opencv-split.ts). */
declare module 'virtual:opencv' {
  export const scriptUrl: string;
  export const wasmUrl: string;
}
