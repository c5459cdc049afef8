// Placeholder entry point: the WebGL2 client is not written yet. The geometry kernel it will draw
// with is in ./geom (pure functions, no DOM).
const root = document.querySelector<HTMLDivElement>('#app');
if (root !== null) {
  root.textContent = 'Kappa Arcade — client coming';
}
