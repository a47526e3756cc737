//! Coincident duplicate surfaces: the same polygon given twice, facing the same way.
//!
//! Real files carry them (a hospital model placed all its furniture and lamps twice; the
//! import clean-up in [`super::clean`] drops repeats inside one mesh file, but not a JSON
//! surface repeated under another name, nor a mesh included twice). They are not a valid
//! scene for radiosity: each copy gathers all the light that reaches either, so the pair
//! reflects (or, for a lamp, emits) twice what the one surface would. Measured on
//! `tests/data/panel_room_doubled.json` (the panel room with its furniture twice): the default
//! solve was 11.2 % too bright area-weighted against the path tracer, the ceiling +17.7 %, and
//! with a doubled shelf dense Gauss-Seidel diverged. The path tracer itself cannot say which
//! copy a ray hits. So the later copy is dropped with a warning that names both.
//!
//! Two surfaces coincide when their rings have the same number of points and every point of
//! one lies within 10⁻⁶ of the polygon's own size of the other's, in the same cyclic order
//! (any starting point), holes in the same order. The tolerance is the polygon's own, not the
//! scene's, so that a far-away speck cannot make distinct small surfaces "coincide". Copies
//! wound the other way (back to back) are two sides of a thin sheet, a valid scene: kept.
//! Partly overlapping coplanar surfaces are not detected.

use super::Surface;
use glam::DVec3;

/// Relative size (of the polygon's bounding-box diagonal) within which points coincide.
const COINCIDENT: f64 = 1e-6;

/// Warnings name at most this many dropped surfaces, then count the rest.
const NAMED_IN_WARNING: usize = 5;

/// Drops every surface that coincides with an earlier one (see the module docs) and returns
/// a warning if any was dropped. A two-sided copy makes the kept surface two-sided.
pub(super) fn drop_coincident_duplicates(surfaces: &mut Vec<Surface>) -> Option<String> {
    let keys: Vec<(DVec3, f64)> = surfaces.iter().map(centroid_and_tolerance).collect();
    let mut order: Vec<usize> = (0..surfaces.len()).collect();
    order.sort_by(|&a, &b| keys[a].0.x.total_cmp(&keys[b].0.x).then(a.cmp(&b)));
    // copy_of[i]: the earlier surface that i repeats.
    let mut copy_of: Vec<Option<usize>> = vec![None; surfaces.len()];
    for (rank, &i) in order.iter().enumerate() {
        let (ci, ti) = keys[i];
        for &k in order[..rank].iter().rev() {
            let (ck, tk) = keys[k];
            let tolerance = ti.max(tk);
            if ci.x - ck.x > tolerance {
                break;
            }
            if (ci - ck).abs().max_element() <= tolerance
                && coincide(&surfaces[i], &surfaces[k], tolerance)
            {
                let (first, later) = (i.min(k), i.max(k));
                if copy_of[later].is_none() {
                    copy_of[later] = Some(first);
                }
            }
        }
    }
    let root = |mut i: usize| {
        while let Some(first) = copy_of[i] {
            i = first;
        }
        i
    };
    let dropped: Vec<(usize, usize)> = (0..surfaces.len())
        .filter(|&i| copy_of[i].is_some())
        .map(|i| (i, root(i)))
        .collect();
    if dropped.is_empty() {
        return None;
    }
    for &(later, first) in &dropped {
        if surfaces[later].two_sided {
            surfaces[first].two_sided = true;
        }
    }
    let named: Vec<String> = dropped
        .iter()
        .take(NAMED_IN_WARNING)
        .map(|&(later, first)| {
            format!(
                "{:?} (a copy of {:?})",
                surfaces[later].name, surfaces[first].name
            )
        })
        .collect();
    let more = dropped.len().saturating_sub(NAMED_IN_WARNING);
    let warning = format!(
        "{} surface{} coincide{} with an earlier one (the same polygon, facing the same way) \
         and {} dropped: {}{}; two coincident copies would each gather all the light that \
         reaches either and reflect (or emit) it twice; remove the copies from the file",
        dropped.len(),
        if dropped.len() == 1 { "" } else { "s" },
        if dropped.len() == 1 { "s" } else { "" },
        if dropped.len() == 1 { "was" } else { "were" },
        named.join(", "),
        if more > 0 {
            format!(" and {more} more")
        } else {
            String::new()
        },
    );
    let mut index = 0;
    surfaces.retain(|_| {
        let keep = copy_of[index].is_none();
        index += 1;
        keep
    });
    Some(warning)
}

