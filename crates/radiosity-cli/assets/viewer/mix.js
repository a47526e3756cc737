// The light-group mix on the CPU: L = Σ_g w_g c_g ⊙ L_g into one array (any number of
// groups, no per-vertex attribute limit), and the false colour scale of the result.
import { LUMINANCE } from './tonemap.js';

export function mixGroups(out, groups, weights, colours) {
  out.fill(0);
  groups.forEach((g, k) => {
    const f = colours[k].map((c) => c * weights[k]);
    if (f.every((x) => x === 0)) return;
    const d = g.data;
    for (let i = 0; i < out.length; i += 3) {
      out[i] += f[0] * d[i];
      out[i + 1] += f[1] * d[i + 1];
      out[i + 2] += f[2] * d[i + 2];
    }
  });
  // Not clipped here: the groups' shares are linear and may dip below 0 at a boundary vertex,
  // and the fragment shader clamps each pixel at 0, so that every pixel not at 0 or 1 is the
  // exact linear mix of the groups (which the browser tests check). Clipping per vertex would
  // bend the pixels around such a vertex.
}

// Decades the false colour bar spans below its top: enough for a lit room's walls and corners
// next to its lamps, few enough that the colours still separate.
export const DECADES = 3;

/**
 * The false colour scale, log10 W/m²: the top is the brightest vertex's radiosity π·(w · L)
 * (so emitters sit at the top), the bottom DECADES below.
 */
export function falseColourScale(radiance) {
  let max = 0;
  for (let i = 0; i < radiance.length; i += 3) {
    const b = Math.PI * (LUMINANCE[0] * radiance[i] + LUMINANCE[1] * radiance[i + 1]
      + LUMINANCE[2] * radiance[i + 2]);
    if (b > max) max = b;
  }
  if (!(max > 0)) max = 1; // an unlit (or not yet solved) model: any scale shows it all dark
  const log10Max = Math.log10(max);
  return { log: true, min: 10 ** (log10Max - DECADES), max, log10Min: log10Max - DECADES, log10Max };
}
