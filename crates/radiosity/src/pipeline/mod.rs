//! The whole pipeline in one call: mesh, ray caster, form factors, solve.
//!
//! Each stage is also callable alone (see the crate documentation); this module only strings
//! them together and times them, as the command-line program and the bindings need.

pub mod irradiance;
pub mod quality;

use crate::accel::{Occluders, RayCaster};
use crate::error::Result;
use crate::formfactor::{FormFactorOptions, FormFactors, compute_form_factors};
use crate::mesh::{Mesh, MeshOptions};
use crate::progress::Monitor;
use crate::render::Image;
use crate::render::{RenderOptions, Shaded, render};
use crate::scene::{Camera, Scene};
use crate::shade::vertex_radiosity;
use crate::solve::adaptive::{RefineOptions, gradient_marks, refine_at_shadows};
use crate::solve::groups::{GroupSolutions, group_emissions, solve_each_emission};
use crate::solve::hierarchical::{
    FinalLinks, HierarchicalOptions, HierarchyReport, solve_hierarchical_lit,
};
use crate::solve::{
    Progressive, ProgressiveState, Solution, SolveOptions, SolveReport, SolverKind, System, solve,
    solve_progressive_steps,
};
use crate::sources::{ElementDirect, element_direct};
use std::time::Instant;

/// Settings of every stage up to the solution.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PipelineOptions {
    /// Settings of meshing.
    pub mesh: MeshOptions,
    /// Settings of the form-factor stage.
    pub form_factors: FormFactorOptions,
    /// Settings of the solve, the choice of solver included.
    pub solve: SolveOptions,
    /// Settings of the hierarchical solver, used when the solver is (or resolves to)
    /// [`SolverKind::Hierarchical`].
    pub hierarchical: HierarchicalOptions,
    /// Adaptive subdivision (none by default).
    pub refine: RefineOptions,
}

/// Wall times of the stages, in seconds.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct StageTimes {
    /// Meshing, adaptive refinement included.
    pub mesh: f64,
    /// Building the ray caster and the occluders (again each time the mesh is refined).
    pub bvh: f64,
    /// Form factors: the dense matrix, or a hierarchical solve's linking.
    pub form_factors: f64,
    /// The solve, over all its rounds.
    pub solve: f64,
    /// The direct light of lights that are not surfaces on every element, over all the
    /// rounds (0 without such lights).
    pub direct_light: f64,
}

/// How light is carried between the elements of a [`Prepared`] scene: the solver it is
/// prepared for, with what that solver needs held before it runs. A dense solver cannot be
/// without its matrix, and a scene prepared for the hierarchical solver holds none.
pub enum Transport {
    /// A dense solver and its form-factor matrix, computed once from the geometry.
    Dense {
        /// The dense solver the options resolved to ([`SolverKind::is_dense`]).
        solver: SolverKind,
        /// The dense form-factor matrix of the mesh.
        form_factors: FormFactors,
    },
    /// The hierarchical solver: its links depend on the radiosities, so each solve makes
    /// them and nothing is held in advance.
    Hierarchical,
}

impl Transport {
    /// The solver this transport is for (never [`SolverKind::Auto`]).
    pub fn solver(&self) -> SolverKind {
        match self {
            Transport::Dense { solver, .. } => *solver,
            Transport::Hierarchical => SolverKind::Hierarchical,
        }
    }

    /// The dense matrix (`None` for the hierarchical solver).
    pub fn form_factors(&self) -> Option<&FormFactors> {
        match self {
            Transport::Dense { form_factors, .. } => Some(form_factors),
            Transport::Hierarchical => None,
        }
    }
}

/// A meshed scene with its ray caster and form factors: everything that depends on
/// geometry only, so new reflectances or emissions re-run just the solve.
///
/// Its parts are read through methods: only the pipeline changes them (a solve may refine
/// the mesh, and then the ray caster, occluders and matrix change with it).
pub struct Prepared {
    mesh: Mesh,
    /// Closest hits on the mesh, for rendering.
    rays: RayCaster,
    /// Input polygons as occluders, for form factors.
    occluders: Occluders,
    /// The solver the options resolve to for this mesh ([`SolverKind::Auto`] decided), with
    /// its dense matrix if it is a dense one.
    transport: Transport,
    form_factor_options: FormFactorOptions,
    hierarchical: HierarchicalOptions,
    /// The gradient rounds of adaptive subdivision still to run after the solve, and the
    /// smallest element area they may make (m²).
    refine: RefineOptions,
    smallest_area: f64,
    times: StageTimes,
}

/// What a dense computation reads of a [`Prepared`] scene, borrowed together:
/// [`Prepared::dense`].
pub struct DenseParts<'a> {
    /// The meshed scene.
    pub mesh: &'a Mesh,
    /// Closest hits on the mesh, for rendering.
    pub rays: &'a RayCaster,
    /// Input polygons as occluders, for form factors.
    pub occluders: &'a Occluders,
    /// The dense form-factor matrix.
    pub form_factors: &'a FormFactors,
    /// Wall times of the stages so far, in seconds.
    pub times: &'a StageTimes,
}

