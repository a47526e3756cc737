// The material that shows the solution as solved: no three.js lights, no three.js tone mapping
// or colour-space conversion. The fragment shader does exactly `radiosity render`'s PNG tone
// map (crates/radiosity/src/io/image_file/png.rs): L × 2^exposure, clamp to [0, 1], the sRGB
// transfer curve of IEC 61966-2-1, and writes the encoded value raw; the 8-bit framebuffer
// rounds it to the nearest of 256 levels as the PNG encoder does.
import { ShaderMaterial, FrontSide } from 'three';
import { viridisGlsl } from './colourmap.js';

/** Rec. 709 luminance weights: the scalar the false colour shows is π·(w · L). */
export const LUMINANCE = [0.2126, 0.7152, 0.0722];

const vertexShader = `
attribute vec3 radiance; // the mixed outgoing radiance, W/(m²·sr), linear
varying vec3 vRadiance;
void main() {
  vRadiance = radiance;
  gl_Position = projectionMatrix * modelViewMatrix * vec4(position, 1.0);
}`;

const fragmentShader = `
uniform float exposureScale; // 2^stops
uniform bool falseColour;
uniform float log10Min;      // false colour: log10 of the W/m² at the bottom of the bar
uniform float log10Max;
varying vec3 vRadiance;
${viridisGlsl}
float srgb(float x) {
  return x <= 0.0031308 ? 12.92 * x : 1.055 * pow(x, 1.0 / 2.4) - 0.055;
}
void main() {
  vec3 colour;
  if (falseColour) {
    float b = 3.14159265358979 * dot(vRadiance, vec3(${LUMINANCE.join(', ')}));
    float t = (log(max(b, 1e-30)) / log(10.0) - log10Min) / (log10Max - log10Min);
    colour = viridis(t);
  } else {
    vec3 v = clamp(vRadiance * exposureScale, 0.0, 1.0);
    colour = vec3(srgb(v.r), srgb(v.g), srgb(v.b));
  }
  gl_FragColor = vec4(colour, 1.0);
}`;

export function createRadianceMaterial() {
  return new ShaderMaterial({
    vertexShader,
    fragmentShader,
    uniforms: {
      exposureScale: { value: 1 },
      falseColour: { value: false },
      log10Min: { value: -3 },
      log10Max: { value: 0 },
    },
    // Radiosity surfaces are one-sided: each side that receives light is its own element,
    // and a floor often has a down-facing twin at the same place (the living room's has).
    // Drawing back faces would z-fight the lit side against its unlit twin, so only the front
    // (the side the radiance leaves from) is drawn, as the solve sees it.
    side: FrontSide,
    toneMapped: false,
  });
}
