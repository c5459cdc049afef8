/**
 * The WebGL2 renderer: four draw calls per frame whatever the number of entities and panels
 * (tile fills, tile outlines, free segments, bodies). The draws are plain indexed quads and
 * triangles that pull their data from tables by `gl_VertexID` (`shaders/tables.glsl`): every
 * drawn piece names its instance (pose (α, β, ε), scale, panel, colour) and its segment or
 * triangle of the instance's shape. Instanced draws would be the textbook way, but SwiftShader —
 * the software renderer of headless Chromium and of machines without a GPU — runs every instance
 * as a separate internal draw (measured ~15 µs each: 15 ms a frame for the {8,8} follow view's
 * thousand instances), while one indexed draw of the same vertices costs a fraction of that;
 * vertex pulling costs a GPU nothing. The shapes live in two float tables read with
 * `texelFetch`. The context is rebuilt after a loss (`webglcontextrestored`).
 */

import { GL, DataTexture, Program, QuadIndexBuffer, StateCache, assertNoGlError } from './gl';
import { INSTANCE_FLOATS, SEGMENT_INSTANCE_FLOATS } from './instances';
import { panelRects, panelTransform } from './camera';
import type { PanelView, SceneBuilder, ShapeTable } from './scene';
import { FILL_PROGRAM, OUTLINE_PROGRAM, type ProgramSource, SEGMENT_PROGRAM, SHADER_MODULES } from './shaders';
import type { ShaderModule } from './shaderlib';
import { SEGMENT_FLOATS, type Outline } from './shapes';
import { BODY_SEGMENT_CAPACITY, SEG_ROWS, ShapeTables, TABLE_WIDTH, TRI_ROWS } from './shapetables';

/** Texels per row of the per-frame tables (INSTANCE_TEX_WIDTH, ITEM_TEX_WIDTH, FREE_TEX_WIDTH). */
const FRAME_WIDTH = 1024;
/** Per-frame capacities (the scene builder's buffers). */
const INSTANCE_ROWS = (32768 * 4) / FRAME_WIDTH;
const TILE_QUAD_ROWS = 32768 / FRAME_WIDTH;
const BODY_QUAD_ROWS = 262144 / FRAME_WIDTH;
const TRIANGLE_ITEM_ROWS = 32768 / FRAME_WIDTH;
const FREE_ROWS = (8192 * 3) / FRAME_WIDTH;
/** Body quads start here in the quad table (after the tiles' rows). */
const BODY_QUAD_BASE = TILE_QUAD_ROWS * FRAME_WIDTH;

/** Texture units. */
const UNIT_SEGMENTS = 0;
const UNIT_TRIANGLES = 1;
const UNIT_INSTANCES = 2;
const UNIT_TRIANGLE_ITEMS = 3;
const UNIT_QUAD_ITEMS = 4;
const UNIT_FREE = 5;

/** Background and tile shades. */
export const CLEAR = [0.02, 0.025, 0.045] as const;
const FILL = new Float32Array([0.1, 0.13, 0.22, 1]);

/** Line width in CSS pixels (scaled by devicePixelRatio). */
const LINE_WIDTH_CSS = 1.6;

export interface RenderStats {
  drawCalls: number;
  /** Instances (tiles, bodies and their copies) and free segments drawn. */
  instances: number;
  /** Quads and triangles drawn. */
  pieces: number;
}

export class Renderer {
  readonly gl: WebGL2RenderingContext;
  private state!: StateCache;
  private outline!: Program;
  private fill!: Program;
  private segment!: Program;
  private segTex!: DataTexture;
  private triTex!: DataTexture;
  private instTex!: DataTexture;
  private quadItems!: DataTexture;
  private triItems!: DataTexture;
  private freeTex!: DataTexture;
  private quads!: QuadIndexBuffer;
  /** CPU copies of the shape tables and where each shape is in them. */
  private readonly tables = new ShapeTables();
  private readonly kappas = new Float32Array(3);
  private readonly projs = new Float32Array(3);
  private readonly xforms = new Float32Array(12);
  private readonly rects = new Float32Array(12);
  private readonly clear3 = new Float32Array(CLEAR);
  /** Shader modules used by `init` (replaceable for tests of the error path: `setShaderModules`). */
  private modules: ReadonlyMap<string, ShaderModule> = SHADER_MODULES;
  /** Whether the context is usable (false between a loss and its restore). */
  ready = false;
  /** Draw calls, instances and pieces of the last frame. */
  readonly stats: RenderStats = { drawCalls: 0, instances: 0, pieces: 0 };
  /** Set when the context was restored (for the debug hook and tests). */
  restores = 0;

