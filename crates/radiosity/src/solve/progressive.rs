//! Progressive refinement (Cohen, Chen, Wallace & Greenberg, "A progressive refinement
//! approach to fast radiosity image generation", SIGGRAPH 1988).
//!
//! Instead of gathering into every element per sweep, shoot: the element with the most
//! unshot power ΔB_i·A_i sends it to all others, ΔB_j += ρ_j F_ji ΔB_i with
//! F_ji = F_ij A_i / A_j (reciprocity), and its unshot radiosity becomes 0. The brightest
//! sources go first, so early states are already useful images; the fixed point is the same
//! B = E + ρ F B as Jacobi's and Gauss-Seidel's.
//!
//! [`Progressive`] is the solver as a value that can be stepped: shoot N more times, then read
//! the current radiosity, the unshot radiosity and the *display radiosity*
//! B_i + ρ_i · ambient of the paper's ambient term (for images of intermediate states only:
//! the solution itself is B). [`super::solve`] runs the same stepper to convergence.

use super::{SolveOptions, System};
use crate::error::{Error, Result};
use crate::progress::Monitor;

/// Progressive refinement as a state that can be stepped and looked at between steps.
///
/// ```
/// use radiosity::formfactor::FormFactors;
/// use radiosity::solve::{Progressive, System};
///
/// // Two facing plates that see only each other half of the time.
/// let ff = FormFactors::from_rows(&[vec![0.0, 0.5], vec![0.5, 0.0]])?;
/// let system = System {
///     form_factors: &ff,
///     areas: vec![1.0, 1.0],
///     reflectance: vec![[0.0; 3], [0.5; 3]],
///     emission: vec![[1.0; 3], [0.0; 3]],
///     sender_scales: Default::default(),
/// };
/// let mut solver = Progressive::new(&system);
/// assert_eq!(solver.step(1), 1); // the emitter shoots
/// assert_eq!(solver.radiosity()[1], [0.25; 3]);
/// // Display radiosity B_i + ρ_i · ambient: what an image of this state shows.
/// let display = solver.display_radiosity();
/// assert!(display[1][0] > 0.25 && display[0][0] == 1.0);
/// # Ok::<(), radiosity::Error>(())
/// ```
pub struct Progressive<'s, 'f> {
    system: &'s System<'f>,
    radiosity: Vec<[f64; 3]>,
    unshot: Vec<[f64; 3]>,
    shots: usize,
    /// R = 1 / (1 − ρ_avg) per channel, ρ_avg the area-weighted mean reflectance.
    interreflection: [f64; 3],
    total_area: f64,
}

impl<'s, 'f> Progressive<'s, 'f> {
    /// The state before the first shot: B = ΔB = E.
    pub fn new(system: &'s System<'f>) -> Self {
        let total_area: f64 = system.areas.iter().sum();
        let mut weighted = [0.0; 3];
        for (rho, a) in system.reflectance.iter().zip(&system.areas) {
            for c in 0..3 {
                weighted[c] += rho[c] * a;
            }
        }
        let interreflection = weighted.map(|w| {
            let mean = if total_area > 0.0 {
                w / total_area
            } else {
                0.0
            };
            1.0 / (1.0 - mean)
        });
        Progressive {
            system,
            radiosity: system.emission.clone(),
            unshot: system.emission.clone(),
            shots: 0,
            interreflection,
            total_area,
        }
    }

    /// Shoots up to `shots` more times, brightest unshot power first; returns how many shots
    /// were made (fewer once no element has unshot power left).
    #[allow(clippy::needless_range_loop)] // three channels, each from the same three arrays
    pub fn step(&mut self, shots: usize) -> usize {
        let system = self.system;
        let areas = &system.areas;
        for made in 0..shots {
            let Some(i) = brightest_unshot(&self.unshot, areas) else {
                return made;
            };
            let shoot = self.unshot[i];
            self.unshot[i] = [0.0; 3];
            // The shooter's scale of the power bound (1 for sound factors: exact).
            let t = system.sender_scale(i);
            for (j, &f) in system.form_factors.row(i).iter().enumerate() {
                if f == 0.0 {
                    continue;
                }
                let f_ji = f64::from(f) * areas[i] / areas[j] * t;
                for c in 0..3 {
                    let received = system.reflectance[j][c] * f_ji * shoot[c];
                    self.radiosity[j][c] += received;
                    self.unshot[j][c] += received;
                }
            }
            self.shots += 1;
        }
        shots
    }

    /// Shots made so far.
    pub fn shots(&self) -> usize {
        self.shots
    }

    /// The current radiosity B per element (W/m²): the light shot so far. It converges to the
    /// solution of M·B = E.
    pub fn radiosity(&self) -> &[[f64; 3]] {
        &self.radiosity
    }

    /// The unshot radiosity ΔB per element (W/m²): received but not yet passed on.
    pub fn unshot(&self) -> &[[f64; 3]] {
        &self.unshot
    }

    /// Unshot power Σ_i ΔB_i A_i per channel, in W.
    pub fn unshot_power(&self) -> [f64; 3] {
        let mut power = [0.0; 3];
        for (u, a) in self.unshot.iter().zip(&self.system.areas) {
            for c in 0..3 {
                power[c] += u[c] * a;
            }
        }
        power
    }

