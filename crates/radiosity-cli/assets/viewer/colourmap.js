// The false-colour map: viridis (perceptually uniform, readable by colour-blind viewers, and
// monotonic in lightness, so brighter always means more W/m²). A degree-6 polynomial fit of
// matplotlib's viridis (Matt Zucker's fit, CC0), so the shader and the colour bar compute the
// same colour from the same coefficients instead of sampling a texture.
const COEFFICIENTS = [
  [0.2777273272234177, 0.005407344544966578, 0.3340998053353061],
  [0.1050930431085774, 1.404613529898575, 1.384590162594685],
  [-0.3308618287255563, 0.214847559468213, 0.09509516302823659],
  [-4.634230498983486, -5.799100973351585, -19.33244095627987],
  [6.228269936347081, 14.17993336680509, 56.69055260068105],
  [4.776384997670288, -13.74514537774601, -65.35303263337234],
  [-5.435455855934631, 4.645852612178535, 26.3124352495832],
];

/** viridis(t) for t in [0, 1]: display (sRGB-encoded) colour, each channel in [0, 1]. */
export function viridis(t) {
  const x = Math.min(Math.max(t, 0), 1);
  const out = [0, 0, 0];
  for (let c = 0; c < 3; c++) {
    let v = 0;
    for (let k = COEFFICIENTS.length - 1; k >= 0; k--) v = COEFFICIENTS[k][c] + x * v;
    out[c] = Math.min(Math.max(v, 0), 1);
  }
  return out;
}

const vec3 = (c) => `vec3(${c.map((x) => x.toPrecision(17)).join(', ')})`;

/** The same polynomial as a GLSL function `vec3 viridis(float t)`. */
export const viridisGlsl = `
vec3 viridis(float t) {
  float x = clamp(t, 0.0, 1.0);
  vec3 v = ${vec3(COEFFICIENTS[COEFFICIENTS.length - 1])};
${COEFFICIENTS.slice(0, -1).reverse().map((c) => `  v = ${vec3(c)} + x * v;`).join('\n')}
  return clamp(v, 0.0, 1.0);
}`;
