//! Solving the radiosity equation B_i = E_i + ρ_i Σ_j F_ij B_j, i.e. M·B = E with
//! M_ii = 1 − ρ_i F_ii and M_ij = −ρ_i F_ij, per colour channel (docs/method.md).
//!
//! The iterative solvers stop when the relative residual ‖E − M·B‖₂ / ‖E‖₂ of every channel
//! is at most the tolerance, starting from B = E.

pub mod adaptive;
mod direct;
pub mod groups;
pub mod hierarchical;
mod iterative;
pub mod power_bound;
mod progressive;

pub use progressive::{FrameHook, Progressive};

use crate::error::{Error, Result};
use crate::formfactor::FormFactors;
use crate::mesh::{Mesh, Side};
use crate::progress::Monitor;
use crate::scene::Scene;
use std::time::Instant;

/// Which solver to use.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SolverKind {
    /// Every B_j on the right from the previous sweep; rows in parallel.
    Jacobi,
    /// Updates in place, B_j from this sweep for j < i; converges faster.
    GaussSeidel,
    /// LU factorisation with partial pivoting: exact up to rounding, O(n³), small scenes only.
    Direct,
    /// Progressive refinement: shoot the largest unshot power first (Cohen et al. 1988).
    /// [`Progressive`] steps it and shows intermediate states with the paper's ambient term;
    /// [`solve_progressive_steps`] stops it after a number of shots.
    Progressive,
    /// Hierarchical radiosity with clustering (Hanrahan et al. 1991; Smits et al. 1994): no
    /// dense matrix, links between pieces of the scene at the level the error allows. Needs
    /// the geometry, so it runs through [`crate::pipeline`], not [`solve`].
    Hierarchical,
    /// Gauss-Seidel while the dense matrix is small enough, hierarchical beyond
    /// ([`SolverKind::resolve`]).
    Auto,
}

crate::error::names!(SolverKind, "solver", {
    Jacobi => "jacobi",
    GaussSeidel => "gauss-seidel",
    Direct => "direct",
    Progressive => "progressive",
    Hierarchical => "hierarchical",
    Auto => "auto",
});

impl SolverKind {
    /// The solver [`SolverKind::Auto`] stands for at about `elements` elements: a dense
    /// solver up to [`AUTO_DENSE_ELEMENTS`] (its matrix is then at most 400 MB and its form
    /// factors take seconds), the hierarchical one beyond. Other kinds are themselves.
    pub fn resolve(self, elements: usize) -> SolverKind {
        match self {
            SolverKind::Auto if elements > AUTO_DENSE_ELEMENTS => SolverKind::Hierarchical,
            SolverKind::Auto => SolverKind::GaussSeidel,
            other => other,
        }
    }

    /// True for the solvers that need the dense form-factor matrix.
    pub fn is_dense(self) -> bool {
        !matches!(self, SolverKind::Hierarchical | SolverKind::Auto)
    }
}

/// The most elements for which [`SolverKind::Auto`] chooses a dense solver.
pub const AUTO_DENSE_ELEMENTS: usize = 10_000;

/// Settings of the solve.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SolveOptions {
    /// Which solver runs.
    pub solver: SolverKind,
    /// Stop when ‖E − M·B‖₂ / ‖E‖₂ ≤ tolerance in every channel.
    pub tolerance: f64,
    /// Give up (with [`Error::NotConverged`]) after this many sweeps.
    pub max_iterations: usize,
}

impl Default for SolveOptions {
    fn default() -> Self {
        SolveOptions {
            solver: SolverKind::Auto,
            tolerance: 1e-4,
            max_iterations: 10_000,
        }
    }
}

