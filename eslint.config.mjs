// ESLint flat config for every TypeScript file of the repository: the client (client/), the
// TypeScript codec (shared-proto/ts/) and the Node scripts of the tests (tests/). `make lint-ts`
// runs it (part of `make lint`, so of `make test`).
//
// The rule set is kept modest on purpose: ESLint's and typescript-eslint's recommended rules
// (which include no-explicit-any: `tsc --strict` already checks the types, this keeps `any` out),
// and import-x/no-cycle (type-only imports included), because module cycles are what the code map
// forbids and tsc does not see.
// Rules that need type information are left out: they would double the lint time for little the
// strict tsconfigs do not already catch.
import js from '@eslint/js';
import { defineConfig } from 'eslint/config';
import { createNodeResolver, importX } from 'eslint-plugin-import-x';
import tseslint from 'typescript-eslint';

export default defineConfig(
  {
    ignores: ['**/node_modules/**', '**/dist/**', 'target/**', 'tests/artifacts/**'],
  },
  {
    files: ['**/*.{ts,mts,cts,js,mjs}'],
    extends: [js.configs.recommended, tseslint.configs.recommended],
    plugins: { 'import-x': importX },
    languageOptions: { ecmaVersion: 2022, sourceType: 'module' },
    settings: {
      // Which files import-x reads to follow imports (its default is .js only, which would make
      // no-cycle silently see no edges), and with which parser.
      'import-x/extensions': ['.ts', '.mts', '.cts', '.js', '.mjs'],
      'import-x/external-module-folders': ['node_modules'],
      'import-x/parsers': { '@typescript-eslint/parser': ['.ts', '.mts', '.cts'] },
      // Resolve what the bundler resolves: extensionless relative imports of .ts files and the
      // `kappa-proto` workspace package (node_modules/kappa-proto → shared-proto/ts), so that a
      // cycle through the codec is seen too.
      'import-x/resolver-next': [
        createNodeResolver({ extensions: ['.ts', '.mts', '.cts', '.js', '.mjs', '.json'] }),
      ],
    },
    rules: {
      'import-x/no-cycle': ['error', { includeTypes: true }],
    },
  },
);
