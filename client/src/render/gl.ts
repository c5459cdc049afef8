/**
 * A tiny WebGL2 wrapper (STYLE.md 19): programs that are introspected once (active uniforms and
 * attributes, setters that skip unchanged values), a state cache that skips redundant
 * `useProgram` / `bindVertexArray` / blend / viewport calls, named GL enums, and data textures.
 * Nothing here allocates per frame.
 */

import { type ResolvedSource, type ShaderModule, formatShaderError, resolveShader } from './shaderlib';
import type { ProgramSource } from './shaders';

/** The GL enums used here, by name (the numbers are the WebGL2 spec's). */
export const GL = {
  TRIANGLES: 0x0004,
  SRC_ALPHA: 0x0302,
  ONE_MINUS_SRC_ALPHA: 0x0303,
  ONE: 1,
  BLEND: 0x0be2,
  DEPTH_TEST: 0x0b71,
  CULL_FACE: 0x0b44,
  SCISSOR_TEST: 0x0c11,
  COLOR_BUFFER_BIT: 0x4000,
  ARRAY_BUFFER: 0x8892,
  ELEMENT_ARRAY_BUFFER: 0x8893,
  STATIC_DRAW: 0x88e4,
  DYNAMIC_DRAW: 0x88e8,
  FLOAT: 0x1406,
  UNSIGNED_BYTE: 0x1401,
  UNSIGNED_INT: 0x1405,
  VERTEX_SHADER: 0x8b31,
  FRAGMENT_SHADER: 0x8b30,
  COMPILE_STATUS: 0x8b81,
  LINK_STATUS: 0x8b82,
  ACTIVE_UNIFORMS: 0x8b86,
  ACTIVE_ATTRIBUTES: 0x8b89,
  TEXTURE_2D: 0x0de1,
  TEXTURE0: 0x84c0,
  TEXTURE_MIN_FILTER: 0x2801,
  TEXTURE_MAG_FILTER: 0x2800,
  TEXTURE_WRAP_S: 0x2802,
  TEXTURE_WRAP_T: 0x2803,
  NEAREST: 0x2600,
  CLAMP_TO_EDGE: 0x812f,
  RGBA: 0x1908,
  RGBA32F: 0x8814,
  RED_INTEGER: 0x8d94,
  R32UI: 0x8236,
  NO_ERROR: 0,
  FLOAT_VEC2: 0x8b50,
  FLOAT_VEC3: 0x8b51,
  FLOAT_VEC4: 0x8b52,
  SAMPLER_2D: 0x8b5e,
  UNSIGNED_INT_SAMPLER_2D: 0x8dd8,
} as const;

/** How fragments are combined with the framebuffer. */
export type BlendMode = 'off' | 'alpha' | 'add';

/** A shader that did not compile or a program that did not link, with a numbered listing. */
export class ShaderError extends Error {
  override readonly name = 'ShaderError';
  /** The numbered source with the messages under their lines (for the console). */
  readonly listing: string;
  constructor(message: string, listing: string) {
    super(message);
    this.listing = listing;
  }
}

/** A GL error after an operation (checked in tests and with `?gldebug`). */
export function glErrorName(code: number): string {
  switch (code) {
    case 0x0500:
      return 'INVALID_ENUM';
    case 0x0501:
      return 'INVALID_VALUE';
    case 0x0502:
      return 'INVALID_OPERATION';
    case 0x0505:
      return 'OUT_OF_MEMORY';
    case 0x0506:
      return 'INVALID_FRAMEBUFFER_OPERATION';
    case 0x9242:
      return 'CONTEXT_LOST_WEBGL';
    default:
      return `0x${code.toString(16)}`;
  }
}

/** Throw if GL reports an error (not in the frame loop unless debugging). */
export function assertNoGlError(gl: WebGL2RenderingContext, what: string): void {
  const e = gl.getError();
  if (e !== GL.NO_ERROR && !gl.isContextLost()) {
    throw new Error(`GL error ${glErrorName(e)} after ${what}`);
  }
}

function compile(
  gl: WebGL2RenderingContext,
  stage: number,
  file: string,
  source: string,
  modules: ReadonlyMap<string, ShaderModule>,
): { shader: WebGLShader; resolved: ResolvedSource } {
  const resolved = resolveShader(file, source, modules);
  const shader = gl.createShader(stage);
  if (shader === null) {
    throw new Error(`createShader failed for ${file} (context lost?)`);
  }
  gl.shaderSource(shader, resolved.text);
  gl.compileShader(shader);
  if (gl.getShaderParameter(shader, GL.COMPILE_STATUS) !== true && !gl.isContextLost()) {
    const log = gl.getShaderInfoLog(shader) ?? '';
    gl.deleteShader(shader);
    const listing = formatShaderError(stage === GL.VERTEX_SHADER ? 'vertex' : 'fragment', resolved, log);
    throw new ShaderError(listing.split('\n')[0] ?? `${file} failed to compile`, listing);
  }
  return { shader, resolved };
}

