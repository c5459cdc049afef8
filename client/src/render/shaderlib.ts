/**
 * Shader modules (STYLE.md 20): GLSL chunks that declare their name and dependencies, and the
 * resolution of a program source into one text with a line map, so that a compile error can be
 * reported against the file and line it came from.
 *
 * A chunk opens with `// @module NAME` and may declare `// @requires A, B`. A program source
 * pulls a chunk in with a line `#pragma module NAME`; the chunk's dependencies come first, and
 * every chunk appears once however often it is asked for. Pure functions: no GL, no DOM.
 */

/** A GLSL chunk: name, the modules it needs, its text. */
export interface ShaderModule {
  readonly name: string;
  readonly requires: readonly string[];
  readonly source: string;
}

/** Where one line of a resolved source came from. */
export interface SourceLine {
  /** The file (module name, or the program's own name). */
  readonly file: string;
  /** 1-based line in that file. */
  readonly line: number;
  readonly text: string;
}

/** A program source with its chunks spliced in. */
export interface ResolvedSource {
  readonly text: string;
  /** One entry per line of `text`. */
  readonly lines: readonly SourceLine[];
  /** The modules included, in order. */
  readonly modules: readonly string[];
}

const MODULE_RE = /^\s*\/\/\s*@module\s+([A-Za-z_][\w-]*)\s*$/m;
const REQUIRES_RE = /^\s*\/\/\s*@requires\s+(.+)$/gm;
const PRAGMA_RE = /^\s*#pragma\s+module\s+([A-Za-z_][\w-]*)\s*$/;

/** Parse a chunk's header. Throws if it has no `// @module` line. */
export function parseModule(source: string): ShaderModule {
  const m = MODULE_RE.exec(source);
  if (m === null || m[1] === undefined) {
    throw new Error('shader chunk without a "// @module NAME" line');
  }
  const requires: string[] = [];
  for (const r of source.matchAll(REQUIRES_RE)) {
    for (const name of (r[1] ?? '').split(',')) {
      const t = name.trim();
      if (t !== '') {
        requires.push(t);
      }
    }
  }
  return { name: m[1], requires, source };
}

/** A module table by name. Throws on a duplicate name. */
export function moduleTable(sources: readonly string[]): ReadonlyMap<string, ShaderModule> {
  const table = new Map<string, ShaderModule>();
  for (const s of sources) {
    const m = parseModule(s);
    if (table.has(m.name)) {
      throw new Error(`shader module "${m.name}" defined twice`);
    }
    table.set(m.name, m);
  }
  return table;
}

/**
 * The modules `names` need, dependencies first, each once. Throws on an unknown module or a
 * dependency cycle (naming the path).
 */
export function moduleOrder(table: ReadonlyMap<string, ShaderModule>, names: readonly string[]): string[] {
  const order: string[] = [];
  const state = new Map<string, 'visiting' | 'done'>();
  const visit = (name: string, path: readonly string[]): void => {
    const s = state.get(name);
    if (s === 'done') {
      return;
    }
    if (s === 'visiting') {
      throw new Error(`shader module cycle: ${[...path, name].join(' -> ')}`);
    }
    const m = table.get(name);
    if (m === undefined) {
      throw new Error(`unknown shader module "${name}"${path.length > 0 ? ` (required by ${path[path.length - 1]})` : ''}`);
    }
    state.set(name, 'visiting');
    for (const r of m.requires) {
      visit(r, [...path, name]);
    }
    state.set(name, 'done');
    order.push(name);
  };
  for (const n of names) {
    visit(n, []);
  }
  return order;
}

/**
 * Splice the chunks into a program source: each `#pragma module NAME` line is replaced by the
 * modules it needs that are not included yet (dependencies first). `file` names the program in
 * the line map.
 */
export function resolveShader(
  file: string,
  source: string,
  table: ReadonlyMap<string, ShaderModule>,
): ResolvedSource {
  const included = new Set<string>();
  const modules: string[] = [];
  const lines: SourceLine[] = [];
  const own = source.split('\n');
  own.forEach((text, i) => {
    const m = PRAGMA_RE.exec(text);
    if (m === null || m[1] === undefined) {
      lines.push({ file, line: i + 1, text });
      return;
    }
    for (const name of moduleOrder(table, [m[1]])) {
      if (included.has(name)) {
        continue;
      }
      included.add(name);
      modules.push(name);
      const mod = table.get(name) as ShaderModule; // moduleOrder checked that it exists
      mod.source.split('\n').forEach((t, j) => lines.push({ file: name, line: j + 1, text: t }));
    }
  });
  return { text: lines.map((l) => l.text).join('\n'), lines, modules };
}

/** One diagnostic of a GLSL info log. */
export interface ShaderDiagnostic {
  /** 1-based line of the resolved source, or 0 if the log named none. */
  readonly line: number;
  readonly message: string;
}

/**
 * Parse a GLSL info log (`ERROR: 0:12: 'x' : undeclared identifier`, ANGLE and Mesa style).
 */
export function parseInfoLog(log: string): ShaderDiagnostic[] {
  const out: ShaderDiagnostic[] = [];
  for (const raw of log.split('\n')) {
    const text = raw.trim();
    if (text === '' || text === '\0') {
      continue;
    }
    const m = /^(?:ERROR|WARNING):\s*\d+:(\d+):\s*(.*)$/.exec(text);
    if (m !== null && m[1] !== undefined) {
      out.push({ line: Number.parseInt(m[1], 10), message: m[2] ?? '' });
    } else {
      out.push({ line: 0, message: text });
    }
  }
  return out;
}

/**
 * The numbered listing of a resolved source with each diagnostic printed under its line, and
 * the file and line it came from (twgl's addLineNumbersWithError, with the module offsets):
 *
 *     12 [outline.vert:7]  vec2 a = undefinedThing;
 *        ^^^ 'undefinedThing' : undeclared identifier
 */
export function formatShaderError(stage: string, resolved: ResolvedSource, log: string): string {
  const diags = parseInfoLog(log);
  const byLine = new Map<number, string[]>();
  for (const d of diags) {
    const list = byLine.get(d.line) ?? [];
    list.push(d.message);
    byLine.set(d.line, list);
  }
  const width = String(resolved.lines.length).length;
  const out: string[] = [];
  const first = diags.find((d) => d.line > 0);
  const where = first !== undefined ? resolved.lines[first.line - 1] : undefined;
  out.push(
    `${stage} shader failed to compile` +
      (where !== undefined ? ` at ${where.file}:${where.line}` : '') +
      `: ${diags.map((d) => d.message).join('; ') || log.trim()}`,
  );
  resolved.lines.forEach((l, i) => {
    const n = String(i + 1).padStart(width, ' ');
    out.push(`${n} [${l.file}:${l.line}] ${l.text}`);
    for (const msg of byLine.get(i + 1) ?? []) {
      out.push(`${' '.repeat(width)} ^^^ ${msg}`);
    }
  });
  for (const msg of byLine.get(0) ?? []) {
    out.push(`^^^ ${msg}`);
  }
  return out.join('\n');
}
