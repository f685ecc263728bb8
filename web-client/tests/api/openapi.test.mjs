// /v1/openapi.json of the real `spherelet serve` (issue 17), validated as OpenAPI 3.1 by a real
// validator (npm @apidevtools/swagger-parser), and a damaged copy refused by it (so the check can
// fail). The C++ side (tests/server/server_openapi_test.cpp) checks it against the router.
//
//   SPHERELET=build/ci/cli/spherelet node --test web-client/tests/api/openapi.test.mjs

import { after, before, test } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { mkdtempSync, rmSync, existsSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import SwaggerParser from '@apidevtools/swagger-parser';
import { startServer, stopServer } from '../support/serve.mjs';

const here = path.dirname(fileURLToPath(import.meta.url));
const repo = path.resolve(here, '../../..');
const bin = path.resolve(repo, process.env.SPHERELET ?? 'build/ci/cli/spherelet');
const ETOPO60 = 'NETCDF:"/usr/share/ferret-vis/data/etopo60.cdf":ROSE';

let work;
let server;
let base;

before(async () => {
  assert.ok(existsSync(bin), `no spherelet binary at ${bin} (set SPHERELET)`);
  work = mkdtempSync(path.join(tmpdir(), 'spherelet-openapi-'));
  const forest = path.join(work, 'etopo60.forest');
  execFileSync(bin, ['build', '--input', ETOPO60, '--output', forest, '--level', '5'], {
    stdio: ['ignore', 'ignore', 'inherit'],
    timeout: 120_000,
  });
  ({ server, base } = await startServer(bin, forest));
});

after(async () => {
  await stopServer(server);
  if (work) rmSync(work, { recursive: true, force: true });
});

test('the served description is valid OpenAPI 3.1', async () => {
  const r = await fetch(`${base}/v1/openapi.json`);
  assert.equal(r.status, 200);
  const doc = await r.json();
  const api = await SwaggerParser.validate(structuredClone(doc));
  assert.equal(api.openapi, '3.1.0');
  assert.ok(Object.keys(api.paths).length >= 12);
  // The validator is not a rubber stamp: a parameter in a place OpenAPI has not ("body" is
  // Swagger 2's), a document without a title, or a $ref to nothing, is refused.
  const broken = structuredClone(doc);
  broken.paths['/v1/info'].get.parameters.push({ name: 'b', in: 'body', schema: { type: 'string' } });
  await assert.rejects(SwaggerParser.validate(broken));
  const untitled = structuredClone(doc);
  delete untitled.info.title;
  await assert.rejects(SwaggerParser.validate(untitled));
  const dangling = structuredClone(doc);
  dangling.paths['/v1/grid'].get.parameters[0] = { $ref: '#/components/parameters/Nothing' };
  await assert.rejects(SwaggerParser.validate(dangling));
});