/// A solved scene, read through methods.
pub struct Solved {
    prepared: Prepared,
    solution: Solution,
    /// Nodes, links and rays of a hierarchical solve.
    hierarchy: Option<HierarchyReport>,
    /// The end state of a stepped progressive solve ([`solve_prepared_progressive`]): its
    /// ambient term and display radiosity, which images and exports show in place of
    /// `solution.radiosity` if it stopped before the tolerance.
    progressive: Option<ProgressiveState>,
    /// Radiosity at each mesh vertex (docs/method.md's rules), W/m², of what is shown
    /// ([`Solved::shown_radiosity`]).
    vertex_radiosity: Vec<[f64; 3]>,
    /// With two light groups or more, each group's own solution over the same mesh.
    groups: Option<GroupSolutions>,
}

impl Solved {
    /// The prepared scene the solution belongs to (its mesh is the solution's, after any
    /// refinement the solve made).
    pub fn prepared(&self) -> &Prepared {
        &self.prepared
    }

    /// Radiosity per element and the solver's report.
    pub fn solution(&self) -> &Solution {
        &self.solution
    }

    /// Nodes, links and rays of a hierarchical solve (`None` for a dense one).
    pub fn hierarchy(&self) -> Option<&HierarchyReport> {
        self.hierarchy.as_ref()
    }

    /// The end state of a stepped progressive solve ([`solve_prepared_progressive`]).
    pub fn progressive(&self) -> Option<&ProgressiveState> {
        self.progressive.as_ref()
    }

    /// Radiosity at each mesh vertex (docs/method.md's rules), W/m², of what is shown
    /// ([`Solved::shown_radiosity`]).
    pub fn vertex_radiosity(&self) -> &[[f64; 3]] {
        &self.vertex_radiosity
    }

    /// Each light group's own solution over this mesh, when the scene has two groups or
    /// more (`None` with one group, which is the solution itself, and for an intermediate
    /// progressive state). [`GroupSolutions::mix`] relights the scene without a new solve.
    pub fn groups(&self) -> Option<&GroupSolutions> {
        self.groups.as_ref()
    }

    /// Radiosity at each mesh vertex of light group `g`'s own solution (docs/method.md's
    /// rules before the clip at 0: [`crate::shade::vertex_radiosity_linear`]), W/m²: what a
    /// viewer mixes per vertex, then clips, to show exactly the vertex radiosity of the mixed
    /// solution. `None` without [`Solved::groups`] or for a group that does not exist.
    pub fn group_vertex_radiosity(&self, g: usize) -> Option<Vec<[f64; 3]>> {
        let groups = self.groups.as_ref()?;
        let radiosity = groups.radiosity.get(g)?;
        Some(crate::shade::vertex_radiosity_linear(
            &self.prepared.mesh,
            radiosity,
        ))
    }

    /// The prepared scene back, to solve again with new materials.
    pub fn into_prepared(self) -> Prepared {
        self.prepared
    }
}

/// Meshes the scene, builds the BVH and, for a dense solver, computes the form factors.
pub fn prepare(scene: &Scene, options: &PipelineOptions, monitor: Monitor<'_>) -> Result<Prepared> {
    // Refuse what cannot fit before spending time on it.
    check_before_prepare(options, options.mesh.estimated_elements(scene)?)?;
    let t = Instant::now();
    let mesh = Mesh::build(scene, &options.mesh)?;
    prepare_built(scene, mesh, t, options, monitor)
}

/// [`prepare`] for a mesh already built from `scene` with `options.mesh` (as the Python
/// `Mesh` holds one), so that it is not meshed twice.
pub fn prepare_meshed(
    scene: &Scene,
    mesh: Mesh,
    options: &PipelineOptions,
    monitor: Monitor<'_>,
) -> Result<Prepared> {
    check_before_prepare(options, mesh.len())?;
    prepare_built(scene, mesh, Instant::now(), options, monitor)
}

/// Refuses, before any work, options that are invalid or a mesh of `elements` that the
/// solver they resolve to could not hold.
fn check_before_prepare(options: &PipelineOptions, elements: usize) -> Result<()> {
    if options.solve.solver.resolve(elements).is_dense() {
        crate::formfactor::check_dense_fits(elements, crate::memory::available_bytes())?;
    } else {
        crate::solve::hierarchical::check_fits(elements, crate::memory::available_bytes())?;
    }
    options.form_factors.validate()?;
    options.hierarchical.validate()?;
    options.refine.validate()
}

