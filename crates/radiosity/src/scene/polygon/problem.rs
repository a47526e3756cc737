//! What is wrong with a polygon: the problems [`build_polygon`](super::build_polygon) reports, as sentences with a fix.

use super::*;

/// Names a ring of a polygon in messages. Hole numbers are 0-based indices into the `holes`
/// slice given to [`build_polygon`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum RingName {
    /// The outer boundary.
    Outer,
    /// The hole with this 0-based index.
    Hole(usize),
}

impl RingName {
    /// The name of ring `index` in the outer-then-holes order of [`PlanarPolygon::ring_starts`].
    pub(super) fn from_index(index: usize) -> Self {
        match index {
            0 => Self::Outer,
            i => Self::Hole(i - 1),
        }
    }
}

impl fmt::Display for RingName {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Outer => f.write_str("the outer ring"),
            Self::Hole(i) => write!(f, "hole {i}"),
        }
    }
}

/// Why a polygon was rejected. `Display` gives a one-sentence problem; [`PolygonProblem::fix`]
/// gives a one-sentence fix.
///
/// Vertex and edge numbers are 0-based within their ring; edge `k` runs from vertex `k` to
/// vertex `k + 1` (the last edge closes the ring back to vertex 0).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum PolygonProblem {
    /// A ring has fewer than three vertices.
    #[error("A polygon ring needs at least 3 vertices, but {ring} has {count}.")]
    TooFewVertices {
        /// The short ring.
        ring: RingName,
        /// Its number of vertices.
        count: usize,
    },
    /// A coordinate is NaN, infinite, or so large (beyond ±1e100) that distances would
    /// overflow.
    #[error("Vertex {vertex} of {ring} has a coordinate that is NaN, infinite or beyond ±1e100.")]
    NonFinite {
        /// The ring of the bad vertex.
        ring: RingName,
        /// The bad vertex's index in its ring.
        vertex: usize,
    },
    /// The polygon's area is below about 1e-12 times its squared diameter: all vertices
    /// coincide or are collinear, or the outer ring encloses (almost) nothing.
    #[error("The polygon has (almost) zero area: its vertices coincide or lie on one line.")]
    ZeroArea,
    /// A vertex is further from the best-fit plane than the tolerance allows.
    #[error(
        "The polygon is not planar: vertex {vertex} lies {dev} from the best-fit plane, \
         {pct} % of the polygon's diameter of {dia} (in the scene's length unit).",
        dev = number_text(.max_deviation),
        dia = number_text(.diameter),
        pct = percent_text(.max_deviation, .diameter)
    )]
    NonPlanar {
        /// Largest distance of a vertex from the best-fit plane.
        max_deviation: f64,
        /// The polygon's diameter (largest distance between two vertices).
        diameter: f64,
        /// Index of the furthest vertex in the outer-then-holes order of
        /// [`PlanarPolygon::points`].
        vertex: usize,
    },
    /// Two edges cross, touch or overlap (within a ring or between rings), or an edge folds
    /// back onto the previous one.
    #[error("Edge {edge_a} of {ring_a} crosses, touches or overlaps edge {edge_b} of {ring_b}.")]
    SelfIntersecting {
        /// The ring of the first edge.
        ring_a: RingName,
        /// The first edge's index in its ring.
        edge_a: usize,
        /// The ring of the second edge.
        ring_b: RingName,
        /// The second edge's index in its ring.
        edge_b: usize,
    },
    /// A hole is not inside the outer ring, or lies inside another hole.
    #[error("Hole {hole} does not lie inside the outer ring, or it lies inside another hole.")]
    HoleOutside {
        /// The 0-based index of the misplaced hole.
        hole: usize,
    },
    /// A vertex coincides with the next one in its ring (the last vertex is followed by the
    /// first).
    #[error("Vertex {vertex} of {ring} coincides with the vertex that follows it in the ring.")]
    DuplicateVertex {
        /// The ring of the repeated vertex.
        ring: RingName,
        /// The index of the first of the two coincident vertices.
        vertex: usize,
    },
}

impl PolygonProblem {
    /// A one-sentence suggestion of how to fix the polygon in the scene file.
    pub fn fix(&self) -> String {
        match self {
            Self::TooFewVertices {
                ring: RingName::Outer,
                ..
            } => "Give the outer ring at least 3 distinct vertices, or remove the polygon."
                .to_string(),
            Self::TooFewVertices { ring, .. } => {
                format!("Give {ring} at least 3 distinct vertices, or remove the hole.")
            }
            Self::NonFinite { ring, vertex } => {
                format!("Replace vertex {vertex} of {ring} with finite coordinates.")
            }
            Self::ZeroArea => {
                "Remove the degenerate polygon, or give its vertices an extent in two \
                               directions."
                    .to_string()
            }
            Self::NonPlanar { vertex, .. } => format!(
                "Move vertex {vertex} onto the plane of the others, or split the polygon into \
                 planar pieces such as triangles."
            ),
            Self::SelfIntersecting {
                ring_a,
                ring_b,
                edge_a,
                edge_b,
            } => match (ring_a, ring_b) {
                (a, b) if a == b => format!(
                    "Move or reorder the vertices of {a} so that its edges meet only at shared \
                     corners (edges {edge_a} and {edge_b} must not cross, touch or fold back; \
                     split a figure-eight into two polygons)."
                ),
                (RingName::Outer, hole) | (hole, RingName::Outer) => format!(
                    "Shrink or move {hole} so that it lies strictly inside the outer ring \
                     without touching it."
                ),
                (a, b) => format!(
                    "Separate {a} and {b} so that they neither touch nor overlap, or merge them \
                     into one hole."
                ),
            },
            Self::HoleOutside { hole } => format!(
                "Move hole {hole} strictly inside the outer ring and outside every other hole, \
                 or remove it."
            ),
            Self::DuplicateVertex { ring, vertex } => format!(
                "Remove the repeated vertex {vertex} of {ring}; do not close a ring by repeating \
                 its first vertex at the end."
            ),
        }
    }
}

/// Four significant digits, in plain notation for everyday magnitudes.
pub(super) fn number_text(x: &f64) -> String {
    let magnitude = x.abs();
    if magnitude == 0.0 || !magnitude.is_finite() {
        format!("{x}")
    } else if (1e-3..1e7).contains(&magnitude) {
        let decimals = (3 - magnitude.log10().floor() as i32).max(0) as usize;
        format!("{x:.decimals$}")
    } else {
        format!("{x:.3e}")
    }
}

/// `part` as a percentage of `whole`, with one decimal.
pub(super) fn percent_text(part: &f64, whole: &f64) -> String {
    format!("{:.1}", 100.0 * part / whole)
}
