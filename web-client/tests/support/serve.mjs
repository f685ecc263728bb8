// What the browser and API tests share: the real `spherelet serve` started on an ephemeral
// loopback port, and the arguments with which Debian's chromium runs WebGL2 headless (software,
// on swiftshader).

import { spawn } from 'node:child_process';

export const CHROMIUM_ARGS = [
  '--no-sandbox',
  '--disable-gpu',
  '--disable-quic',
  '--no-first-run',
  '--disable-background-networking',
  '--disable-component-update',
  '--disable-sync',
  '--use-angle=swiftshader',
  '--enable-unsafe-swiftshader',
];

// `spherelet serve --port 0` prints "spherelet: serving FILE at http://127.0.0.1:PORT" once
// listening: resolves to { server, base } then. `forest` is a file, or a list of NAME=FILE for
// several; `web` is the folder served at / (or none).
export function startServer(bin, forest, web) {
  const args = ['serve', '--port', '0', '--quiet'];
  for (const f of Array.isArray(forest) ? forest : [forest]) args.push('--forest', f);
  if (web) args.push('--web', web);
  const child = spawn(bin, args, { stdio: ['ignore', 'pipe', 'inherit'] });
  return new Promise((resolve, reject) => {
    const timer = setTimeout(() => reject(new Error('spherelet serve did not start in 60 s')), 60_000);
    let text = '';
    child.stdout.on('data', (d) => {
      text += d;
      const m = /serving .* at (http:\/\/127\.0\.0\.1:\d+)/.exec(text);
      if (m) {
        clearTimeout(timer);
        resolve({ server: child, base: m[1] });
      }
    });
    child.once('exit', (code) => reject(new Error(`spherelet serve exited with ${code}`)));
  });
}

// Stops a server started above and waits for it to exit.
export async function stopServer(server) {
  if (!server || server.exitCode !== null) return;
  server.kill('SIGTERM');
  await new Promise((resolve) => server.once('exit', resolve));
}