/// The rest of [`prepare`] once the mesh is built (`t`: when its meshing started).
fn prepare_built(
    scene: &Scene,
    mut mesh: Mesh,
    t: Instant,
    options: &PipelineOptions,
    monitor: Monitor<'_>,
) -> Result<Prepared> {
    let mut times = StageTimes::default();
    let smallest_area = options
        .refine
        .smallest_area(options.mesh.element_area(scene)?);
    if options.refine.is_active() && options.refine.shadow_rounds > 0 {
        let occluders = Occluders::new(scene, &mesh);
        mesh = refine_at_shadows(
            scene,
            mesh,
            &occluders,
            &options.refine,
            smallest_area,
            options.form_factors.seed,
        );
    }
    times.mesh = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let rays = RayCaster::new(&mesh);
    let occluders = Occluders::new(scene, &mesh);
    times.bvh = t.elapsed().as_secs_f64();
    let mut prepared = Prepared {
        mesh,
        rays,
        occluders,
        transport: Transport::Hierarchical,
        form_factor_options: options.form_factors,
        hierarchical: options.hierarchical,
        refine: options.refine,
        smallest_area,
        times,
    };
    // The solver resolves against the mesh as refined at shadows.
    prepared.set_solver(scene, options.solve.solver, monitor)?;
    Ok(prepared)
}

impl Prepared {
    /// The mesh (after any refinement a solve made).
    pub fn mesh(&self) -> &Mesh {
        &self.mesh
    }

    /// Closest hits on the mesh, for rendering.
    pub fn rays(&self) -> &RayCaster {
        &self.rays
    }

    /// The input polygons as occluders, for form factors and shadow rays.
    pub fn occluders(&self) -> &Occluders {
        &self.occluders
    }

    /// The solver the options resolved to for this mesh (never [`SolverKind::Auto`]).
    pub fn solver(&self) -> SolverKind {
        self.transport.solver()
    }

    /// The dense matrix, if the scene is prepared for a dense solver (`None` for the
    /// hierarchical one).
    pub fn form_factors(&self) -> Option<&FormFactors> {
        self.transport.form_factors()
    }

    /// The solver the scene is prepared for, with its dense matrix if it is a dense one.
    pub fn transport(&self) -> &Transport {
        &self.transport
    }

    /// The dense matrix with the geometry it belongs to, if the scene is prepared for a dense
    /// solver; `None` for the hierarchical one, which [`Prepared::set_solver`] converts.
    pub fn dense(&self) -> Option<DenseParts<'_>> {
        let form_factors = self.transport.form_factors()?;
        Some(DenseParts {
            mesh: &self.mesh,
            rays: &self.rays,
            occluders: &self.occluders,
            form_factors,
            times: &self.times,
        })
    }

    /// The dense matrix with its geometry, computed first (for Gauss-Seidel) if the scene is
    /// prepared for the hierarchical solver: what a caller that needs the matrix itself
    /// (surface view factors, the bench) asks for, with no case to rule out.
    pub fn dense_parts(&mut self, scene: &Scene, monitor: Monitor<'_>) -> Result<DenseParts<'_>> {
        if !matches!(self.transport, Transport::Dense { .. }) {
            self.set_solver(scene, SolverKind::GaussSeidel, monitor)?;
        }
        let Transport::Dense { form_factors, .. } = &self.transport else {
            unreachable!("set_solver(gauss-seidel) left a dense transport")
        };
        Ok(DenseParts {
            mesh: &self.mesh,
            rays: &self.rays,
            occluders: &self.occluders,
            form_factors,
            times: &self.times,
        })
    }

    /// Prepares the scene for `solver` ([`SolverKind::Auto`] resolved against the mesh): the
    /// explicit conversion between the transports. A dense solver on a scene prepared for the
    /// hierarchical one computes its matrix (refused, like [`prepare`], when it does not fit
    /// in memory); another dense solver keeps the matrix; the hierarchical solver drops it,
    /// since it makes its own links.
    pub fn set_solver(
        &mut self,
        scene: &Scene,
        solver: SolverKind,
        monitor: Monitor<'_>,
    ) -> Result<()> {
        let solver = solver.resolve(self.mesh.len());
        if !solver.is_dense() {
            self.transport = Transport::Hierarchical;
            return Ok(());
        }
        if let Transport::Dense { solver: held, .. } = &mut self.transport {
            *held = solver;
            return Ok(());
        }
        let form_factors = self.compute_dense(scene, monitor)?;
        self.transport = Transport::Dense {
            solver,
            form_factors,
        };
        Ok(())
    }

    /// The dense matrix of the current mesh (refused when it does not fit in memory), its
    /// time added to the form-factor stage's.
    fn compute_dense(&mut self, scene: &Scene, monitor: Monitor<'_>) -> Result<FormFactors> {
        crate::formfactor::check_dense_fits(self.mesh.len(), crate::memory::available_bytes())?;
        let ff = compute_form_factors(
            scene,
            &self.mesh,
            &self.occluders,
            &self.form_factor_options,
            monitor,
        )?;
        self.times.form_factors += ff.report.seconds;
        Ok(ff)
    }

    /// Wall times of the stages so far.
    pub fn times(&self) -> &StageTimes {
        &self.times
    }
}