  constructor(
    readonly canvas: HTMLCanvasElement,
    private readonly onError: (e: unknown) => void,
  ) {
    const gl = canvas.getContext('webgl2', { antialias: false, alpha: false, premultipliedAlpha: false, preserveDrawingBuffer: false });
    if (gl === null) {
      throw new Error('WebGL2 is not available in this browser');
    }
    this.gl = gl;
    canvas.addEventListener('webglcontextlost', (ev) => {
      ev.preventDefault(); // we restore it ourselves
      this.ready = false;
    });
    canvas.addEventListener('webglcontextrestored', () => {
      try {
        this.init();
        this.restores++;
      } catch (e) {
        this.onError(e);
      }
    });
    this.init();
  }

  /** Create every GL object (at start and after a context restore). */
  private init(): void {
    const gl = this.gl;
    this.ready = false;
    this.state = new StateCache(gl);
    this.outline = new Program(gl, OUTLINE_PROGRAM, this.modules);
    this.fill = new Program(gl, FILL_PROGRAM, this.modules);
    this.segment = new Program(gl, SEGMENT_PROGRAM, this.modules);
    this.segTex = new DataTexture(gl, TABLE_WIDTH, SEG_ROWS);
    this.triTex = new DataTexture(gl, TABLE_WIDTH, TRI_ROWS);
    this.instTex = new DataTexture(gl, FRAME_WIDTH, INSTANCE_ROWS);
    this.quadItems = new DataTexture(gl, FRAME_WIDTH, TILE_QUAD_ROWS + BODY_QUAD_ROWS, 'r32ui');
    this.triItems = new DataTexture(gl, FRAME_WIDTH, TRIANGLE_ITEM_ROWS, 'r32ui');
    this.freeTex = new DataTexture(gl, FRAME_WIDTH, FREE_ROWS);
    this.quads = new QuadIndexBuffer(gl, 2 * BODY_QUAD_BASE);
    gl.disable(GL.DEPTH_TEST);
    gl.disable(GL.CULL_FACE);
    // the tables: re-upload what the CPU copies hold
    this.segTex.uploadRows(0, this.tables.segData);
    this.triTex.uploadRows(0, this.tables.triData);
    // the samplers' units never change
    for (const [prog, items] of [
      [this.outline, UNIT_QUAD_ITEMS],
      [this.fill, UNIT_TRIANGLE_ITEMS],
      [this.segment, UNIT_QUAD_ITEMS],
    ] as const) {
      this.state.useProgram(prog);
      prog.setSampler(gl, 'u_segments', UNIT_SEGMENTS);
      prog.setSampler(gl, 'u_triangles', UNIT_TRIANGLES);
      prog.setSampler(gl, 'u_instances', UNIT_INSTANCES);
      prog.setSampler(gl, 'u_items', items);
      prog.setSampler(gl, 'u_free', UNIT_FREE);
    }
    assertNoGlError(gl, 'renderer init');
    this.ready = true;
  }

  /**
   * Replace shader modules (by name) and rebuild every GL object, as after a context restore: the
   * debug hook's way to exercise the compile-error path in a real browser. A failure goes to the
   * error callback (the app prints the numbered listing); `null` restores the repository's modules.
   */
  setShaderModules(replacements: readonly ShaderModule[] | null): void {
    const table = new Map(SHADER_MODULES);
    for (const m of replacements ?? []) {
      table.set(m.name, m);
    }
    this.modules = table;
    try {
      this.init();
    } catch (e) {
      this.onError(e);
    }
  }

  /**
   * Compile and link a program from the current modules with `replacements` in place of theirs,
   * without keeping it (tests of the error path). Throws what compiling throws.
   */
  compileProgram(src: ProgramSource, replacements: readonly ShaderModule[] = []): void {
    const table = new Map(this.modules);
    for (const m of replacements) {
      table.set(m.name, m);
    }
    const p = new Program(this.gl, src, table);
    this.gl.deleteProgram(p.handle);
  }

  /** Body outlines in the order ship, rock small/medium/large, bullet (MatchView.shapes). */
  setBodyShapes(shapes: readonly Outline[]): void {
    if (this.tables.setBodyShapes(shapes) && this.ready) {
      this.segTex.uploadRows(0, this.tables.segData, BODY_SEGMENT_CAPACITY * SEGMENT_FLOATS);
    }
  }

