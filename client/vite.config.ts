import { defineConfig } from 'vite';

// The browser app. The geometry kernel (src/geom) is plain TypeScript and needs no plugin. The
// GLSL sources live in the repository's shaders/ folder and are imported with `?raw`; the dev
// server may read them there. vitest.config.ts adds the unit-test settings (src/**/*.test.ts).
export default defineConfig({
  server: {
    fs: { allow: ['..'] },
  },
  build: {
    target: 'es2022',
    sourcemap: true,
  },
});
