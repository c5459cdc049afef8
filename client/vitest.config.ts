import { defineConfig, mergeConfig } from 'vitest/config';
import viteConfig from './vite.config';

export default mergeConfig(
  viteConfig,
  defineConfig({
    test: {
      // Unit and property tests only. Browser (Playwright) specs live outside src/ and must not
      // be picked up here.
      include: ['src/**/*.test.ts'],
      environment: 'node',
      setupFiles: ['src/test-setup.ts'],
    },
  }),
);