impl SolveOptions {
    /// Checks the options for a mesh of about `elements` elements, before any work is done.
    pub fn validate(&self, elements: usize) -> Result<()> {
        if !(self.tolerance > 0.0 && self.tolerance.is_finite()) {
            return Err(Error::InvalidOption {
                problem: format!("the tolerance {} is not a positive number", self.tolerance),
                fix: "give a relative residual tolerance such as 1e-4".into(),
            });
        }
        if self.solver == SolverKind::Direct && elements > direct::MAX_DIRECT_ELEMENTS {
            return Err(Error::InvalidOption {
                problem: format!(
                    "the direct solver is limited to {} elements, the mesh will have about {elements}",
                    direct::MAX_DIRECT_ELEMENTS
                ),
                fix: "use `solver=gauss-seidel`, or fewer `elements`".into(),
            });
        }
        Ok(())
    }
}

/// What the solve did.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct SolveReport {
    /// Name of the solver that ran (`jacobi`, `gauss-seidel`, `direct`, `progressive` or
    /// `hierarchical`).
    pub solver: &'static str,
    /// Sweeps performed (0 for the direct solver, shots for progressive refinement).
    pub iterations: usize,
    /// Final relative residual, the largest over the channels.
    pub residual: f64,
    /// Relative residual before the first sweep and after each sweep (progressive: after
    /// every n shots, n being the element count).
    pub residual_history: Vec<f64>,
    /// Wall time in seconds.
    pub seconds: f64,
    /// The tolerance asked for (relative residual).
    pub tolerance: f64,
    /// Present when a dense solve had to scale senders down so that no bounce could gain
    /// power ([`power_bound`]): a sign of coincident or overlapping surfaces.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub power_bound: Option<PowerBoundReport>,
}

/// What the power bound of a dense solve changed ([`power_bound`]).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct PowerBoundReport {
    /// The largest share of its power that one bounce returned from a sender, before
    /// scaling (above 1 only for unsound factors).
    pub max_share: f64,
    /// Senders whose factors were scaled down to a share of 1.
    pub capped_senders: usize,
}

/// Radiosity per element, in W/m² per RGB channel.
#[derive(Clone, Debug)]
pub struct Solution {
    /// Radiosity of each element, indexed by [`ElementId`](crate::mesh::ElementId).
    pub radiosity: Vec<[f64; 3]>,
    /// What the solve did.
    pub report: SolveReport,
}

/// Adds ρ_i·H_i to each element's emission: the light it reflects of its direct irradiance
/// from lights that are not surfaces (nothing when `direct` is empty).
pub fn add_reflected_direct(
    emission: &mut [[f64; 3]],
    reflectance: &[[f64; 3]],
    direct: &[[f64; 3]],
) {
    for ((e, rho), h) in emission.iter_mut().zip(reflectance).zip(direct) {
        for c in 0..3 {
            e[c] += rho[c] * h[c];
        }
    }
}

/// The linear system: form factors with each element's reflectance and emission.
pub struct System<'a> {
    /// F_ij between the elements.
    pub form_factors: &'a FormFactors,
    /// A_i in m² (progressive refinement shoots by reciprocity, F_ji = F_ij A_i / A_j).
    pub areas: Vec<f64>,
    /// ρ_i per channel.
    pub reflectance: Vec<[f64; 3]>,
    /// E_i in W/m² per channel.
    pub emission: Vec<[f64; 3]>,
    /// The factors of sender j are used as F_ij t_j, so that no bounce gains power
    /// ([`power_bound`]); the default (no scales) uses them as they are.
    pub sender_scales: power_bound::SenderScales,
}

impl<'a> System<'a> {
    /// The system of a meshed scene.
    pub fn new(scene: &Scene, mesh: &Mesh, form_factors: &'a FormFactors) -> System<'a> {
        let reflectance = crate::mesh::reflectance::element_reflectances(scene, mesh);
        let emission = crate::mesh::reflectance::element_emissions(scene, mesh);
        let areas: Vec<f64> = mesh.elements.iter().map(|e| e.area).collect();
        let sender_scales = power_bound::sender_scales(form_factors, &areas, &reflectance);
        System {
            form_factors,
            areas,
            reflectance,
            emission,
            sender_scales,
        }
    }

    /// The system with the direct irradiance `direct` (W/m² per element, from lights that
    /// are not surfaces, [`crate::sources::element_direct`]) reflected into its source term:
    /// E_i + ρ_i·H_i. An empty `direct` leaves it as it is.
    pub fn with_direct(mut self, direct: &[[f64; 3]]) -> System<'a> {
        add_reflected_direct(&mut self.emission, &self.reflectance, direct);
        self
    }