/** An active uniform: location, GL type, array size, and the last value set (to skip repeats). */
interface UniformSlot {
  readonly location: WebGLUniformLocation;
  readonly type: number;
  readonly size: number;
  readonly last: Float32Array;
  set: boolean;
}

/** A linked program, introspected once. */
export class Program {
  readonly name: string;
  readonly handle: WebGLProgram;
  /** Active uniforms by name (arrays under their base name, `u_kappa` for `u_kappa[0]`). */
  private readonly uniforms = new Map<string, UniformSlot>();
  /** Active attributes: name → location. */
  readonly attributes = new Map<string, number>();

  constructor(gl: WebGL2RenderingContext, src: ProgramSource, modules: ReadonlyMap<string, ShaderModule>) {
    this.name = src.name;
    const vs = compile(gl, GL.VERTEX_SHADER, src.vertex.file, src.vertex.source, modules);
    const fs = compile(gl, GL.FRAGMENT_SHADER, src.fragment.file, src.fragment.source, modules);
    const p = gl.createProgram();
    if (p === null) {
      throw new Error(`createProgram failed for ${src.name}`);
    }
    gl.attachShader(p, vs.shader);
    gl.attachShader(p, fs.shader);
    gl.linkProgram(p);
    gl.deleteShader(vs.shader);
    gl.deleteShader(fs.shader);
    if (gl.getProgramParameter(p, GL.LINK_STATUS) !== true && !gl.isContextLost()) {
      const log = gl.getProgramInfoLog(p) ?? '';
      throw new ShaderError(`program ${src.name} failed to link: ${log.trim()}`, log);
    }
    this.handle = p;
    const nu = gl.getProgramParameter(p, GL.ACTIVE_UNIFORMS) as number;
    for (let i = 0; i < nu; i++) {
      const info = gl.getActiveUniform(p, i);
      if (info === null) {
        continue;
      }
      const base = info.name.replace(/\[0\]$/, '');
      const location = gl.getUniformLocation(p, info.name);
      if (location === null) {
        continue;
      }
      const width = info.type === GL.FLOAT_VEC4 ? 4 : info.type === GL.FLOAT_VEC3 ? 3 : info.type === GL.FLOAT_VEC2 ? 2 : 1;
      this.uniforms.set(base, { location, type: info.type, size: info.size, last: new Float32Array(width * info.size), set: false });
    }
    const na = gl.getProgramParameter(p, GL.ACTIVE_ATTRIBUTES) as number;
    for (let i = 0; i < na; i++) {
      const info = gl.getActiveAttrib(p, i);
      if (info !== null) {
        this.attributes.set(info.name, gl.getAttribLocation(p, info.name));
      }
    }
  }

  /** Whether the program uses a uniform (the compiler drops unused ones). */
  has(name: string): boolean {
    return this.uniforms.has(name);
  }

  private changed(slot: UniformSlot, values: ArrayLike<number>, n: number): boolean {
    let diff = !slot.set;
    for (let i = 0; i < n; i++) {
      if (slot.last[i] !== values[i]) {
        diff = true;
        slot.last[i] = values[i] as number;
      }
    }
    slot.set = true;
    return diff;
  }

  /** Set a float, vec2, vec3 or vec4 uniform or array from `values` (only if it changed). */
  setFloats(gl: WebGL2RenderingContext, name: string, values: Float32Array): void {
    const slot = this.uniforms.get(name);
    if (slot === undefined) {
      return;
    }
    const n = Math.min(values.length, slot.last.length);
    if (!this.changed(slot, values, n)) {
      return;
    }
    const v = n === values.length ? values : values.subarray(0, n);
    if (slot.type === GL.FLOAT_VEC4) {
      gl.uniform4fv(slot.location, v);
    } else if (slot.type === GL.FLOAT_VEC3) {
      gl.uniform3fv(slot.location, v);
    } else if (slot.type === GL.FLOAT_VEC2) {
      gl.uniform2fv(slot.location, v);
    } else {
      gl.uniform1fv(slot.location, v);
    }
  }

