// The first globe, drawn by boot.js with plain WebGL2 before three.js has even loaded. On this
// machine's software WebGL (swiftshader) three.js's evaluation and then its program's compile at
// the first draw come after the worker's first mesh, so the page waited for them (web-client/
// README.md, "Measured"). This draws that mesh at once on a canvas laid over three's, with the
// same shaders (shaders.js), tints (hypsometry.js) and camera as main.js (cameraFor below equals
// three's PerspectiveCamera and lookAt: tests/unit/first-frame.test.js), and main.js removes it
// once three has drawn a globe of its own. No transform here: only the worker's mesh is drawn.

import { RAMP_HIGH, RAMP_LOW, RAMP_SIZE, rampTexels } from './hypsometry.js';
import { fragmentShader, vertexShader } from './shaders.js';
import { toUnitVector } from './geo.js';

export const FOV_Y_DEGREES = 45; // main.js's camera
export const BACKGROUND = [0x05 / 255, 0x07 / 255, 0x0d / 255]; // main.js's scene.background

const sub = (a, b) => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
const cross = (a, b) => [
  a[1] * b[2] - a[2] * b[1],
  a[2] * b[0] - a[0] * b[2],
  a[0] * b[1] - a[1] * b[0],
];
const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
const unit = (a) => {
  const l = Math.hypot(a[0], a[1], a[2]);
  return [a[0] / l, a[1] / l, a[2] / l];
};

// main.js's placeCamera for a view {lat, lon, altitude} before the height under the camera is
// known (lift 0), as column-major matrices: the camera looks at the centre, z (north) up; `eye`
// is also the shader's uniform of that name.
export function cameraFor(view, aspect) {
  const { lat, lon, altitude } = view;
  const eye = toUnitVector(lat, lon).map((c) => c * (1 + altitude));
  const near = Math.max(altitude * 0.1, 1e-6);
  const far = 1 + altitude + 1.2;
  // three's Matrix4.lookAt for a camera: z from the target to the eye, x = up x z, y = z x x.
  const z = unit(eye);
  const x = unit(cross([0, 0, 1], z));
  const y = cross(z, x);
  const viewMatrix = Float32Array.from([
    x[0], y[0], z[0], 0,
    x[1], y[1], z[1], 0,
    x[2], y[2], z[2], 0,
    -dot(x, eye), -dot(y, eye), -dot(z, eye), 1,
  ]);
  // three's PerspectiveCamera.updateProjectionMatrix (no zoom, no film offset).
  const top = near * Math.tan((FOV_Y_DEGREES * Math.PI) / 360);
  const sy = near / top;
  const sx = sy / aspect;
  const projection = Float32Array.from([
    sx, 0, 0, 0,
    0, sy, 0, 0,
    0, 0, -(far + near) / (far - near), -1,
    0, 0, (-2 * far * near) / (far - near), 0,
  ]);
  return { eye, viewMatrix, projection };
}

function compile(gl, type, source) {
  const shader = gl.createShader(type);
  gl.shaderSource(shader, source);
  gl.compileShader(shader);
  return shader;
}

export class FirstFrame {
  // null when there is no WebGL2 (main.js then reports what three finds).
  static create(canvas) {
    const gl = canvas.getContext('webgl2', { alpha: false, antialias: false });
    return gl ? new FirstFrame(canvas, gl) : null;
  }