    /// t_j, the scale of sender j's factors (1 unless the power bound scaled it).
    pub fn sender_scale(&self, j: usize) -> f64 {
        self.sender_scales.scales.get(j).copied().unwrap_or(1.0)
    }

    /// F_ij t_j, the factor the solvers use.
    pub fn factor(&self, i: usize, j: usize) -> f64 {
        self.form_factors.get(i, j) * self.sender_scale(j)
    }

    /// The power bound's report, if it scaled any sender.
    pub fn power_bound_report(&self) -> Option<PowerBoundReport> {
        (self.sender_scales.capped > 0).then_some(PowerBoundReport {
            max_share: self.sender_scales.max_share,
            capped_senders: self.sender_scales.capped,
        })
    }

    /// Elements, the unknowns of the system.
    pub fn len(&self) -> usize {
        self.emission.len()
    }

    /// True for a system of no elements.
    pub fn is_empty(&self) -> bool {
        self.emission.is_empty()
    }

    /// Σ_j F_ij t_j B_j for row i, per channel.
    fn gather(&self, i: usize, b: &[[f64; 3]]) -> [f64; 3] {
        let mut sum = [0.0; 3];
        let row = self.form_factors.row(i);
        if self.sender_scales.scales.is_empty() {
            for (&f, bj) in row.iter().zip(b) {
                let f = f64::from(f);
                sum[0] += f * bj[0];
                sum[1] += f * bj[1];
                sum[2] += f * bj[2];
            }
        } else {
            for ((&f, bj), t) in row.iter().zip(b).zip(&self.sender_scales.scales) {
                let f = f64::from(f) * t;
                sum[0] += f * bj[0];
                sum[1] += f * bj[1];
                sum[2] += f * bj[2];
            }
        }
        sum
    }

    /// ‖E − M·B‖₂ / ‖E‖₂ per channel, the largest over channels with emission.
    pub fn relative_residual(&self, b: &[[f64; 3]]) -> f64 {
        use rayon::prelude::*;
        let scale = self.channel_scale();
        let per_row: Vec<[f64; 3]> = (0..self.len())
            .into_par_iter()
            .map(|i| {
                let g = self.gather(i, b);
                let mut r = [0.0; 3];
                for c in 0..3 {
                    let residual =
                        (self.emission[i][c] - b[i][c] + self.reflectance[i][c] * g[c]) * scale[c];
                    r[c] = residual * residual;
                }
                r
            })
            .collect();
        let squares = sum_in_order(&per_row);
        self.relative(squares)
    }

    /// Relative residual from per-channel sums of squared residuals.
    fn relative(&self, squares: [f64; 3]) -> f64 {
        relative_norm(squares, &self.emission, self.channel_scale())
    }

    /// 1 / max_i |E_i| per channel (1 for a dark channel): residuals are squared after this
    /// scaling, so that neither huge nor tiny emissions overflow or underflow the norms.
    pub(crate) fn channel_scale(&self) -> [f64; 3] {
        channel_scale(&self.emission)
    }
}

/// 1 / max_i |E_i| per channel (1 for a dark channel), the scaling residual norms use.
pub(crate) fn channel_scale(emission: &[[f64; 3]]) -> [f64; 3] {
    let mut max = [0.0f64; 3];
    for e in emission {
        for c in 0..3 {
            max[c] = max[c].max(e[c].abs());
        }
    }
    max.map(|m| {
        if m > 0.0 && m.is_finite() {
            1.0 / m
        } else {
            1.0
        }
    })
}