/// Solves a prepared scene with the scene's current materials. `options.solver` is resolved
/// against the mesh; a dense solver on a scene prepared for the hierarchical one computes its
/// matrix first. With gradient rounds of adaptive subdivision in `prepared.refine`, a dense
/// solve then splits the elements where the solution changes fast, recomputes the matrix and
/// solves again, once per round; the returned `Solved` holds the refined mesh.
pub fn solve_prepared(
    scene: &Scene,
    mut prepared: Prepared,
    options: &SolveOptions,
    monitor: Monitor<'_>,
) -> Result<Solved> {
    scene.require_emitter()?;
    prepared.set_solver(scene, options.solver, monitor)?;
    prepared.times.solve = 0.0;
    prepared.times.direct_light = 0.0;
    let (solution, hierarchy, links, direct) = if prepared.solver().is_dense() {
        let (mut solution, mut direct) = solve_dense(scene, &mut prepared, options, monitor)?;
        // Gradient rounds: split where the solution changes fast, then solve the finer mesh.
        let refine = prepared.refine;
        let rounds = if refine.is_active() {
            refine.gradient_rounds
        } else {
            0
        };
        for _ in 0..rounds {
            let marks = gradient_marks(
                &prepared.mesh,
                &solution.radiosity,
                refine.gradient_threshold,
                prepared.smallest_area,
            );
            if !marks.contains(&true) {
                break;
            }
            let t = Instant::now();
            let refined = prepared.mesh.refine(scene, &marks);
            prepared.times.mesh += t.elapsed().as_secs_f64();
            if refined.len() > refine.max_elements {
                break;
            }
            prepared.mesh = refined;
            let t = Instant::now();
            prepared.rays = RayCaster::new(&prepared.mesh);
            prepared.occluders = Occluders::new(scene, &prepared.mesh);
            prepared.times.bvh += t.elapsed().as_secs_f64();
            // The old matrix belongs to the old mesh: freed before the refined mesh's is
            // computed, so that the two are never held together.
            let solver = prepared.solver();
            prepared.transport = Transport::Hierarchical;
            prepared.set_solver(scene, solver, monitor)?;
            (solution, direct) = solve_dense(scene, &mut prepared, options, monitor)?;
        }
        // Done: solving this mesh again (new materials) reuses it and its matrix.
        prepared.refine.gradient_rounds = 0;
        (solution, None, None, direct)
    } else {
        let (solution, hierarchy, links, direct) =
            solve_hierarchical_subdividing(scene, &mut prepared, options, monitor)?;
        (solution, Some(hierarchy), Some(links), direct)
    };
    let groups = solve_light_groups(
        scene,
        &mut prepared,
        links.as_ref(),
        &direct,
        options,
        monitor,
    )?;
    drop(links);
    let vertex_radiosity = vertex_radiosity(&prepared.mesh, &solution.radiosity);
    Ok(Solved {
        prepared,
        solution,
        hierarchy,
        progressive: None,
        vertex_radiosity,
        groups,
    })
}

/// With two light groups or more, each group's own solution on the final mesh: over the
/// dense matrix, or over the hierarchy's final `links`, with the solver and tolerance of
/// `options` (one iteration per group; the form factors are shared). `None` with fewer groups.
fn solve_light_groups(
    scene: &Scene,
    prepared: &mut Prepared,
    links: Option<&FinalLinks>,
    direct: &ElementDirect,
    options: &SolveOptions,
    monitor: Monitor<'_>,
) -> Result<Option<GroupSolutions>> {
    let light_groups = scene.light_groups();
    if light_groups.len() < 2 {
        return Ok(None);
    }
    let t = Instant::now();
    let emissions = group_emissions(scene, &prepared.mesh, &light_groups, direct);
    let (radiosity, iterations) = match (&prepared.transport, links) {
        (
            Transport::Dense {
                solver,
                form_factors,
            },
            _,
        ) => {
            let mut system = System::new(scene, &prepared.mesh, form_factors);
            // The system's own source term is put back after the groups' (which hold their
            // lights' direct light themselves).
            let options = SolveOptions {
                solver: *solver,
                ..*options
            };
            solve_each_emission(&mut system, emissions, &options, monitor)?
                .into_iter()
                .map(|s| (s.radiosity, s.report.iterations))
                .unzip()
        }
        (Transport::Hierarchical, Some(links)) => {
            let mut radiosity = Vec::with_capacity(emissions.len());
            let mut iterations = Vec::with_capacity(emissions.len());
            for emission in &emissions {
                let (b, sweeps) = links.solve_emission(emission, options, monitor)?;
                radiosity.push(b);
                iterations.push(sweeps);
            }
            (radiosity, iterations)
        }
        (Transport::Hierarchical, None) => {
            unreachable!("a hierarchical solve hands its final links to the light groups")
        }
    };
    let seconds = t.elapsed().as_secs_f64();
    prepared.times.solve += seconds;
    Ok(Some(GroupSolutions {
        names: light_groups.names,
        radiosity,
        iterations,
        seconds,
    }))
}

