import { defineConfig } from 'vite';

// The browser app. The geometry kernel (src/geom) is plain TypeScript and needs no plugin.
export default defineConfig({
  build: {
    target: 'es2022',
    sourcemap: true,
  },
});