  constructor(canvas, gl) {
    this.canvas = canvas;
    this.view = null; // {lat, lon, altitude}: the page's, from its URL
    this.shading = true; // the hillshade, as the page's URL says (shade=0: off)
    this.gl = gl;
    const program = gl.createProgram();
    gl.attachShader(program, compile(gl, gl.VERTEX_SHADER, vertexShader));
    gl.attachShader(program, compile(gl, gl.FRAGMENT_SHADER, fragmentShader));
    gl.linkProgram(program);
    this.program = program;
    this.uniforms = Object.fromEntries(
      ['modelViewMatrix', 'projectionMatrix', 'ramp', 'rampRange', 'eye', 'shading'].map((n) => [
        n,
        gl.getUniformLocation(program, n),
      ]),
    );
    this.buffers = { position: 3, normal: 3, height: 1 };
    const texture = gl.createTexture();
    gl.bindTexture(gl.TEXTURE_2D, texture);
    const texels = rampTexels();
    gl.texImage2D(gl.TEXTURE_2D, 0, gl.RGBA, RAMP_SIZE, 1, 0, gl.RGBA, gl.UNSIGNED_BYTE, texels);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MIN_FILTER, gl.LINEAR);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MAG_FILTER, gl.LINEAR);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_S, gl.CLAMP_TO_EDGE);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_T, gl.CLAMP_TO_EDGE);
    gl.enable(gl.DEPTH_TEST);
    gl.depthFunc(gl.LEQUAL); // three's default
    this.vao = gl.createVertexArray();
    gl.bindVertexArray(this.vao);
    this.index = gl.createBuffer();
    gl.bindBuffer(gl.ELEMENT_ARRAY_BUFFER, this.index);
    for (const [name, size] of Object.entries(this.buffers)) {
      const buffer = gl.createBuffer();
      const location = gl.getAttribLocation(program, name);
      gl.bindBuffer(gl.ARRAY_BUFFER, buffer);
      gl.enableVertexAttribArray(location);
      gl.vertexAttribPointer(location, size, gl.FLOAT, false, 0, 0);
      this.buffers[name] = buffer;
    }
  }

  // Software WebGL turns a program into machine code at its first draw that covers pixels, not
  // at link (100-600 ms of the GPU process here): one draw of a small triangle now, flushed, so
  // that this happens while three.js loads and the worker synthesises, not when the mesh comes.
  // The background is drawn over it, so it is never seen.
  warmUp() {
    const p = Float32Array.from([-0.1, -0.1, 0.5, 0.1, -0.1, 0.5, 0, 0.1, 0.5]);
    const identity = Float32Array.from([1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]);
    this.upload({ positions: p, normals: new Float32Array(9), heights: new Float32Array(3) },
      Uint32Array.from([0, 1, 2]));
    this.drawWith(identity, identity, [0, 0, 3], 3);
    this.clear();
    this.gl.flush();
  }

  upload(mesh, indices) {
    const gl = this.gl;
    gl.bindVertexArray(this.vao);
    for (const [name, data] of [['position', mesh.positions], ['normal', mesh.normals],
      ['height', mesh.heights]]) {
      gl.bindBuffer(gl.ARRAY_BUFFER, this.buffers[name]);
      gl.bufferData(gl.ARRAY_BUFFER, data, gl.STATIC_DRAW);
    }
    gl.bufferData(gl.ELEMENT_ARRAY_BUFFER, indices, gl.STATIC_DRAW);
  }

  clear() {
    const gl = this.gl;
    gl.clearColor(BACKGROUND[0], BACKGROUND[1], BACKGROUND[2], 1);
    gl.clearDepth(1);
    gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
  }

  drawWith(viewMatrix, projection, eye, count) {
    const gl = this.gl;
    gl.useProgram(this.program);
    gl.uniformMatrix4fv(this.uniforms.modelViewMatrix, false, viewMatrix);
    gl.uniformMatrix4fv(this.uniforms.projectionMatrix, false, projection);
    gl.uniform2f(this.uniforms.rampRange, RAMP_LOW, RAMP_HIGH);
    gl.uniform3fv(this.uniforms.eye, eye);
    gl.uniform1f(this.uniforms.shading, this.shading ? 1 : 0);
    gl.uniform1i(this.uniforms.ramp, 0);
    gl.bindVertexArray(this.vao);
    gl.drawElements(gl.TRIANGLES, count, gl.UNSIGNED_INT, 0);
  }

  // The worker's mesh message, seen from `view`, at the canvas's size in CSS pixels times the
  // device pixel ratio (at most 2, as main.js).
  draw(mesh, view) {
    const gl = this.gl;
    const ratio = Math.min(window.devicePixelRatio || 1, 2);
    const w = this.canvas.clientWidth;
    const h = this.canvas.clientHeight;
    this.canvas.width = Math.floor(w * ratio);
    this.canvas.height = Math.floor(h * ratio);
    gl.viewport(0, 0, this.canvas.width, this.canvas.height);
    const camera = cameraFor(view, w / Math.max(h, 1));
    this.upload(mesh, mesh.indices);
    this.clear();
    this.drawWith(camera.viewMatrix, camera.projection, camera.eye, mesh.indices.length);
  }

  // Draws the worker's mesh message at the next frame (the newest, if several come first). After
  // drawing one from patches it records the frame (its requestAnimationFrame time) and the time,
  // and calls onGlobe.
  show(message) {
    if (!this.pending) requestAnimationFrame((time) => this.drawPending(time));
    this.pending = message;
  }

  drawPending(time) {
    const m = this.pending;
    this.pending = null;
    if (this.globeFrame !== undefined || this.disposed) return;
    this.draw(m, this.view);
    this.gl.flush();
    if (m.stats.patchesHeld > 0) {
      this.globeFrame = time;
      this.globeAt = performance.now();
      this.onGlobe?.(this.globeAt);
    }
  }

  dispose() {
    this.disposed = true;
    this.gl.getExtension('WEBGL_lose_context')?.loseContext();
    this.canvas.remove();
  }
}

// Whether a context is software rendering (swiftshader, llvmpipe): multisampling is nearly free on
// a GPU but cost about a quarter of the time to the first globe in software (docs/benchmarks.md).
export function isSoftware(gl) {
  const debug = gl.getExtension('WEBGL_debug_renderer_info');
  const name = String(gl.getParameter(debug ? debug.UNMASKED_RENDERER_WEBGL : gl.RENDERER));
  return /swiftshader|llvmpipe|softpipe|software/i.test(name);
}