/// The hierarchical solve with its subdivision below the mesh: solve, split the elements the
/// links condemn ([`crate::solve::hierarchical::HierarchicalSolution::subdivision_excess`]), solve the
/// finer mesh, once per round of `prepared.hierarchical.subdivision_rounds`; `prepared` ends
/// with the final mesh, ray caster and occluders, and its rounds set to 0 so that solving it
/// again (new materials) keeps that mesh.
fn solve_hierarchical_subdividing(
    scene: &Scene,
    prepared: &mut Prepared,
    options: &SolveOptions,
    monitor: Monitor<'_>,
) -> Result<(Solution, HierarchyReport, FinalLinks, ElementDirect)> {
    let first_leaves = prepared.mesh.len();
    let most = (first_leaves as f64 * prepared.hierarchical.max_subdivision_growth) as usize;
    prepared.times.form_factors = 0.0;
    let (mut rounds, mut seconds) = (0, 0.0);
    loop {
        let t = Instant::now();
        let direct = element_direct(
            scene,
            &prepared.mesh,
            &prepared.occluders,
            prepared.form_factor_options.seed,
            monitor,
        )?;
        prepared.times.direct_light += t.elapsed().as_secs_f64();
        let h = solve_hierarchical_lit(
            scene,
            &prepared.mesh,
            &prepared.occluders,
            &direct.total,
            &prepared.hierarchical,
            options,
            prepared.form_factor_options.seed,
            monitor,
        )?;
        prepared.times.form_factors += h.hierarchy.link_seconds;
        prepared.times.solve += h.report.seconds;
        seconds += h.report.seconds;
        let refined = if rounds < prepared.hierarchical.subdivision_rounds {
            let t = Instant::now();
            let refined = subdivide(
                scene,
                &prepared.mesh,
                &h.subdivision_excess,
                prepared.smallest_area,
                most,
            );
            prepared.times.mesh += t.elapsed().as_secs_f64();
            refined.filter(|m| {
                crate::solve::hierarchical::check_fits(m.len(), crate::memory::available_bytes())
                    .is_ok()
            })
        } else {
            None
        };
        let Some(mesh) = refined else {
            prepared.hierarchical.subdivision_rounds = 0;
            let mut hierarchy = h.hierarchy;
            hierarchy.first_leaves = first_leaves;
            hierarchy.subdivision_rounds = rounds as usize;
            // The report is the last round's, with the time of all of them.
            let solution = Solution {
                radiosity: h.radiosity,
                report: SolveReport {
                    seconds,
                    ..h.report
                },
            };
            return Ok((solution, hierarchy, h.links, direct));
        };
        rounds += 1;
        prepared.mesh = mesh;
        let t = Instant::now();
        prepared.rays = RayCaster::new(&prepared.mesh);
        prepared.occluders = Occluders::new(scene, &prepared.mesh);
        prepared.times.bvh += t.elapsed().as_secs_f64();
    }
}

/// Splits the elements whose excess is above 1 and that are more than twice the smallest
/// area, the most condemned first, so that the mesh stays within `most` elements; `None`
/// when nothing is split.
fn subdivide(
    scene: &Scene,
    mesh: &Mesh,
    excess: &[f64],
    smallest_area: f64,
    most: usize,
) -> Option<Mesh> {
    let mut condemned: Vec<usize> = (0..mesh.len())
        .filter(|&i| excess[i] > 1.0 && crate::solve::adaptive::splittable(mesh, i, smallest_area))
        .collect();
    // Largest excess first; ties by index, so that the choice does not depend on the sort.
    condemned.sort_by(|&a, &b| excess[b].total_cmp(&excess[a]).then(a.cmp(&b)));
    // A split element becomes four (three more), and the closure that keeps the mesh
    // conforming adds some: take as many as fit, and fewer while the result is too large.
    let mut take = condemned.len().min(most.saturating_sub(mesh.len()) / 3);
    while take > 0 {
        let mut marks = vec![false; mesh.len()];
        for &i in &condemned[..take] {
            marks[i] = true;
        }
        let refined = mesh.refine(scene, &marks);
        if refined.len() <= most {
            return Some(refined);
        }
        take /= 2;
    }
    None
}

/// Called with the prepared scene and the state of the solve after every so many shots:
/// render [`Progressive::display_radiosity`] with [`Prepared::render_radiosity`] to see the
/// solve progress.
pub type PreparedFrameHook<'h> = (
    usize,
    &'h mut dyn FnMut(&Prepared, &Progressive<'_, '_>) -> Result<()>,
);