/// √(squares / ‖scale·E‖²) per channel, the largest over the channels that emit (NaN wins,
/// so that a diverged solve is never "converged"). `squares` are sums of residuals squared
/// after multiplying by `scale`.
pub(crate) fn relative_norm(squares: [f64; 3], emission: &[[f64; 3]], scale: [f64; 3]) -> f64 {
    let mut e2 = [0.0; 3];
    for e in emission {
        for c in 0..3 {
            let scaled = e[c] * scale[c];
            e2[c] += scaled * scaled;
        }
    }
    (0..3)
        .filter(|&c| e2[c] > 0.0)
        .map(|c| (squares[c] / e2[c]).sqrt())
        .fold(0.0, |a: f64, b| if b.is_nan() || b > a { b } else { a })
}

/// Sums per-row values sequentially, so that the result does not depend on how rayon split
/// the rows between threads (floating-point addition is not associative).
fn sum_in_order(rows: &[[f64; 3]]) -> [f64; 3] {
    rows.iter()
        .fold([0.0; 3], |a, r| [a[0] + r[0], a[1] + r[1], a[2] + r[2]])
}

/// Solves the system with the chosen solver.
pub fn solve(
    system: &System<'_>,
    options: &SolveOptions,
    monitor: Monitor<'_>,
) -> Result<Solution> {
    options.validate(system.len())?;
    let start = Instant::now();
    let solver = options.solver.resolve(system.len());
    let (radiosity, iterations, history) = match solver {
        SolverKind::Jacobi => iterative::jacobi(system, options, monitor)?,
        SolverKind::GaussSeidel => iterative::gauss_seidel(system, options, monitor)?,
        SolverKind::Progressive => progressive::progressive(system, options, monitor)?,
        SolverKind::Direct => {
            let b = direct::solve_direct(system, monitor)?;
            let residual = system.relative_residual(&b);
            (b, 0, vec![residual])
        }
        SolverKind::Hierarchical | SolverKind::Auto => {
            return Err(Error::InvalidOption {
                problem: "the hierarchical solver works on the scene, not on a matrix".into(),
                fix: "solve through radiosity::pipeline (solve_scene or solve_prepared)".into(),
            });
        }
    };
    let residual = history.last().copied().unwrap_or(0.0);
    Ok(Solution {
        radiosity,
        report: SolveReport {
            solver: solver.name(),
            iterations,
            residual,
            residual_history: history,
            seconds: start.elapsed().as_secs_f64(),
            tolerance: options.tolerance,
            power_bound: system.power_bound_report(),
        },
    })
}

/// Where a stepped progressive solve ([`solve_progressive_steps`]) stopped: what an image
/// of an intermediate state shows and how far it is from converged.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct ProgressiveState {
    /// Shots made.
    pub shots: usize,
    /// Whether the tolerance was reached (at or before `shots`): then the state is the
    /// solution, and the ambient term is a small multiple of the residual relative to the
    /// mean radiosity (about 23 times on the Cornell box).
    pub converged: bool,
    /// The ambient term R · Σ ΔB_i A_i / Σ A_i (W/m² per channel), [`Progressive::ambient`].
    pub ambient: [f64; 3],
    /// R = 1 / (1 − ρ_avg) per channel.
    pub interreflection_factor: [f64; 3],
    /// Σ ΔB_i A_i per channel, in W: power received but not yet shot.
    pub unshot_power: [f64; 3],
    /// B_i + ρ_i · ambient per element (W/m²), for display only.
    #[serde(skip)]
    pub display_radiosity: Vec<[f64; 3]>,
}