/// The mean of a surface's points and its coincidence tolerance.
fn centroid_and_tolerance(surface: &Surface) -> (DVec3, f64) {
    let points = &surface.polygon.points;
    let mut lo = DVec3::splat(f64::INFINITY);
    let mut hi = DVec3::splat(f64::NEG_INFINITY);
    let mut sum = DVec3::ZERO;
    for &p in points {
        lo = lo.min(p);
        hi = hi.max(p);
        sum += p;
    }
    let centroid = sum / points.len().max(1) as f64;
    (centroid, COINCIDENT * (hi - lo).length())
}

/// Whether two surfaces' rings match point for point within `tolerance`, each ring in the
/// same cyclic order from some starting point.
fn coincide(a: &Surface, b: &Surface, tolerance: f64) -> bool {
    let (pa, pb) = (&a.polygon, &b.polygon);
    if pa.points.len() != pb.points.len() || pa.ring_starts != pb.ring_starts {
        return false;
    }
    let ends = pa
        .ring_starts
        .iter()
        .skip(1)
        .copied()
        .chain([pa.points.len()]);
    pa.ring_starts.iter().zip(ends).all(|(&start, end)| {
        let (ra, rb) = (&pa.points[start..end], &pb.points[start..end]);
        let close = |p: DVec3, q: DVec3| (p - q).abs().max_element() <= tolerance;
        (0..ra.len()).any(|shift| (0..ra.len()).all(|k| close(ra[k], rb[(k + shift) % ra.len()])))
    })
}

#[cfg(test)]
mod tests {
    use crate::scene::{Scene, parse_scene};

