/**
 * The WebGL2 renderer: four instanced draw calls per frame whatever the number of entities and
 * panels (tile fills, tile outlines, free segments, bodies), each instance carrying its pose
 * (α, β, ε), scale, panel and colour; the shapes live in two float tables read with
 * `texelFetch`. The context is rebuilt after a loss (`webglcontextrestored`).
 */

import type { Surface } from '../geom/surface';
import { GL, DataTexture, DynamicBuffer, Program, StateCache, instanceVao, assertNoGlError } from './gl';
import { INSTANCE_FLOATS, SEGMENT_INSTANCE_FLOATS, type ShapeRange } from './instances';
import { type CameraMode, fitDisplayRadius, panelRects, panelTransform } from './camera';
import type { PanelView, SceneBuilder, ShapeTable } from './scene';
import { FILL_PROGRAM, OUTLINE_PROGRAM, SEGMENT_PROGRAM, SHADER_MODULES } from './shaders';
import { FLAME, SEGMENT_FLOATS, SegmentList, bodySegments, domainGeometry, domainShape, type Outline } from './shapes';
import { surfaceForKappa } from './viewmap';

/** Texels per row of both tables (the shaders' SEG_TEX_WIDTH / TRI_TEX_WIDTH). */
const TABLE_WIDTH = 256;
/** Segment table: body shapes in rows 0–1, then 2 rows (256 segments) per panel. */
const SEG_ROWS = 8;
const BODY_SEGMENT_CAPACITY = 256;
const PANEL_SEGMENT_CAPACITY = 256;
/** Triangle table: 2 rows (170 triangles) per panel. */
const TRI_ROWS = 6;
const PANEL_TRIANGLE_CAPACITY = 170;

/** Background and tile shades. */
const CLEAR = [0.02, 0.025, 0.045] as const;
const FILL = new Float32Array([0.1, 0.13, 0.22, 1]);

/** Line width in CSS pixels (scaled by devicePixelRatio). */
const LINE_WIDTH_CSS = 1.6;

export interface RenderStats {
  drawCalls: number;
  instances: number;
}

export class Renderer {
  readonly gl: WebGL2RenderingContext;
  private state!: StateCache;
  private outline!: Program;
  private fill!: Program;
  private segment!: Program;
  private segTex!: DataTexture;
  private triTex!: DataTexture;
  private tileBuf!: DynamicBuffer;
  private bodyBuf!: DynamicBuffer;
  private segBuf!: DynamicBuffer;
  private tileVao!: WebGLVertexArrayObject;
  private bodyVao!: WebGLVertexArrayObject;
  private segVao!: WebGLVertexArrayObject;
  private readonly segData = new Float32Array(TABLE_WIDTH * SEG_ROWS * 4);
  private readonly triData = new Float32Array(TABLE_WIDTH * TRI_ROWS * 4);
  private readonly kappas = new Float32Array(3);
  private readonly projs = new Float32Array(3);
  private readonly xforms = new Float32Array(12);
  private readonly rects = new Float32Array(12);
  private bodyShapes: readonly Outline[] = [];
  private readonly panelKeys: string[] = ['', '', ''];
  /** The shape table the scene builder uses (body shapes, per-panel domains). */
  shapes: ShapeTable;
  /** Whether the context is usable (false between a loss and its restore). */
  ready = false;
  /** Draw calls and instances of the last frame. */
  readonly stats: RenderStats = { drawCalls: 0, instances: 0 };
  /** Set when the context was restored (for the debug hook and tests). */
  restores = 0;
  private readonly tileCapacity: number;
  private readonly bodyCapacity: number;
  private readonly segCapacity: number;