/// Progressive refinement stopped after at most `shots` shots (if given; sooner if it reaches
/// the tolerance), calling `frames`'s hook every so many shots. Stopped before the tolerance,
/// the result is an intermediate state, shown with the ambient term of Cohen et al. 1988
/// (display radiosity B_i + ρ_i · ambient, [`crate::solve::Progressive`]):
/// `solution.radiosity` is the radiosity shot so far, while images, exports and
/// `vertex_radiosity` use the display radiosity ([`Solved::shown_radiosity`]).
/// `options.solver` must be [`SolverKind::Progressive`], `shots` and the frame interval at
/// least 1.
pub fn solve_prepared_progressive(
    scene: &Scene,
    mut prepared: Prepared,
    options: &SolveOptions,
    shots: Option<usize>,
    frames: Option<PreparedFrameHook<'_>>,
    monitor: Monitor<'_>,
) -> Result<Solved> {
    scene.require_emitter()?;
    crate::solve::validate_progressive(options.solver, shots, frames.as_ref().map(|f| f.0))?;
    prepared.set_solver(scene, SolverKind::Progressive, monitor)?;
    let t = Instant::now();
    let direct = element_direct(
        scene,
        &prepared.mesh,
        &prepared.occluders,
        prepared.form_factor_options.seed,
        monitor,
    )?;
    prepared.times.direct_light += t.elapsed().as_secs_f64();
    let Some(form_factors) = prepared.form_factors() else {
        unreachable!("set_solver prepared a dense solver, which holds its matrix")
    };
    // The system and the frames' hook borrow `prepared` together, both only to read it.
    let system = System::new(scene, &prepared.mesh, form_factors).with_direct(&direct.total);
    let (solution, state) = match frames {
        Some((every, hook)) => {
            let prepared = &prepared;
            let mut on_frame = |state: &Progressive<'_, '_>| hook(prepared, state);
            solve_progressive_steps(
                &system,
                options,
                shots,
                Some((every, &mut on_frame)),
                monitor,
            )?
        }
        None => solve_progressive_steps(&system, options, shots, None, monitor)?,
    };
    drop(system);
    prepared.times.solve = solution.report.seconds;
    let mut solved = Solved {
        prepared,
        solution,
        hierarchy: None,
        progressive: Some(state),
        vertex_radiosity: Vec::new(),
        // Groups are solutions; a stepped solve shows one state of the whole scene.
        groups: None,
    };
    solved.vertex_radiosity = vertex_radiosity(&solved.prepared.mesh, solved.shown_radiosity());
    Ok(solved)
}

/// Solves `prepared`, prepared for a dense solver, with that solver; with the elements'
/// direct irradiance from lights that are not surfaces, which it computed.
fn solve_dense(
    scene: &Scene,
    prepared: &mut Prepared,
    options: &SolveOptions,
    monitor: Monitor<'_>,
) -> Result<(Solution, ElementDirect)> {
    let t = Instant::now();
    let direct = element_direct(
        scene,
        &prepared.mesh,
        &prepared.occluders,
        prepared.form_factor_options.seed,
        monitor,
    )?;
    prepared.times.direct_light += t.elapsed().as_secs_f64();
    let Transport::Dense {
        solver,
        form_factors,
    } = &prepared.transport
    else {
        unreachable!("solve_dense is called on a scene prepared for a dense solver")
    };
    let system = System::new(scene, &prepared.mesh, form_factors).with_direct(&direct.total);
    let options = SolveOptions {
        solver: *solver,
        ..*options
    };
    let solution = solve(&system, &options, monitor);
    drop(system);
    let solution = solution?;
    prepared.times.solve += solution.report.seconds;
    Ok((solution, direct))
}

/// Mesh, form factors and solve in one call.
pub fn solve_scene(
    scene: &Scene,
    options: &PipelineOptions,
    monitor: Monitor<'_>,
) -> Result<Solved> {
    scene.require_emitter()?;
    options
        .solve
        .validate(options.mesh.estimated_elements(scene)?)?;
    let prepared = prepare(scene, options, monitor)?;
    solve_prepared(scene, prepared, &options.solve, monitor)
}

/// [`solve_scene`] on a mesh already built from `scene` with `options.mesh`.
pub fn solve_meshed(
    scene: &Scene,
    mesh: Mesh,
    options: &PipelineOptions,
    monitor: Monitor<'_>,
) -> Result<Solved> {
    scene.require_emitter()?;
    options.solve.validate(mesh.len())?;
    let prepared = prepare_meshed(scene, mesh, options, monitor)?;
    solve_prepared(scene, prepared, &options.solve, monitor)
}

