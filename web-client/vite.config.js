// `npm run build` writes dist/, which `spherelet serve --web web-client/dist` serves at /.
// Relative asset paths, so the page also works below a path prefix.
import { defineConfig } from 'vite';

export default defineConfig({
  base: './',
  build: { outDir: 'dist', emptyOutDir: true, target: 'es2022', chunkSizeWarningLimit: 1024 },
  worker: { format: 'es' },
  server: { proxy: { '/v1': 'http://127.0.0.1:8080' } },
});