    /// The overall interreflection factor R = 1 / (1 − ρ_avg) per channel, ρ_avg the
    /// area-weighted mean reflectance: how much a unit of power grows by bouncing around an
    /// average closed environment.
    pub fn interreflection_factor(&self) -> [f64; 3] {
        self.interreflection
    }

    /// The ambient term of Cohen et al. 1988, R · Σ_i ΔB_i A_i / Σ_i A_i per channel (W/m²):
    /// the unshot power spread evenly over the scene and reflected R times. Zero once all
    /// power is shot.
    pub fn ambient(&self) -> [f64; 3] {
        if self.total_area <= 0.0 {
            return [0.0; 3];
        }
        let power = self.unshot_power();
        std::array::from_fn(|c| self.interreflection[c] * power[c] / self.total_area)
    }

    /// B_i + ρ_i · ambient per element (W/m²): for display of an intermediate state only. The
    /// light not yet shot appears as a uniform ambient, so early images are neither too dark
    /// nor change much in overall brightness as the solution proceeds.
    pub fn display_radiosity(&self) -> Vec<[f64; 3]> {
        let ambient = self.ambient();
        self.radiosity
            .iter()
            .zip(&self.system.reflectance)
            .map(|(b, rho)| std::array::from_fn(|c| b[c] + rho[c] * ambient[c]))
            .collect()
    }

    /// The relative residual ‖E − M·B‖₂ / ‖E‖₂ of the current radiosity (costs as much as n
    /// shots).
    pub fn residual(&self) -> f64 {
        self.system.relative_residual(&self.radiosity)
    }

    /// The current radiosity, giving up the state.
    pub fn into_radiosity(self) -> Vec<[f64; 3]> {
        self.radiosity
    }
}

/// Returns (B, shots, residual history). The residual is checked every n shots (one check
/// costs as much as n shots), and the history holds one entry per check.
pub(super) fn progressive(
    system: &System<'_>,
    options: &SolveOptions,
    monitor: Monitor<'_>,
) -> Result<(Vec<[f64; 3]>, usize, Vec<f64>)> {
    let (state, history) = run(system, options, None, None, monitor)?;
    let shots = state.shots();
    Ok((state.into_radiosity(), shots, history))
}

/// Called with the state after every `every` shots (a frame of the solve in progress); an
/// error from it stops the solve.
pub type FrameHook<'h> = (usize, &'h mut dyn FnMut(&Progressive<'_, '_>) -> Result<()>);

/// Runs progressive refinement to the tolerance, or to `stop_after` shots if that comes
/// first (not an error: an intermediate state), calling the frame hook on the way. Returns
/// the state and the residual history: the residual before the first shot, after every n
/// shots (n = elements) and at the stop.
pub(super) fn run<'s, 'f>(
    system: &'s System<'f>,
    options: &SolveOptions,
    stop_after: Option<usize>,
    mut frames: Option<FrameHook<'_>>,
    monitor: Monitor<'_>,
) -> Result<(Progressive<'s, 'f>, Vec<f64>)> {
    let mut state = Progressive::new(system);
    let mut history = vec![state.residual()];
    let check_every = system.len().max(1);
    let max_shots = options.max_iterations.saturating_mul(check_every);
    let converged = |r: f64| r.is_finite() && r <= options.tolerance;
    let rounds = match stop_after {
        Some(limit) => limit.div_ceil(check_every).min(options.max_iterations),
        None => options.max_iterations,
    };
    monitor.progress.start("solve (progressive)", rounds as u64);
    let not_converged = |state: &Progressive<'_, '_>, residual: f64| Error::NotConverged {
        solver: "progressive",
        iterations: state.shots(),
        residual,
        tolerance: options.tolerance,
    };
    while !converged(history.last().copied().unwrap_or(f64::NAN)) {
        let residual = history.last().copied().unwrap_or(f64::NAN);
        if !residual.is_finite() || state.shots() >= max_shots {
            monitor.progress.finish();
            return Err(not_converged(&state, residual));
        }
        let round_end = match stop_after {
            Some(limit) if state.shots() >= limit => break,
            Some(limit) => limit.min(state.shots() + check_every),
            None => state.shots() + check_every,
        };
        monitor.check("solve")?;
        let round_start = state.shots();
        while state.shots() < round_end {
            let target = match &frames {
                Some((every, _)) => round_end.min((state.shots() / every + 1) * every),
                None => round_end,
            };
            if state.step(target - state.shots()) == 0 {
                break;
            }
            if let Some((every, hook)) = frames.as_mut()
                && state.shots().is_multiple_of(*every)
            {
                hook(&state)?;
            }
        }
        if state.shots() == round_start {
            // Nothing left to shoot, yet not converged: rounding, or a tolerance below it.
            monitor.progress.finish();
            return Err(not_converged(&state, residual));
        }
        history.push(state.residual());
        monitor.progress.advance(1);
    }
    monitor.progress.finish();
    Ok((state, history))
}

/// The element with the largest unshot power Σ_c ΔB_i,c · A_i, if any is left.
fn brightest_unshot(unshot: &[[f64; 3]], areas: &[f64]) -> Option<usize> {
    let mut best = None;
    let mut best_power = 0.0;
    for (i, (u, a)) in unshot.iter().zip(areas).enumerate() {
        let power = (u[0] + u[1] + u[2]) * a;
        if power > best_power {
            best_power = power;
            best = Some(i);
        }
    }
    best
}
