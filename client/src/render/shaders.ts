/**
 * The GLSL sources of the repository's `shaders/` folder (imported by Vite as text) and the
 * module table they form. Programs are resolved from here by `gl.ts`.
 */

import kappaGlsl from '../../../shaders/kappa.glsl?raw';
import panelGlsl from '../../../shaders/panel.glsl?raw';
import tablesGlsl from '../../../shaders/tables.glsl?raw';
import lineGlsl from '../../../shaders/line.glsl?raw';
import outlineVert from '../../../shaders/outline.vert?raw';
import outlineFrag from '../../../shaders/outline.frag?raw';
import fillVert from '../../../shaders/fill.vert?raw';
import fillFrag from '../../../shaders/fill.frag?raw';
import segmentVert from '../../../shaders/segment.vert?raw';
import { type ShaderModule, moduleTable } from './shaderlib';

/** The chunks, by module name. */
export const SHADER_MODULES: ReadonlyMap<string, ShaderModule> = moduleTable([kappaGlsl, panelGlsl, tablesGlsl, lineGlsl]);

/** A program's two stages, with the file names used in error listings. */
export interface ProgramSource {
  readonly name: string;
  readonly vertex: { readonly file: string; readonly source: string };
  readonly fragment: { readonly file: string; readonly source: string };
}

export const OUTLINE_PROGRAM: ProgramSource = {
  name: 'outline',
  vertex: { file: 'outline.vert', source: outlineVert },
  fragment: { file: 'outline.frag', source: outlineFrag },
};

export const FILL_PROGRAM: ProgramSource = {
  name: 'fill',
  vertex: { file: 'fill.vert', source: fillVert },
  fragment: { file: 'fill.frag', source: fillFrag },
};

export const SEGMENT_PROGRAM: ProgramSource = {
  name: 'segment',
  vertex: { file: 'segment.vert', source: segmentVert },
  fragment: { file: 'outline.frag', source: outlineFrag },
};
