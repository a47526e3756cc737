// Lints the viewer page's own modules and the browser tests; vendor/ is three.js, unmodified.
// The page lives outside web/ (crates/radiosity-cli/assets/viewer/), so patterns are relative
// to the repository root: `npm run lint` runs eslint there and names this file.
import js from '@eslint/js';
import globals from 'globals';

export default [
  { ignores: ['**/node_modules/', 'crates/radiosity-cli/assets/viewer/vendor/'] },
  { ...js.configs.recommended },
  {
    files: ['crates/radiosity-cli/assets/viewer/**/*.js'],
    languageOptions: { ecmaVersion: 2022, sourceType: 'module', globals: globals.browser },
  },
  {
    files: ['web/tests/**/*.mjs', 'web/tools/**/*.mjs', 'web/eslint.config.js'],
    // The tests' page.evaluate callbacks run in the page: browser globals too.
    languageOptions: { ecmaVersion: 2022, sourceType: 'module', globals: { ...globals.node, ...globals.browser } },
  },
];