/// Progressive refinement through [`Progressive`], stopped after at most `shots` shots (if
/// given; not an error: an intermediate state) or at the tolerance, whichever comes first,
/// calling `frames`'s hook with the state after every so many shots. The solution holds the
/// radiosity B shot so far (its report counts the shots and gives the residual of that B);
/// the state has the display radiosity with the ambient term. `options.solver` must be
/// [`SolverKind::Progressive`].
pub fn solve_progressive_steps(
    system: &System<'_>,
    options: &SolveOptions,
    shots: Option<usize>,
    frames: Option<FrameHook<'_>>,
    monitor: Monitor<'_>,
) -> Result<(Solution, ProgressiveState)> {
    options.validate(system.len())?;
    validate_progressive(options.solver, shots, frames.as_ref().map(|f| f.0))?;
    let start = Instant::now();
    let (state, history) = progressive::run(system, options, shots, frames, monitor)?;
    let residual = history.last().copied().unwrap_or(0.0);
    let progress = ProgressiveState {
        shots: state.shots(),
        converged: residual.is_finite() && residual <= options.tolerance,
        ambient: state.ambient(),
        interreflection_factor: state.interreflection_factor(),
        unshot_power: state.unshot_power(),
        display_radiosity: state.display_radiosity(),
    };
    let solution = Solution {
        report: SolveReport {
            solver: SolverKind::Progressive.name(),
            iterations: state.shots(),
            residual,
            residual_history: history,
            seconds: start.elapsed().as_secs_f64(),
            tolerance: options.tolerance,
            power_bound: system.power_bound_report(),
        },
        radiosity: state.into_radiosity(),
    };
    Ok((solution, progress))
}

/// Checks the options of a stepped progressive solve: only for progressive refinement, at
/// least 1 shot, frames at least every 1 shot.
pub fn validate_progressive(
    solver: SolverKind,
    shots: Option<usize>,
    every: Option<usize>,
) -> Result<()> {
    if solver != SolverKind::Progressive {
        return Err(Error::InvalidOption {
            problem: format!(
                "stopping after a number of shots and frames of the solve apply to progressive \
                 refinement, not to the {} solver",
                solver.name()
            ),
            fix: "add `solver=progressive`, or leave out `shots` and `progress_images`".into(),
        });
    }
    if shots == Some(0) {
        return Err(Error::InvalidOption {
            problem: "0 shots would show only the light sources".into(),
            fix: "give `shots=1` or more (a few hundred already give a useful image)".into(),
        });
    }
    if every == Some(0) {
        return Err(Error::InvalidOption {
            problem: "a frame every 0 shots".into(),
            fix: "give `every=1` or more".into(),
        });
    }
    Ok(())
}

/// The area-averaged radiosity of one surface.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct SurfaceRadiosity {
    /// Geometric area in m² (one side).
    pub area: f64,
    /// Mean radiosity of the front side, W/m² per channel.
    pub front: [f64; 3],
    /// Mean radiosity of the back side of a two-sided surface.
    pub back: Option<[f64; 3]>,
}

/// Area-averaged radiosity of each surface, in [`Scene::surfaces`] order.
pub fn surface_radiosity(mesh: &Mesh, radiosity: &[[f64; 3]]) -> Vec<SurfaceRadiosity> {
    let mean = |ids: &mut dyn Iterator<Item = &crate::mesh::ElementId>| -> (f64, [f64; 3]) {
        let mut area = 0.0;
        let mut sum = [0.0; 3];
        for id in ids {
            let e = mesh.element(*id);
            area += e.area;
            for c in 0..3 {
                sum[c] += e.area * radiosity[id.0 as usize][c];
            }
        }
        (
            area,
            if area > 0.0 {
                sum.map(|s| s / area)
            } else {
                [0.0; 3]
            },
        )
    };
    mesh.surface_elements
        .iter()
        .map(|ids| {
            let side = |s: Side| ids.iter().filter(move |e| mesh.element(**e).side == s);
            let (area, front) = mean(&mut side(Side::Front));
            let has_back = side(Side::Back).next().is_some();
            let back = has_back.then(|| mean(&mut side(Side::Back)).1);
            SurfaceRadiosity { area, front, back }
        })
        .collect()
}
