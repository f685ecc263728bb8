// The globe's material: hypsometric vertex colours lit from the relief's normals, a light from
// the viewer's side plus a sky term. A small shader of our own rather than three's Lambert: it
// compiles in a fraction of the time under software WebGL (swiftshader), which is what holds up
// the first picture there.

import * as THREE from 'three';

const vertexShader = /* glsl */ `
  attribute vec3 color;
  varying vec3 vColor;
  varying vec3 vNormal;
  void main() {
    vColor = color;
    vNormal = normal;
    gl_Position = projectionMatrix * modelViewMatrix * vec4(position, 1.0);
  }
`;

const fragmentShader = /* glsl */ `
  uniform vec3 lightDirection;
  varying vec3 vColor;
  varying vec3 vNormal;
  void main() {
    vec3 n = normalize(vNormal);
    float diffuse = max(dot(n, lightDirection), 0.0);
    vec3 linear = vColor * (0.28 + 0.85 * diffuse);
    // Linear to sRGB (the output is not tone mapped).
    vec3 srgb = mix(12.92 * linear, 1.055 * pow(linear, vec3(1.0 / 2.4)) - 0.055,
                    step(0.0031308, linear));
    gl_FragColor = vec4(srgb, 1.0);
  }
`;

export function globeMaterial() {
  return new THREE.ShaderMaterial({
    uniforms: { lightDirection: { value: new THREE.Vector3(0, 0, 1) } },
    vertexShader,
    fragmentShader,
    side: THREE.DoubleSide,
  });
}
