import { defineConfig } from 'vitest/config';

export default defineConfig({
  test: {
    include: ['tests/**/*.test.ts', 'web/src/**/*.test.ts'],
    testTimeout: 120_000,
    hookTimeout: 120_000,
    // opencv.js and the WASM core are loaded once per worker; two workers fit two cores.
    pool: 'forks',
    maxWorkers: 2,
  },
});
