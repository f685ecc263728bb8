// The globe's shaders, in a module of their own (no three.js) so that boot.js's first frame
// (first-frame.js) and three's material (material.js) draw with the same source.

// Raw: without three's prelude of chunks, the program is a few lines, which is what swiftshader's
// compile time scales with.
export const vertexShader = /* glsl */ `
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

export const fragmentShader = /* glsl */ `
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