  constructor(
    readonly canvas: HTMLCanvasElement,
    capacities: { tiles: number; bodies: number; segments: number },
    private readonly onError: (e: unknown) => void,
  ) {
    const gl = canvas.getContext('webgl2', { antialias: false, alpha: false, premultipliedAlpha: false, preserveDrawingBuffer: false });
    if (gl === null) {
      throw new Error('WebGL2 is not available in this browser');
    }
    this.gl = gl;
    this.tileCapacity = capacities.tiles;
    this.bodyCapacity = capacities.bodies;
    this.segCapacity = capacities.segments;
    const none: ShapeRange = { first: 0, count: 0 };
    this.shapes = { ship: none, flame: none, rocks: [none, none, none], bullet: none, domainOutline: [none, none, none], domainFill: [none, none, none] };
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
    this.state = new StateCache(gl);
    this.outline = new Program(gl, OUTLINE_PROGRAM, SHADER_MODULES);
    this.fill = new Program(gl, FILL_PROGRAM, SHADER_MODULES);
    this.segment = new Program(gl, SEGMENT_PROGRAM, SHADER_MODULES);
    this.segTex = new DataTexture(gl, TABLE_WIDTH, SEG_ROWS);
    this.triTex = new DataTexture(gl, TABLE_WIDTH, TRI_ROWS);
    this.tileBuf = new DynamicBuffer(gl, this.tileCapacity * INSTANCE_FLOATS * 4);
    this.bodyBuf = new DynamicBuffer(gl, this.bodyCapacity * INSTANCE_FLOATS * 4);
    this.segBuf = new DynamicBuffer(gl, this.segCapacity * SEGMENT_INSTANCE_FLOATS * 4);
    const stride = INSTANCE_FLOATS * 4;
    const layout = [
      { location: 0, size: 4, offset: 0, type: GL.FLOAT },
      { location: 1, size: 4, offset: 16, type: GL.FLOAT },
      { location: 2, size: 4, offset: 32, type: GL.FLOAT },
      { location: 3, size: 4, offset: 48, type: GL.UNSIGNED_BYTE },
    ] as const;
    this.tileVao = instanceVao(gl, this.tileBuf, stride, layout);
    this.bodyVao = instanceVao(gl, this.bodyBuf, stride, layout);
    this.segVao = instanceVao(gl, this.segBuf, SEGMENT_INSTANCE_FLOATS * 4, [
      { location: 4, size: 4, offset: 0, type: GL.FLOAT },
      { location: 5, size: 4, offset: 16, type: GL.FLOAT },
      { location: 6, size: 4, offset: 32, type: GL.UNSIGNED_BYTE },
    ]);
    gl.disable(GL.DEPTH_TEST);
    gl.disable(GL.CULL_FACE);
    // the tables: re-upload what the CPU copies hold
    this.segTex.uploadRows(0, this.segData);
    this.triTex.uploadRows(0, this.triData);
    assertNoGlError(gl, 'renderer init');
    this.ready = true;
  }

  /** Body outlines in the order ship, rock small/medium/large, bullet (MatchView.shapes). */
  setBodyShapes(shapes: readonly Outline[]): void {
    if (shapes === this.bodyShapes) {
      return;
    }
    this.bodyShapes = shapes;
    const list = new SegmentList();
    const range = (outline: Outline | undefined, sub: number, open = false): ShapeRange => {
      const first = list.count;
      if (outline !== undefined && outline.length > 1) {
        bodySegments(list, outline, sub, open);
      }
      return { first, count: list.count - first };
    };
    const ship = range(shapes[0], 3);
    // rock edges are short (≤ 0.1 metric): one piece each is geodesic to well under a pixel
    const rocks: [ShapeRange, ShapeRange, ShapeRange] = [range(shapes[1], 1), range(shapes[2], 1), range(shapes[3], 1)];
    const bullet = range(shapes[4], 1);
    const flame = range(FLAME, 1, true);
    if (list.count > BODY_SEGMENT_CAPACITY) {
      throw new Error(`body shapes need ${list.count} segments, the table holds ${BODY_SEGMENT_CAPACITY}`);
    }
    this.segData.fill(0, 0, BODY_SEGMENT_CAPACITY * SEGMENT_FLOATS);
    this.segData.set(list.data, 0);
    this.shapes = { ...this.shapes, ship, rocks, bullet, flame };
    if (this.ready) {
      this.segTex.uploadRows(0, this.segData.subarray(0, BODY_SEGMENT_CAPACITY * SEGMENT_FLOATS));
    }
  }