impl Solved {
    /// The radiosity per element that images and exports show: the solution's, or for an
    /// intermediate progressive state its display radiosity with the ambient term.
    pub fn shown_radiosity(&self) -> &[[f64; 3]] {
        match &self.progressive {
            Some(state) if !state.converged => &state.display_radiosity,
            _ => &self.solution.radiosity,
        }
    }

    /// True for an intermediate state of progressive refinement, stopped before the
    /// tolerance: its images show the display radiosity with the ambient term.
    pub fn is_intermediate(&self) -> bool {
        self.progressive.as_ref().is_some_and(|s| !s.converged)
    }

    /// What the renderer reads of the solution.
    pub(crate) fn shaded(&self) -> Shaded<'_> {
        shaded(
            &self.prepared,
            self.shown_radiosity(),
            &self.vertex_radiosity,
        )
    }

    /// Renders the solution from `camera`.
    pub fn render(
        &self,
        camera: &Camera,
        options: &RenderOptions,
        monitor: Monitor<'_>,
    ) -> Result<Image> {
        render(&self.shaded(), camera, options, monitor)
    }

    /// Renders the solution from `camera`, with the final gather of `options` if it asks for
    /// one (the gather reads the scene's emitters and materials, hence `scene`: the one this
    /// solution was solved for).
    pub fn render_scene(
        &self,
        scene: &Scene,
        camera: &Camera,
        options: &RenderOptions,
        monitor: Monitor<'_>,
    ) -> Result<Image> {
        render_shaded(
            &self.prepared,
            &self.shaded(),
            scene,
            camera,
            options,
            monitor,
        )
    }
}

impl Solved {
    /// The irradiance (W/m² per channel) on the surfaces `camera` sees, for an illuminance
    /// image (lux = 683·Y): [`crate::render::render_irradiance`] with this solution's final
    /// gather (the default gather where `options` has none). Background pixels are NaN.
    pub fn render_irradiance(
        &self,
        scene: &Scene,
        camera: &Camera,
        options: &RenderOptions,
        monitor: Monitor<'_>,
    ) -> Result<Image> {
        options.validate()?;
        let prepared = &self.prepared;
        let shaded = self.shaded();
        let mut gather = crate::render::GatherScene::new(
            scene,
            &prepared.mesh,
            shaded.element_radiosity,
            &prepared.occluders,
            options.seed,
        );
        if reads_contact_field(options) {
            gather.resolve_contacts(
                &shaded,
                &prepared.occluders,
                contact_node_budget(options),
                monitor,
            )?;
        }
        crate::render::render_irradiance(
            &shaded,
            &gather,
            &prepared.occluders,
            camera,
            options,
            monitor,
        )
    }
}

/// What the renderer reads of a prepared scene with radiosity per element and per vertex.
fn shaded<'a>(
    prepared: &'a Prepared,
    element_radiosity: &'a [[f64; 3]],
    vertex_radiosity: &'a [[f64; 3]],
) -> Shaded<'a> {
    Shaded {
        mesh: &prepared.mesh,
        element_radiosity,
        vertex_radiosity,
        rays: &prepared.rays,
    }
}

/// Renders with the final gather of `options` if it asks for one.
fn render_shaded(
    prepared: &Prepared,
    shaded: &Shaded<'_>,
    scene: &Scene,
    camera: &Camera,
    options: &RenderOptions,
    monitor: Monitor<'_>,
) -> Result<Image> {
    if options.final_gather.is_none() {
        return render(shaded, camera, options, monitor);
    }
    options.validate()?;
    let mut gather = crate::render::GatherScene::new(
        scene,
        &prepared.mesh,
        shaded.element_radiosity,
        &prepared.occluders,
        options.seed,
    );
    if reads_contact_field(options) {
        gather.resolve_contacts(
            shaded,
            &prepared.occluders,
            contact_node_budget(options),
            monitor,
        )?;
    }
    crate::render::render_gathered(
        shaded,
        &gather,
        &prepared.occluders,
        camera,
        options,
        monitor,
    )
}

/// Whether the gather of `options` reads the contact field: its rays' hits do, and with
/// smooth shading the pixels' own interpolated indirect light.
fn reads_contact_field(options: &RenderOptions) -> bool {
    options
        .final_gather
        .is_some_and(|g| g.hemisphere_rays() > 0)
        || options.shading == crate::shade::Shading::Smooth
}

/// The most nodes the contact field of a render may have: one per 16 image samples, so
/// that its rays (36 per node) stay a fraction of the image's own, and at most
/// `MAX_CONTACT_NODES`. (The Cornell box at the default preset needs 3 218 nodes of the
/// 65 536 that its 256² × 16 samples allow.)
fn contact_node_budget(options: &RenderOptions) -> usize {
    let per_samples = options
        .width
        .saturating_mul(options.height)
        .saturating_mul(options.samples_per_pixel)
        / 16;
    per_samples.min(MAX_CONTACT_NODES)
}

