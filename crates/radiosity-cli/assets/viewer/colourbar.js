// The false colour bar: the colour map from bottom (scale.min) to top (scale.max) with its
// W/m² labels, one per decade, and the word "log" in its title so nobody reads it as linear.
import { viridis } from './colourmap.js';

export function drawColourBar(canvas, labels, title, scale) {
  const ctx = canvas.getContext('2d');
  const { width, height } = canvas;
  for (let y = 0; y < height; y++) {
    const [r, g, b] = viridis(1 - y / (height - 1));
    ctx.fillStyle = `rgb(${Math.round(255 * r)}, ${Math.round(255 * g)}, ${Math.round(255 * b)})`;
    ctx.fillRect(0, y, width, 1);
  }
  labels.replaceChildren();
  const span = scale.log10Max - scale.log10Min;
  for (let k = 0; k <= Math.round(span); k++) {
    const value = 10 ** (scale.log10Max - k);
    const label = document.createElement('span');
    label.style.top = `${(100 * k) / span}%`;
    label.textContent = `${formatNumber(value)} W/m²`;
    label.dataset.value = String(value);
    labels.append(label);
  }
  title.textContent = 'radiosity π·L (luminance), log scale';
}

/** Four significant digits, without exponent notation for everyday magnitudes. */
export function formatNumber(x) {
  if (x === 0) return '0';
  const a = Math.abs(x);
  return a >= 1e-3 && a < 1e6 ? Number(x.toPrecision(4)).toString() : x.toExponential(3);
}