  private readonly one = new Float32Array(1);
  private readonly two = new Float32Array(2);

  setFloat(gl: WebGL2RenderingContext, name: string, x: number): void {
    this.one[0] = x;
    this.setFloats(gl, name, this.one);
  }

  setVec2(gl: WebGL2RenderingContext, name: string, x: number, y: number): void {
    this.two[0] = x;
    this.two[1] = y;
    this.setFloats(gl, name, this.two);
  }

  /** Bind a sampler uniform to a texture unit. */
  setSampler(gl: WebGL2RenderingContext, name: string, unit: number): void {
    const slot = this.uniforms.get(name);
    if (slot === undefined) {
      return;
    }
    this.one[0] = unit;
    if (this.changed(slot, this.one, 1)) {
      gl.uniform1i(slot.location, unit);
    }
  }
}

/** The GL state the renderer changes, cached so that repeated calls cost nothing. */
export class StateCache {
  private program: WebGLProgram | null = null;
  private vao: WebGLVertexArrayObject | null = null;
  private blend: BlendMode | null = null;
  private scissor: boolean | null = null;
  private readonly sc = new Int32Array([-1, -1, -1, -1]);
  private readonly vp = new Int32Array([-1, -1, -1, -1]);
  /** Draw calls since the last `resetCounters`. */
  drawCalls = 0;
  /** Instances drawn since the last `resetCounters`. */
  instances = 0;

  constructor(private readonly gl: WebGL2RenderingContext) {}

  useProgram(p: Program): void {
    if (this.program !== p.handle) {
      this.gl.useProgram(p.handle);
      this.program = p.handle;
    }
  }

  bindVertexArray(vao: WebGLVertexArrayObject | null): void {
    if (this.vao !== vao) {
      this.gl.bindVertexArray(vao);
      this.vao = vao;
    }
  }

  /** No blending, straight (not premultiplied) alpha blending, or adding. */
  setBlend(mode: BlendMode): void {
    if (this.blend === mode) {
      return;
    }
    if (mode === 'off') {
      this.gl.disable(GL.BLEND);
    } else {
      if (this.blend === 'off' || this.blend === null) {
        this.gl.enable(GL.BLEND);
      }
      if (mode === 'alpha') {
        this.gl.blendFunc(GL.SRC_ALPHA, GL.ONE_MINUS_SRC_ALPHA);
      } else {
        this.gl.blendFunc(GL.ONE, GL.ONE);
      }
    }
    this.blend = mode;
  }

  /** The scissor test on a rectangle, or off (`null`). */
  setScissor(x: number | null, y = 0, w = 0, h = 0): void {
    const on = x !== null;
    if (this.scissor !== on) {
      if (on) {
        this.gl.enable(GL.SCISSOR_TEST);
      } else {
        this.gl.disable(GL.SCISSOR_TEST);
      }
      this.scissor = on;
    }
    if (x === null) {
      return;
    }
    const v = this.sc;
    if (v[0] !== x || v[1] !== y || v[2] !== w || v[3] !== h) {
      this.gl.scissor(x, y, w, h);
      v[0] = x;
      v[1] = y;
      v[2] = w;
      v[3] = h;
    }
  }

  viewport(x: number, y: number, w: number, h: number): void {
    const v = this.vp;
    if (v[0] !== x || v[1] !== y || v[2] !== w || v[3] !== h) {
      this.gl.viewport(x, y, w, h);
      v[0] = x;
      v[1] = y;
      v[2] = w;
      v[3] = h;
    }
  }

  /** `drawArrays(mode, first, count)`; `items` is what the draw stands for (for the statistics). */
  drawArrays(mode: number, first: number, count: number, items: number): void {
    if (count <= 0) {
      return;
    }
    this.gl.drawArrays(mode, first, count);
    this.drawCalls++;
    this.instances += items;
  }

  /** `drawElements` of `count` 32-bit indices from index `first` of the bound index buffer. */
  drawElements(mode: number, count: number, first: number, items: number): void {
    if (count <= 0) {
      return;
    }
    this.gl.drawElements(mode, count, GL.UNSIGNED_INT, first * 4);
    this.drawCalls++;
    this.instances += items;
  }

  resetCounters(): void {
    this.drawCalls = 0;
    this.instances = 0;
  }

  /** Forget everything (after a context restore every object is new). */
  invalidate(): void {
    this.program = null;
    this.vao = null;
    this.blend = null;
    this.scissor = null;
    this.vp.fill(-1);
    this.sc.fill(-1);
  }
}

