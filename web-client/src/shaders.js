// The globe's shaders, in a module of their own (no three.js) so that boot.js's first frame
// (first-frame.js) and three's material (material.js) draw with the same source.
//
// The light is a classic hillshade in each point's own tangent frame, not a light fixed in the
// world: from the north-west (azimuth 315 degrees) at 45 degrees above the local horizon, so that
// a view straight down shows the relief the same anywhere on the globe. Its normal is the mesh's
// per-vertex normal of the exaggerated relief (mesh.js), so the exaggeration steepens the shading
// as it steepens the relief. hill = cos(incidence) / sin 45 is 1 on level ground; the shade is
// 1 + 1.25 (hill - 1) near it (a slope of s radians towards the light: about 1 + 1.25 s), rolling
// off smoothly into 0.25 .. 1.75 so that the steep slopes of a 10x view do not go black or white,
// and multiplies the tint's sRGB (a cartographer's multiply: the shade's steps are steps in
// lightness). `shading` = 0 draws the tints alone. A gentle darkening towards the limb (by how far
// the point faces away from the camera's side of the globe, not from the view ray, so a low view
// has no vignette) keeps the globe reading as a sphere from far out.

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
  varying vec3 vPosition;
  void main() {
    vHeight = height;
    vNormal = normal;
    vPosition = position;
    gl_Position = projectionMatrix * modelViewMatrix * vec4(position, 1.0);
  }
`;

export const fragmentShader = /* glsl */ `
  precision highp float;
  uniform sampler2D ramp;
  uniform vec2 rampRange;
  uniform vec3 eye;  // the camera, in the globe's frame (z north)
  uniform float shading;  // 1: hillshade, 0: the tints alone
  varying float vHeight;
  varying vec3 vNormal;
  varying vec3 vPosition;
  void main() {
    float u = clamp((vHeight - rampRange.x) / (rampRange.y - rampRange.x), 0.0, 1.0);
    vec3 tint = texture2D(ramp, vec2(u, 0.5)).rgb;  // sRGB
    // The local frame: up, east along the parallel (z x up), north along the meridian.
    vec3 up = normalize(vPosition);
    vec3 east = vec3(-up.y, up.x, 0.0);
    float e = length(east);
    east = e > 1e-6 ? east / e : vec3(0.0, 1.0, 0.0);  // at a pole any east will do
    vec3 north = cross(up, east);
    // From the north-west, 45 degrees up: sin 45 up + cos 45 (north - east) / sqrt 2, unit.
    vec3 light = 0.70710678 * up + 0.5 * (north - east);
    float hill = max(dot(normalize(vNormal), light), 0.0) / 0.70710678;  // 1 on level ground
    float t = 1.25 * (hill - 1.0) / 0.75;
    float relief = mix(1.0, 1.0 + 0.75 * t / sqrt(1.0 + t * t), shading);  // 0.25 .. 1.75
    float limb = 0.55 + 0.45 * max(dot(up, normalize(eye)), 0.0);
    gl_FragColor = vec4(min(tint * relief * limb, vec3(1.0)), 1.0);  // sRGB, not tone mapped
  }
`;