    /// A scene of a lamp and the given surfaces (JSON objects without the material).
    fn scene(surfaces: &[(&str, &str)]) -> Scene {
        let mut list = vec![
            r#"{ "name": "lamp", "material": "lamp",
                 "polygon": [[0, 3, 0], [1, 3, 0], [1, 3, 1], [0, 3, 1]] }"#
                .to_string(),
        ];
        for (name, polygon) in surfaces {
            list.push(format!(
                r#"{{ "name": "{name}", "material": "white", "polygon": {polygon} }}"#
            ));
        }
        let json = format!(
            r#"{{ "materials": {{ "white": {{ "reflectance": [0.5, 0.5, 0.5] }},
                 "lamp": {{ "reflectance": [0, 0, 0], "emission": [1, 1, 1] }} }},
                 "surfaces": [{}] }}"#,
            list.join(",")
        );
        parse_scene(&json, "test", "test.json").unwrap()
    }

    fn names(scene: &Scene) -> Vec<&str> {
        scene.surfaces.iter().map(|s| s.name.as_str()).collect()
    }

    const FLOOR: &str = "[[0, 0, 0], [0, 0, 1], [1, 0, 1], [1, 0, 0]]";

    #[test]
    fn a_repeated_surface_is_dropped_with_a_warning_naming_both() {
        // The copy starts its ring at another corner: the same polygon all the same.
        let s = scene(&[
            ("floor", FLOOR),
            ("floor_copy", "[[1, 0, 1], [1, 0, 0], [0, 0, 0], [0, 0, 1]]"),
        ]);
        assert_eq!(names(&s), ["lamp", "floor"]);
        assert_eq!(s.warnings.len(), 1, "{:?}", s.warnings);
        assert!(
            s.warnings[0].starts_with(
                "test.json: 1 surface coincides with an earlier one (the same polygon, \
                 facing the same way) and was dropped: \"floor_copy\" (a copy of \"floor\")"
            ),
            "{}",
            s.warnings[0]
        );
    }

    #[test]
    fn chains_of_copies_name_the_first() {
        let s = scene(&[("a", FLOOR), ("b", FLOOR), ("c", FLOOR)]);
        assert_eq!(names(&s), ["lamp", "a"]);
        assert!(
            s.warnings[0].contains("2 surfaces coincide"),
            "{}",
            s.warnings[0]
        );
        assert!(
            s.warnings[0].contains("\"c\" (a copy of \"a\")"),
            "{}",
            s.warnings[0]
        );
    }

    #[test]
    fn back_to_back_near_and_distinct_surfaces_are_kept() {
        let s = scene(&[
            ("floor", FLOOR),
            // Wound the other way: the floor's underside, a valid thin sheet.
            ("underside", "[[0, 0, 0], [1, 0, 0], [1, 0, 1], [0, 0, 1]]"),
            // A millimetre above: a distinct surface (10⁻³ of its size, above 10⁻⁶).
            (
                "above",
                "[[0, 0.001, 0], [0, 0.001, 1], [1, 0.001, 1], [1, 0.001, 0]]",
            ),
            // Same centroid, other corners.
            (
                "diamond",
                "[[0.5, 0, -0.2], [-0.2, 0, 0.5], [0.5, 0, 1.2], [1.2, 0, 0.5]]",
            ),
            // A triangle inside the floor's outline.
            ("triangle", "[[0, 0, 0], [0, 0, 1], [1, 0, 1]]"),
        ]);
        assert_eq!(
            names(&s),
            ["lamp", "floor", "underside", "above", "diamond", "triangle"]
        );
        assert!(s.warnings.is_empty(), "{:?}", s.warnings);
    }

    #[test]
    fn tiny_surfaces_far_from_the_origin_keep_their_own_tolerance() {
        // Two 1 mm squares 2 mm apart, 10 km out: a tolerance from the scene's extent
        // (10⁻⁶ of 10 km is 1 cm) would merge them; the polygons' own (1.4 nm) does not.
        let square = |x: f64| {
            format!(
                "[[{x}, 0, 0], [{x}, 0, 0.001], [{}, 0, 0.001], [{}, 0, 0]]",
                x + 0.001,
                x + 0.001
            )
        };
        let (a, b) = (square(10_000.0), square(10_000.002));
        let s = scene(&[("floor", FLOOR), ("a", &a), ("b", &b), ("a_again", &a)]);
        assert_eq!(names(&s), ["lamp", "floor", "a", "b"]);
    }

    #[test]
    fn a_two_sided_copy_makes_the_kept_surface_two_sided() {
        let json = r#"{ "materials": { "white": { "reflectance": [0.5, 0.5, 0.5] },
            "lamp": { "reflectance": [0, 0, 0], "emission": [1, 1, 1] } },
            "surfaces": [
              { "name": "lamp", "material": "lamp", "polygon": [[0, 3, 0], [1, 3, 0], [1, 3, 1], [0, 3, 1]] },
              { "name": "sheet", "material": "white", "polygon": [[0, 0, 0], [0, 0, 1], [1, 0, 1], [1, 0, 0]] },
              { "name": "sheet_2", "material": "white", "two_sided": true,
                "polygon": [[0, 0, 0], [0, 0, 1], [1, 0, 1], [1, 0, 0]] } ] }"#;
        let s = parse_scene(json, "test", "test.json").unwrap();
        assert_eq!(names(&s), ["lamp", "sheet"]);
        assert!(s.surfaces[1].two_sided);
    }
}
