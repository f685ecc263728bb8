// The globe's material: hypsometric tints read from a ramp texture at the interpolated height,
// lit from the relief's normals by a light from the viewer's side plus a sky term. A small raw
// shader of our own rather than three's Lambert: it compiles in a fraction of the time under
// software WebGL (swiftshader), which is what holds up the first picture there.

import * as THREE from 'three';
import { RAMP_HIGH, RAMP_LOW, RAMP_SIZE, rampTexels } from './hypsometry.js';
import { fragmentShader, vertexShader } from './shaders.js';

export function globeMaterial() {
  const ramp = new THREE.DataTexture(rampTexels(), RAMP_SIZE, 1, THREE.RGBAFormat);
  ramp.magFilter = THREE.LinearFilter;
  ramp.minFilter = THREE.LinearFilter;
  ramp.wrapS = THREE.ClampToEdgeWrapping;
  ramp.needsUpdate = true;
  return new THREE.RawShaderMaterial({
    uniforms: {
      ramp: { value: ramp },
      rampRange: { value: new THREE.Vector2(RAMP_LOW, RAMP_HIGH) },
      lightDirection: { value: new THREE.Vector3(0, 0, 1) },
    },
    vertexShader,
    fragmentShader,
    side: THREE.DoubleSide,
  });
}