  /** The domains drawn in panel p (`ShapeTables.setPanelDomain`). */
  setPanelDomain(p: number, kappa: number): void {
    if (this.tables.setPanelDomain(p, kappa) && this.ready) {
      this.segTex.uploadRows(0, this.tables.segData);
      this.triTex.uploadRows(0, this.tables.triData);
    }
  }

  /** The shape table the scene builder uses (body shapes, per-panel domains). */
  get shapes(): ShapeTable {
    return this.tables.shapes;
  }

  /** Resize the drawing buffer to the canvas's CSS size × devicePixelRatio (capped). */
  resize(): void {
    const dpr = Math.min(window.devicePixelRatio || 1, 2);
    const w = Math.max(1, Math.round(this.canvas.clientWidth * dpr));
    const h = Math.max(1, Math.round(this.canvas.clientHeight * dpr));
    if (this.canvas.width !== w || this.canvas.height !== h) {
      this.canvas.width = w;
      this.canvas.height = h;
    }
  }

  /** The panel rectangles of the current canvas (CSS pixels are the caller's business). */
  panelRects(split: boolean): ReturnType<typeof panelRects> {
    return panelRects(this.canvas.width, this.canvas.height, split);
  }

  /** Draw one frame of the scene (already built for `panels`, with the panel sizes of `panelRects`). */
  render(scene: SceneBuilder, panels: readonly PanelView[]): void {
    if (!this.ready || this.gl.isContextLost()) {
      return;
    }
    const gl = this.gl;
    const st = this.state;
    const W = this.canvas.width;
    const H = this.canvas.height;
    const rects = panelRects(W, H, panels.length > 1);
    panels.forEach((panel, p) => {
      const rect = rects[p] ?? rects[0];
      if (rect === undefined) {
        return;
      }
      this.kappas[p] = panel.kappa;
      this.projs[p] = panel.projection;
      panelTransform(rect, W, H, scene.displayRadius[p] ?? 1, this.xforms, 4 * p);
      this.rects[4 * p] = rect.x;
      this.rects[4 * p + 1] = rect.y;
      this.rects[4 * p + 2] = rect.x + rect.w;
      this.rects[4 * p + 3] = rect.y + rect.h;
    });
    const nTri = scene.fillTriangles.count;
    const nTile = scene.tileQuads.count;
    const nBody = scene.bodyQuads.count;
    const nFree = scene.segments.count;
    this.quads.ensure(Math.max(BODY_QUAD_BASE + nBody, nFree));
    // this frame's tables
    this.instTex.uploadRows(0, scene.instances.floats, scene.instances.count * INSTANCE_FLOATS);
    this.triItems.uploadRows(0, scene.fillTriangles.items, nTri);
    this.quadItems.uploadRows(0, scene.tileQuads.items, nTile);
    this.quadItems.uploadRows(TILE_QUAD_ROWS, scene.bodyQuads.items, nBody);
    this.freeTex.uploadRows(0, scene.segments.floats, nFree * SEGMENT_INSTANCE_FLOATS);
    this.segTex.bind(UNIT_SEGMENTS);
    this.triTex.bind(UNIT_TRIANGLES);
    this.instTex.bind(UNIT_INSTANCES);
    this.triItems.bind(UNIT_TRIANGLE_ITEMS);
    this.quadItems.bind(UNIT_QUAD_ITEMS);
    this.freeTex.bind(UNIT_FREE);

    st.resetCounters();
    st.viewport(0, 0, W, H);
    gl.clearColor(CLEAR[0], CLEAR[1], CLEAR[2], 1);
    gl.clear(GL.COLOR_BUFFER_BIT);
    const lineWidth = LINE_WIDTH_CSS * Math.min(window.devicePixelRatio || 1, 2);
    const common = (prog: Program): void => {
      st.useProgram(prog);
      prog.setFloats(gl, 'u_kappa', this.kappas);
      prog.setFloats(gl, 'u_proj', this.projs);
      prog.setFloats(gl, 'u_xform', this.xforms);
      prog.setFloats(gl, 'u_rect', this.rects);
      prog.setVec2(gl, 'u_resolution', W, H);
      prog.setFloat(gl, 'u_lineWidth', lineWidth);
    };
    st.bindVertexArray(this.quads.vao);
    // 1. tile fills: opaque (no blending, which SwiftShader's fill rate feels) unless two
    //    domains cross-fade, then added: (fill − clear)·weight, exact where they overlap
    st.setBlend(scene.fillAdditive ? 'add' : 'off');
    common(this.fill);
    this.fill.setFloats(gl, 'u_fillColor', FILL);
    this.fill.setFloats(gl, 'u_clear', this.clear3);
    this.fill.setFloat(gl, 'u_additive', scene.fillAdditive ? 1 : 0);
    if (panels.length === 1) {
      st.drawArrays(GL.TRIANGLES, 0, 3 * nTri, scene.tileCount);
    } else {
      // one draw per panel, clipped by the scissor (a discard in the shader would cost more)
      let from = 0;
      panels.forEach((_, p) => {
        const rect = rects[p];
        const to = scene.fillPanelEnd[p] ?? from;
        if (rect !== undefined && to > from) {
          st.setScissor(rect.x, rect.y, rect.w, rect.h);
          st.drawArrays(GL.TRIANGLES, 3 * from, 3 * (to - from), p === 0 ? scene.tileCount : 0);
        }
        from = to;
      });
      st.setScissor(null);
    }
    // 2. tile outlines with the glued-edge colours and arrows
    st.setBlend('alpha');
    common(this.outline);
    st.drawElements(GL.TRIANGLES, 6 * nTile, 0, 0);
    // 3. free segments: the ideal boundary, teaching overlays
    common(this.segment);
    st.drawElements(GL.TRIANGLES, 6 * nFree, 0, nFree);
    // 4. every body and its ghosts / tiled copies, all shapes at once
    common(this.outline);
    st.drawElements(GL.TRIANGLES, 6 * nBody, 6 * BODY_QUAD_BASE, scene.bodyCount);
    st.bindVertexArray(null);
    this.stats.drawCalls = st.drawCalls;
    this.stats.instances = st.instances;
    this.stats.pieces = nTri + nTile + nBody + nFree;
  }

