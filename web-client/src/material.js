// The globe's material: hypsometric tints read from a ramp texture at the interpolated height,
// hillshaded from the relief's normals in each point's tangent frame (shaders.js). A small raw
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
      eye: { value: new THREE.Vector3(0, 0, 3) }, // main.js: the camera's position
      shading: { value: 1 }, // main.js: 1 hillshade, 0 the tints alone
    },
    vertexShader,
    fragmentShader,
    side: THREE.DoubleSide,
  });
}