/**
 * A texture used as a table read with `texelFetch` (no filtering): RGBA32F (four floats a texel)
 * or R32UI (one unsigned integer a texel).
 */
export class DataTexture {
  readonly handle: WebGLTexture;
  /** Numbers per texel. */
  readonly channels: number;
  constructor(
    private readonly gl: WebGL2RenderingContext,
    readonly width: number,
    readonly height: number,
    readonly format: 'rgba32f' | 'r32ui' = 'rgba32f',
  ) {
    this.channels = format === 'rgba32f' ? 4 : 1;
    const t = gl.createTexture();
    if (t === null) {
      throw new Error('createTexture failed');
    }
    this.handle = t;
    gl.bindTexture(GL.TEXTURE_2D, t);
    gl.texParameteri(GL.TEXTURE_2D, GL.TEXTURE_MIN_FILTER, GL.NEAREST);
    gl.texParameteri(GL.TEXTURE_2D, GL.TEXTURE_MAG_FILTER, GL.NEAREST);
    gl.texParameteri(GL.TEXTURE_2D, GL.TEXTURE_WRAP_S, GL.CLAMP_TO_EDGE);
    gl.texParameteri(GL.TEXTURE_2D, GL.TEXTURE_WRAP_T, GL.CLAMP_TO_EDGE);
    gl.texStorage2D(GL.TEXTURE_2D, 1, format === 'rgba32f' ? GL.RGBA32F : GL.R32UI, width, height);
  }

  /**
   * Upload the rows that hold the first `numbers` numbers of `data` (Float32Array for RGBA32F,
   * Uint32Array for R32UI) to rows `row0…`; `data` must be long enough for whole rows.
   */
  uploadRows(row0: number, data: Float32Array | Uint32Array, numbers: number = data.length): void {
    const perRow = this.channels * this.width;
    const rows = Math.min(this.height - row0, Math.ceil(numbers / perRow));
    if (rows <= 0) {
      return;
    }
    const gl = this.gl;
    gl.bindTexture(GL.TEXTURE_2D, this.handle);
    if (this.format === 'rgba32f') {
      gl.texSubImage2D(GL.TEXTURE_2D, 0, 0, row0, this.width, rows, GL.RGBA, GL.FLOAT, data, 0);
    } else {
      gl.texSubImage2D(GL.TEXTURE_2D, 0, 0, row0, this.width, rows, GL.RED_INTEGER, GL.UNSIGNED_INT, data, 0);
    }
  }

  bind(unit: number): void {
    this.gl.activeTexture(GL.TEXTURE0 + unit);
    this.gl.bindTexture(GL.TEXTURE_2D, this.handle);
  }
}

/**
 * The index buffer of `capacity` quads, quad q being the triangles (4q, 4q+1, 4q+2) and
 * (4q, 4q+2, 4q+3), in a VAO with no attributes (the shaders pull their data from tables by
 * `gl_VertexID`): one VAO for every quad draw. Grows (doubling) when a frame needs more quads.
 */
export class QuadIndexBuffer {
  readonly vao: WebGLVertexArrayObject;
  private readonly buffer: WebGLBuffer;
  capacity = 0;
  constructor(
    private readonly gl: WebGL2RenderingContext,
    quads: number,
  ) {
    const vao = gl.createVertexArray();
    const b = gl.createBuffer();
    if (vao === null || b === null) {
      throw new Error('createVertexArray/createBuffer failed');
    }
    this.vao = vao;
    this.buffer = b;
    this.ensure(quads);
  }

  /** Make room for `quads` quads (leaves the VAO unbound). */
  ensure(quads: number): void {
    if (quads <= this.capacity) {
      return;
    }
    let cap = Math.max(1024, this.capacity);
    while (cap < quads) {
      cap *= 2;
    }
    const idx = new Uint32Array(cap * 6);
    for (let q = 0; q < cap; q++) {
      const v = 4 * q;
      const o = 6 * q;
      idx[o] = v;
      idx[o + 1] = v + 1;
      idx[o + 2] = v + 2;
      idx[o + 3] = v;
      idx[o + 4] = v + 2;
      idx[o + 5] = v + 3;
    }
    const gl = this.gl;
    gl.bindVertexArray(this.vao);
    gl.bindBuffer(GL.ELEMENT_ARRAY_BUFFER, this.buffer);
    gl.bufferData(GL.ELEMENT_ARRAY_BUFFER, idx, GL.STATIC_DRAW);
    gl.bindVertexArray(null);
    this.capacity = cap;
  }
}
