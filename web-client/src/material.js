// The globe's material: hypsometric tints read from a ramp texture at the interpolated height,
// lit from the relief's normals by a light from the viewer's side plus a sky term. A small raw
// shader of our own rather than three's Lambert: it compiles in a fraction of the time under
// software WebGL (swiftshader), which is what holds up the first picture there.

import * as THREE from 'three';
import { RAMP_HIGH, RAMP_LOW, RAMP_SIZE, rampTexels } from './hypsometry.js';

// Raw: without three's prelude of chunks, the program is a few lines, which is what swiftshader's
// compile time scales with.
const vertexShader = /* glsl */ `
  precision highp float;
  uniform mat4 modelViewMatrix;
  uniform mat4 projectionMatrix;
  attribute vec3 position;
  attribute vec3 normal;
  attribute float height;
  varying float vHeight;
  varying vec3 vNormal;
  void main() {
    vHeight = height;
    vNormal = normal;
    gl_Position = projectionMatrix * modelViewMatrix * vec4(position, 1.0);
  }
`;

const fragmentShader = /* glsl */ `
  precision highp float;
  uniform sampler2D ramp;
  uniform vec2 rampRange;
  uniform vec3 lightDirection;
  varying float vHeight;
  varying vec3 vNormal;
  void main() {
    float u = clamp((vHeight - rampRange.x) / (rampRange.y - rampRange.x), 0.0, 1.0);
    vec3 tint = pow(texture2D(ramp, vec2(u, 0.5)).rgb, vec3(2.2));  // sRGB to linear
    float diffuse = max(dot(normalize(vNormal), lightDirection), 0.0);
    vec3 linear = tint * (0.28 + 0.85 * diffuse);
    gl_FragColor = vec4(pow(linear, vec3(1.0 / 2.2)), 1.0);  // back to sRGB, not tone mapped
  }
`;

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
