//! Reflectance per element: the material's, times the mean of its texture over the element.

use super::sample::uniform_point;
use super::{ElementId, Mesh};
use crate::mesh::sample::barycentric;
use crate::scene::imported::Texture;
use crate::scene::{MAX_IMPORTED_REFLECTANCE, Scene, SurfaceTexture};
use glam::DVec3;

/// Texture samples per element (a 4 × 4 stratified grid).
const SAMPLES_SIDE: usize = 4;

/// E of every element, per channel (W/m²): its surface material's emission, times the mean
/// of the surface's emission texture over the element where it has one.
pub fn element_emissions(scene: &Scene, mesh: &Mesh) -> Vec<[f64; 3]> {
    (0..mesh.len())
        .map(|i| {
            let e = &mesh.elements[i];
            let surface = &scene.surfaces[e.surface.0 as usize];
            let base = scene.materials[surface.material.0 as usize].emission;
            match &surface.emission_texture {
                Some(tex) if base.iter().any(|&x| x > 0.0) => {
                    let mean = mean_texture(scene, mesh, ElementId(i as u32), tex);
                    [0, 1, 2].map(|c| base[c] * mean[c].max(0.0))
                }
                _ => base,
            }
        })
        .collect()
}

/// The emission each surface's emitters sample (W/m² per channel, indexed by surface): the
/// material's, or for a surface with an emission texture its area-weighted mean over the
/// surface's elements (`emission`, from [`element_emissions`]), so that the emitter's power
/// A·E is the elements' Σ A·E exactly. The texture's variation within such a surface is then
/// seen only through the solution (the elements' radiosity), not through the direct light
/// that samples the emitter.
pub fn surface_emissions(scene: &Scene, mesh: &Mesh, emission: &[[f64; 3]]) -> Vec<[f64; 3]> {
    let mut sums = vec![([0.0; 3], 0.0); scene.surfaces.len()];
    for (e, emitted) in mesh.elements.iter().zip(emission) {
        let (sum, area) = &mut sums[e.surface.0 as usize];
        for c in 0..3 {
            sum[c] += e.area * emitted[c];
        }
        *area += e.area;
    }
    scene
        .surfaces
        .iter()
        .zip(sums)
        .map(|(surface, (sum, area))| {
            let own = scene.materials[surface.material.0 as usize].emission;
            if surface.emission_texture.is_some() && area > 0.0 {
                sum.map(|s| s / area)
            } else {
                own
            }
        })
        .collect()
}

/// ρ of every element, per channel.
pub fn element_reflectances(scene: &Scene, mesh: &Mesh) -> Vec<[f64; 3]> {
    (0..mesh.len())
        .map(|i| {
            let e = &mesh.elements[i];
            let surface = &scene.surfaces[e.surface.0 as usize];
            let base = scene.materials[surface.material.0 as usize].reflectance;
            match &surface.texture {
                None => base,
                Some(tex) => {
                    let mean = mean_texture(scene, mesh, ElementId(i as u32), tex);
                    [0, 1, 2].map(|c| (base[c] * mean[c]).clamp(0.0, MAX_IMPORTED_REFLECTANCE))
                }
            }
        })
        .collect()
}

/// The texture's mean over an element, from stratified points mapped to texture space.
fn mean_texture(scene: &Scene, mesh: &Mesh, id: ElementId, tex: &SurfaceTexture) -> [f64; 3] {
    let Some(texture) = scene.textures.get(tex.texture) else {
        return [1.0; 3];
    };
    let poly = &scene.surfaces[mesh.element(id).surface.0 as usize].polygon;
    let mut sum = [0.0; 3];
    let n = SAMPLES_SIDE * SAMPLES_SIDE;
    for k in 0..n {
        let u1 = ((k % SAMPLES_SIDE) as f64 + 0.5) / SAMPLES_SIDE as f64;
        let u2 = ((k / SAMPLES_SIDE) as f64 + 0.5) / SAMPLES_SIDE as f64;
        let (p, _) = uniform_point(mesh, id, u1, u2);
        let uv = uv_at(p, &poly.points, &poly.triangles, &tex.uvs);
        let texel = lookup(texture, uv);
        for c in 0..3 {
            sum[c] += f64::from(texel[c]);
        }
    }
    sum.map(|s| s / n as f64)
}

/// Texture coordinates at `p`, interpolated in the polygon triangle that contains it (or is
/// nearest, for points on edges).
fn uv_at(p: DVec3, points: &[DVec3], triangles: &[[u32; 3]], uvs: &[[f64; 2]]) -> [f64; 2] {
    let mut best = (f64::INFINITY, [0.0; 2]);
    for t in triangles {
        let [a, b, c] = t.map(|k| k as usize);
        let w = barycentric(p, points[a], points[b], points[c]);
        let q = points[a] * w[0] + points[b] * w[1] + points[c] * w[2];
        let miss = q.distance_squared(p);
        if miss < best.0 {
            let uv = [0, 1].map(|d| uvs[a][d] * w[0] + uvs[b][d] * w[1] + uvs[c][d] * w[2]);
            best = (miss, uv);
        }
    }
    best.1
}

/// Bilinear texel lookup with wrap-around (OBJ convention: v up).
fn lookup(texture: &Texture, [u, v]: [f64; 2]) -> [f32; 3] {
    let (w, h) = (texture.width, texture.height);
    if w == 0 || h == 0 || texture.pixels.len() < w * h {
        return [1.0; 3];
    }
    let x = u.rem_euclid(1.0) * w as f64 - 0.5;
    let y = (1.0 - v.rem_euclid(1.0)) * h as f64 - 0.5;
    let (x0, y0) = (x.floor(), y.floor());
    let (fx, fy) = ((x - x0) as f32, (y - y0) as f32);
    let at = |xi: f64, yi: f64| {
        let xi = (xi as i64).rem_euclid(w as i64) as usize;
        let yi = (yi as i64).rem_euclid(h as i64) as usize;
        texture.pixels[yi * w + xi]
    };
    let (p00, p10, p01, p11) = (
        at(x0, y0),
        at(x0 + 1.0, y0),
        at(x0, y0 + 1.0),
        at(x0 + 1.0, y0 + 1.0),
    );
    [0, 1, 2].map(|c| {
        let top = p00[c] * (1.0 - fx) + p10[c] * fx;
        let bottom = p01[c] * (1.0 - fx) + p11[c] * fx;
        top * (1.0 - fy) + bottom * fy
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lookup_is_bilinear_and_wraps() {
        let t = Texture {
            source: "t".into(),
            width: 2,
            height: 1,
            pixels: vec![[0.0; 3], [1.0; 3]],
        };
        // Texel centres at u = 0.25 and 0.75.
        assert!((lookup(&t, [0.25, 0.5])[0] - 0.0).abs() < 1e-6);
        assert!((lookup(&t, [0.75, 0.5])[0] - 1.0).abs() < 1e-6);
        assert!((lookup(&t, [0.5, 0.5])[0] - 0.5).abs() < 1e-6);
        assert!((lookup(&t, [1.25, 0.5])[0] - 0.0).abs() < 1e-6);
    }
}
