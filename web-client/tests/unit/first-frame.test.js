import { test } from 'node:test';
import assert from 'node:assert/strict';
import * as THREE from 'three';
import { FOV_Y_DEGREES, cameraFor } from '../../src/first-frame.js';
import { toUnitVector } from '../../src/geo.js';

// main.js's placeCamera with three (lift 0), to compare the first frame's camera with.
function threeCamera({ lat, lon, altitude }, aspect) {
  const camera = new THREE.PerspectiveCamera(FOV_Y_DEGREES, aspect, 0.01, 20);
  camera.up.set(0, 0, 1);
  const p = toUnitVector(lat, lon).map((c) => c * (1 + altitude));
  camera.position.set(p[0], p[1], p[2]);
  camera.near = Math.max(altitude * 0.1, 1e-6);
  camera.far = 1 + altitude + 1.2;
  camera.lookAt(0, 0, 0);
  camera.updateProjectionMatrix();
  camera.updateMatrixWorld();
  // The shader's `eye` uniform (main.js copies the camera's position into it).
  return { camera, eye: camera.position.toArray() };
}

function assertClose(actual, expected, tolerance, what) {
  assert.equal(actual.length, expected.length, what);
  for (let i = 0; i < expected.length; ++i) {
    const scale = Math.max(1, Math.abs(expected[i]));
    assert.ok(Math.abs(actual[i] - expected[i]) <= tolerance * scale,
      `${what}[${i}]: ${actual[i]} against three's ${expected[i]}`);
  }
}

test('the first frame sees the globe as three does: view, projection and eye', () => {
  const views = [
    { lat: 20, lon: 60, altitude: 3.5 }, // the e2e test's first view
    { lat: 20, lon: 0, altitude: 2.2 }, // the default
    { lat: -89.5, lon: 179.9, altitude: 2e-4 }, // near the south pole, low, the antimeridian
    { lat: 89.5, lon: -120, altitude: 8 },
    { lat: 28, lon: 86, altitude: 0.05 },
  ];
  for (const view of views) {
    for (const aspect of [1024 / 720, 0.5, 1]) {
      const mine = cameraFor(view, aspect);
      const { camera, eye } = threeCamera(view, aspect);
      const what = `${JSON.stringify(view)} at ${aspect}`;
      // Float32 on both sides; the view matrix of a camera 1.0002 from the centre is the
      // steepest case.
      assertClose(mine.viewMatrix, camera.matrixWorldInverse.elements, 1e-5, `${what} view`);
      assertClose(mine.projection, camera.projectionMatrix.elements, 1e-5, `${what} projection`);
      assertClose(mine.eye, eye, 1e-12, `${what} eye`);
    }
  }
});

test('a point on the globe projects to the same pixel with both cameras', () => {
  const view = { lat: 20, lon: 60, altitude: 3.5 };
  const mine = cameraFor(view, 1.5);
  const { camera } = threeCamera(view, 1.5);
  const point = toUnitVector(25, 65);
  const expected = new THREE.Vector3(...point).project(camera);
  const m = new THREE.Matrix4().fromArray(mine.projection)
    .multiply(new THREE.Matrix4().fromArray(mine.viewMatrix));
  const got = new THREE.Vector3(...point).applyMatrix4(m);
  assertClose(got.toArray(), expected.toArray(), 1e-6, 'clip position');
  // And it is on screen, off centre: the test is not about the origin alone.
  assert.ok(Math.abs(got.x) < 1 && Math.abs(got.y) < 1 && Math.hypot(got.x, got.y) > 0.01);
});