/// Nodes hold their equations (up to 144 terms of 16 bytes) while the field is solved: a
/// quarter of a million nodes stays within a few hundred megabytes.
const MAX_CONTACT_NODES: usize = 1 << 18;

impl Prepared {
    /// Renders any radiosity per element over this mesh (an intermediate state of a solve,
    /// [`crate::solve::Progressive::display_radiosity`]), as [`Solved::render_scene`] renders
    /// a solution: vertex radiosity by docs/method.md's rules, then the final gather of `options`
    /// if it asks for one.
    pub fn render_radiosity(
        &self,
        scene: &Scene,
        radiosity: &[[f64; 3]],
        camera: &Camera,
        options: &RenderOptions,
        monitor: Monitor<'_>,
    ) -> Result<Image> {
        let vertex = vertex_radiosity(&self.mesh, radiosity);
        render_shaded(
            self,
            &shaded(self, radiosity, &vertex),
            scene,
            camera,
            options,
            monitor,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::builtin::cornell_box;

    fn options(solver: SolverKind) -> PipelineOptions {
        PipelineOptions {
            mesh: MeshOptions {
                target_elements: 150,
                ..Default::default()
            },
            solve: SolveOptions {
                solver,
                ..Default::default()
            },
            ..Default::default()
        }
    }

    /// A mesh built once and handed in solves to the very same radiosities as meshing inside
    /// the pipeline, for a dense and the hierarchical solver (both are deterministic).
    #[test]
    fn solving_a_given_mesh_equals_meshing_inside() {
        let scene = cornell_box();
        for solver in [SolverKind::GaussSeidel, SolverKind::Hierarchical] {
            let options = options(solver);
            let inside = solve_scene(&scene, &options, Monitor::none()).unwrap();
            let mesh = Mesh::build(&scene, &options.mesh).unwrap();
            let given = solve_meshed(&scene, mesh, &options, Monitor::none()).unwrap();
            assert_eq!(inside.prepared.mesh().len(), given.prepared.mesh().len());
            assert_eq!(
                inside.solution.radiosity, given.solution.radiosity,
                "{solver:?}"
            );
        }
    }

    /// A scene prepared for the hierarchical solver holds no matrix; converted to a dense
    /// solver it computes one, with a row per element, which another dense solver keeps and
    /// the hierarchical solver drops.
    #[test]
    fn converting_to_a_dense_solver_computes_the_matrix() {
        let scene = cornell_box();
        let mut prepared =
            prepare(&scene, &options(SolverKind::Hierarchical), Monitor::none()).unwrap();
        assert!(prepared.form_factors().is_none());
        assert!(prepared.dense().is_none());
        let elements = prepared.mesh().len();
        prepared
            .set_solver(&scene, SolverKind::GaussSeidel, Monitor::none())
            .unwrap();
        assert_eq!(prepared.solver(), SolverKind::GaussSeidel);
        let dense = prepared.dense().unwrap();
        assert_eq!(dense.form_factors.len(), elements);
        let seconds = prepared.times().form_factors;
        prepared
            .set_solver(&scene, SolverKind::Jacobi, Monitor::none())
            .unwrap();
        assert_eq!(prepared.solver(), SolverKind::Jacobi);
        assert_eq!(prepared.times().form_factors, seconds, "the matrix is kept");
        prepared
            .set_solver(&scene, SolverKind::Hierarchical, Monitor::none())
            .unwrap();
        assert!(prepared.form_factors().is_none());
        assert_eq!(prepared.solver(), SolverKind::Hierarchical);
        // What needs the matrix itself asks for it and gets it, with nothing to rule out.
        let dense = prepared.dense_parts(&scene, Monitor::none()).unwrap();
        assert_eq!(dense.form_factors.len(), elements);
        assert_eq!(prepared.solver(), SolverKind::GaussSeidel);
    }

    #[test]
    /// The option enums of the stages below (the layer that sees them all).
    fn the_option_enums_names_round_trip_and_an_unknown_one_lists_them() {
        use crate::error::{Error, names_round_trip};
        use crate::formfactor::Estimator;
        use crate::pipeline::quality::Quality;
        names_round_trip(SolverKind::ALL, SolverKind::NAMES);
        names_round_trip(Quality::ALL, Quality::NAMES);
        names_round_trip(Estimator::ALL, Estimator::NAMES);
        assert_eq!(
            Error::from("sor".parse::<SolverKind>().unwrap_err()).to_string(),
            "unknown solver \"sor\". Fix: use one of: jacobi, gauss-seidel, direct, \
             progressive, hierarchical, auto"
        );
        assert_eq!(
            "MonteCarlo".parse::<Estimator>().unwrap_err().to_string(),
            "unknown form-factor estimator \"MonteCarlo\"; use one of: contour, monte-carlo"
        );
    }
}