  /**
   * Pixel statistics of the frame just drawn (call right after `render`, in the same task):
   * pixels that differ from the clear colour, and pixels of a glued-edge colour.
   */
  pixelStats(): { width: number; height: number; nonBlank: number; boundary: number } {
    const gl = this.gl;
    const w = this.canvas.width;
    const h = this.canvas.height;
    const px = new Uint8Array(w * h * 4);
    gl.readPixels(0, 0, w, h, GL.RGBA, GL.UNSIGNED_BYTE, px);
    let nonBlank = 0;
    let boundary = 0;
    const c0 = Math.round(CLEAR[0] * 255);
    const c1 = Math.round(CLEAR[1] * 255);
    const c2 = Math.round(CLEAR[2] * 255);
    for (let i = 0; i < px.length; i += 4) {
      const r = px[i] as number;
      const g = px[i + 1] as number;
      const b = px[i + 2] as number;
      if (Math.abs(r - c0) + Math.abs(g - c1) + Math.abs(b - c2) > 12) {
        nonBlank++;
      }
      // saturated red / blue / yellow / green: the glued-edge colours
      const mx = Math.max(r, g, b);
      const mn = Math.min(r, g, b);
      if (mx > 150 && mx - mn > 90) {
        boundary++;
      }
    }
    return { width: w, height: h, nonBlank, boundary };
  }

  /**
   * The RGBA bytes of the framebuffer box [x0, x0 + w) × [y0, y0 + h) (pixels, y up from the
   * bottom), clipped to the canvas (the debug hook's local pixel checks).
   */
  readBox(x0: number, y0: number, w: number, h: number): Uint8Array {
    const x = Math.max(0, Math.floor(x0));
    const y = Math.max(0, Math.floor(y0));
    const ww = Math.max(0, Math.min(this.canvas.width, Math.floor(x0 + w)) - x);
    const hh = Math.max(0, Math.min(this.canvas.height, Math.floor(y0 + h)) - y);
    const px = new Uint8Array(ww * hh * 4);
    if (ww > 0 && hh > 0) {
      this.gl.readPixels(x, y, ww, hh, GL.RGBA, GL.UNSIGNED_BYTE, px);
    }
    return px;
  }

  /** Lose and restore the context (tests of the recovery path; needs WEBGL_lose_context). */
  simulateContextLoss(): boolean {
    const ext = this.gl.getExtension('WEBGL_lose_context');
    if (ext === null) {
      return false;
    }
    ext.loseContext();
    setTimeout(() => ext.restoreContext(), 50);
    return true;
  }
}