  /** The domain drawn in panel p: the view surface of κ, edges as κ-geodesics. */
  setPanelDomain(p: number, kappa: number): void {
    const surf: Surface = surfaceForKappa(kappa);
    const key = `${surf.name}:${kappa}`;
    if (this.panelKeys[p] === key) {
      return;
    }
    this.panelKeys[p] = key;
    const { outline, fill } = domainGeometry(domainShape(surf), kappa);
    const segFirst = BODY_SEGMENT_CAPACITY + p * PANEL_SEGMENT_CAPACITY;
    const segCount = Math.min(outline.count, PANEL_SEGMENT_CAPACITY);
    const s0 = segFirst * SEGMENT_FLOATS;
    this.segData.fill(0, s0, s0 + PANEL_SEGMENT_CAPACITY * SEGMENT_FLOATS);
    this.segData.set(outline.data.slice(0, segCount * SEGMENT_FLOATS), s0);
    const triFirst = p * PANEL_TRIANGLE_CAPACITY;
    const triCount = Math.min(fill.length / 6, PANEL_TRIANGLE_CAPACITY);
    // the triangle table: one texel (x, y, 0, 0) per vertex
    const t0 = triFirst * 3 * 4;
    this.triData.fill(0, t0, t0 + PANEL_TRIANGLE_CAPACITY * 12);
    for (let v = 0; v < triCount * 3; v++) {
      this.triData[t0 + 4 * v] = fill[2 * v] as number;
      this.triData[t0 + 4 * v + 1] = fill[2 * v + 1] as number;
    }
    const domainOutline = [...this.shapes.domainOutline];
    const domainFill = [...this.shapes.domainFill];
    domainOutline[p] = { first: segFirst, count: segCount };
    domainFill[p] = { first: triFirst, count: triCount };
    this.shapes = { ...this.shapes, domainOutline, domainFill };
    if (this.ready) {
      this.segTex.uploadRows(0, this.segData);
      this.triTex.uploadRows(0, this.triData);
    }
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

  /** Draw one frame of the scene (already built for `panels`). */
  render(scene: SceneBuilder, panels: readonly PanelView[], cameraOverride?: CameraMode): void {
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
      const surf = surfaceForKappa(panel.kappa);
      const mode = cameraOverride ?? (scene.followed[p] !== undefined && (scene.followed[p] as number) >= 0 ? panel.camera : 'domain');
      this.kappas[p] = panel.kappa;
      this.projs[p] = panel.projection;
      panelTransform(rect, W, H, fitDisplayRadius(mode, panel.kappa, panel.projection, surf.chartCircumradius), this.xforms, 4 * p);
      this.rects[4 * p] = rect.x;
      this.rects[4 * p + 1] = rect.y;
      this.rects[4 * p + 2] = rect.x + rect.w;
      this.rects[4 * p + 3] = rect.y + rect.h;
    });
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
    this.tileBuf.upload(scene.tiles.floats, scene.tiles.count * INSTANCE_FLOATS);
    this.bodyBuf.upload(scene.bodies.floats, scene.bodies.count * INSTANCE_FLOATS);
    this.segBuf.upload(scene.segments.floats, scene.segments.count * SEGMENT_INSTANCE_FLOATS);
    // 1. tile fills (opaque: no blending, which SwiftShader's fill rate feels)
    st.setBlend(false);
    this.triTex.bind(1);
    common(this.fill);
    this.fill.setSampler(gl, 'u_triangles', 1);
    this.fill.setFloats(gl, 'u_fillColor', FILL);
    st.bindVertexArray(this.tileVao);
    st.drawArraysInstanced(GL.TRIANGLES, 3 * scene.tiles.maxTriangles, scene.tiles.count);
    // 2. tile outlines with the glued-edge colours and arrows
    st.setBlend(true);
    this.segTex.bind(0);
    common(this.outline);
    this.outline.setSampler(gl, 'u_segments', 0);
    st.drawArraysInstanced(GL.TRIANGLES, 6 * scene.tiles.maxSegments, scene.tiles.count);
    // 3. free segments: the ideal boundary, teaching overlays
    common(this.segment);
    st.bindVertexArray(this.segVao);
    st.drawArraysInstanced(GL.TRIANGLES, 6, scene.segments.count);
    // 4. every body and its ghosts / tiled copies, all shapes at once
    common(this.outline);
    st.bindVertexArray(this.bodyVao);
    st.drawArraysInstanced(GL.TRIANGLES, 6 * scene.bodies.maxSegments, scene.bodies.count);
    st.bindVertexArray(null);
    this.stats.drawCalls = st.drawCalls;
    this.stats.instances = st.instances;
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
