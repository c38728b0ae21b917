// Headless Chromium for the command-line tools, the benchmarks and the browser tests: Debian's
// chromium (installed by `scripts/setup.sh`), or CHROMIUM_PATH.

import { chromium, type Browser } from 'playwright-core';

export const CHROMIUM_PATH = process.env.CHROMIUM_PATH ?? '/usr/bin/chromium';

/** As root in a container, without a GPU or a large /dev/shm. */
const HEADLESS_ARGS = ['--no-sandbox', '--disable-gpu', '--disable-dev-shm-usage'];

/** Headless Chromium with `extraArgs` after the common ones. */
export function launchHeadless(extraArgs: readonly string[] = []): Promise<Browser> {
  return chromium.launch({ executablePath: CHROMIUM_PATH, headless: true, args: [...HEADLESS_ARGS, ...extraArgs] });
}
