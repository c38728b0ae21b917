// The app's security policy, one source for the static server's headers (cli/serve.ts)
// and the meta tag the build writes into index.html (vite.config.ts).

/** The app's Content-Security-Policy: nothing but the site's own scripts, WebAssembly compilation, images from the site, blobs and data
 *  URLs (the photo on screen, the exports), and videos from the site and blobs (live mode's video file). */
export const PAGE_CSP =
  "default-src 'self'; script-src 'self' 'wasm-unsafe-eval'; img-src 'self' blob: data:; media-src 'self' blob:; worker-src 'self' blob:; connect-src 'self'; object-src 'none'; base-uri 'none'; form-action 'none'; frame-ancestors 'none'";

/** The engine worker's policy: the page's plus 'unsafe-eval', because opencv.js's embind
 *  glue builds its wrappers with `new Function` (it cannot start without it). The worker
 *  has no DOM and receives data only as structured clones, never as code, so the page,
 *  where data meets markup, keeps the strict policy. Departure from issue 13's policy:
 *  `worker-eval-for-opencv`. */
export const WORKER_CSP = PAGE_CSP.replace("script-src 'self' 'wasm-unsafe-eval'", "script-src 'self' 'wasm-unsafe-eval' 'unsafe-eval'");

export const SECURITY_HEADERS = {
  'x-content-type-options': 'nosniff',
  'referrer-policy': 'no-referrer',
  'cross-origin-opener-policy': 'same-origin',
};

/** The page policy as a meta tag allows it (frame-ancestors is header-only). */
export const META_CSP = PAGE_CSP.replace(/; frame-ancestors [^;]+/, '');
