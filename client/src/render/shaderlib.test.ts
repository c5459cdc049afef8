import { describe, expect, it } from 'vitest';
import { formatShaderError, moduleOrder, moduleTable, parseInfoLog, parseModule, resolveShader } from './shaderlib';
import { FILL_PROGRAM, OUTLINE_PROGRAM, SEGMENT_PROGRAM, SHADER_MODULES } from './shaders';

const A = '// @module a\nfloat fa() { return 1.0; }';
const B = '// @module b\n// @requires a\nfloat fb() { return fa(); }';
const C = '// @module c\n// @requires a, b\nfloat fc() { return fb(); }';

describe('shader modules', () => {
  it('parses the header', () => {
    expect(parseModule(C)).toMatchObject({ name: 'c', requires: ['a', 'b'] });
    expect(() => parseModule('float x;')).toThrow(/@module/);
  });

  it('orders dependencies first, each once', () => {
    const t = moduleTable([C, A, B]);
    expect(moduleOrder(t, ['c'])).toEqual(['a', 'b', 'c']);
    expect(moduleOrder(t, ['b', 'c'])).toEqual(['a', 'b', 'c']);
  });

  it('names an unknown module and a cycle', () => {
    expect(() => moduleOrder(moduleTable([B]), ['b'])).toThrow(/unknown shader module "a" \(required by b\)/);
    const x = '// @module x\n// @requires y\n';
    const y = '// @module y\n// @requires x\n';
    expect(() => moduleOrder(moduleTable([x, y]), ['x'])).toThrow(/cycle: x -> y -> x/);
    expect(() => moduleTable([A, A])).toThrow(/twice/);
  });

  it('splices modules at the pragma and keeps a line map', () => {
    const prog = '#version 300 es\n#pragma module c\n#pragma module b\nvoid main() {}';
    const r = resolveShader('p.vert', prog, moduleTable([A, B, C]));
    expect(r.modules).toEqual(['a', 'b', 'c']);
    expect(r.lines[0]).toMatchObject({ file: 'p.vert', line: 1 });
    expect(r.lines[1]).toMatchObject({ file: 'a', line: 1 });
    const last = r.lines[r.lines.length - 1];
    expect(last).toMatchObject({ file: 'p.vert', line: 4, text: 'void main() {}' });
    expect(r.text.split('\n')).toHaveLength(r.lines.length);
  });

  it('reports an error against its file and line, with the numbered source', () => {
    const prog = '#version 300 es\n#pragma module a\nvoid main() { oops; }';
    const r = resolveShader('p.frag', prog, moduleTable([A]));
    const line = r.lines.findIndex((l) => l.text.includes('oops')) + 1;
    const log = `ERROR: 0:${line}: 'oops' : undeclared identifier\nERROR: 0:${line}: '' : compilation terminated\n`;
    expect(parseInfoLog(log)[0]).toEqual({ line, message: "'oops' : undeclared identifier" });
    const text = formatShaderError('fragment', r, log);
    expect(text.split('\n')[0]).toBe("fragment shader failed to compile at p.frag:3: 'oops' : undeclared identifier; '' : compilation terminated");
    expect(text).toContain(`${line} [p.frag:3] void main() { oops; }`);
    expect(text).toContain("^^^ 'oops' : undeclared identifier");
  });

  it('every program of shaders/ resolves, starting with #version', () => {
    for (const p of [OUTLINE_PROGRAM, FILL_PROGRAM, SEGMENT_PROGRAM]) {
      for (const st of [p.vertex, p.fragment]) {
        const r = resolveShader(st.file, st.source, SHADER_MODULES);
        expect(r.text.startsWith('#version 300 es')).toBe(true);
        expect(r.text).not.toContain('#pragma module');
      }
    }
    expect(resolveShader('outline.vert', OUTLINE_PROGRAM.vertex.source, SHADER_MODULES).modules).toEqual(['kappa', 'panel', 'tables', 'line']);
  });
});
