//! Command-line arguments. The names here are a contract other tools rely on: extend them,
//! never rename or drop them.

use clap::builder::{PossibleValuesParser, TypedValueParser};
use clap::{Args, Parser, Subcommand, ValueEnum};
use radiosity::check::{BATCHES, CheckOptions};
use radiosity::error::UnknownName;
use radiosity::formfactor::{Estimator, FormFactorOptions, MAX_RAYS_PER_PAIR};
use radiosity::io::image_file::{DEFAULT_EXPOSURE, ImageFormat};
use radiosity::light::gather::MAX_GATHER_RAYS;
use radiosity::pipeline::irradiance::{IrradianceOptions, MAX_RECEIVER_RAYS};
use radiosity::pipeline::quality::Quality;
use radiosity::render::{MAX_SAMPLES_PER_PIXEL, RenderOptions};
use radiosity::solve::adaptive::MAX_REFINE_LEVELS;
use radiosity::solve::hierarchical::HierarchicalOptions;
use radiosity::solve::{SolveOptions, SolverKind};
use radiosity::tools::{bench, compare};
use std::path::PathBuf;
use std::str::FromStr;

#[derive(Parser, Debug)]
#[command(name = "radiosity", version, about = "Diffuse global illumination by the radiosity method", long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
    /// Worker threads, 1 to 1024 (default: one per core). Results do not depend on it.
    #[arg(long, global = true, value_parser = between("--threads", 1, MAX_THREADS))]
    pub threads: Option<usize>,
}

impl Cli {
    /// Usage errors clap cannot see: option combinations that depend on a value. Exits with
    /// status 2, as clap does for its own.
    pub fn check_usage(&self) {
        if let Command::Render(render) = &self.command
            && render.format.is_none()
            && render
                .output
                .as_deref()
                .is_some_and(crate::commands::is_stdout)
        {
            use clap::CommandFactory;
            Cli::command()
                .error(
                    clap::error::ErrorKind::MissingRequiredArgument,
                    "-o - (standard output) has no extension to pick the image format from, so                      it needs --format png, exr or pfm",
                )
                .exit();
        }
        if let Command::Render(render) = &self.command {
            let stepped = render.shots.is_some() || render.progress_images.is_some();
            if stepped && render.solver.solver != SolverKind::Progressive {
                use clap::CommandFactory;
                let option = if render.shots.is_some() {
                    "--shots"
                } else {
                    "--progress-images"
                };
                Cli::command()
                    .error(
                        clap::error::ErrorKind::ArgumentConflict,
                        format!(
                            "{option} stops or shows progressive refinement, so it needs \
                             --solver progressive"
                        ),
                    )
                    .exit();
            }
        }
    }
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Solve a scene and render it to an image (PNG tone-mapped, EXR or PFM linear).
    Render(RenderArgs),
    /// Solve a scene and write per-surface radiosity as JSON.
    Solve(SolveArgs),
    /// Write the surface-to-surface view-factor matrix (CSV or JSON).
    Viewfactors(ViewFactorArgs),
    /// List the built-in scenes.
    Scenes,
    /// Benchmark the pipeline stage by stage on fixed cases (release builds only).
    Bench(BenchArgs),
    /// Solve a scene and export the lit mesh (.glb, .gltf or .ply) with per-vertex radiance.
    Export(ExportArgs),
    /// Solve a scene (or open a .glb that `radiosity export` wrote) and show it in the browser,
    /// served on 127.0.0.1 only; with --solver progressive, the solve is shown while it runs.
    View(ViewArgs),
    /// Compare two images (EXR, PFM, HDR or PNG): relative errors, worst tiles, a difference image.
    Compare(CompareArgs),
    /// Solve a scene, then path trace it independently: every surface's radiosity with a
    /// standard error, against the solution.
    Check(CheckArgs),
    /// Solve a scene and compute illuminance (lux) at grid points on a work plane or over a
    /// named surface: CSV, JSON, a false-colour PNG, or a summary table.
    Grid(GridArgs),
}

#[derive(Args, Debug)]
pub struct BenchArgs {
    /// Element counts of the Cornell box cases with dense form factors (all solvers).
    #[arg(long, value_delimiter = ',', default_values_t = bench::DEFAULT_DENSE_ELEMENTS,
          value_parser = at_least("--elements", 1_usize))]
    pub elements: Vec<usize>,
    /// Leaf element counts of the Cornell box cases solved hierarchically.
    #[arg(long, value_delimiter = ',', default_values_t = bench::DEFAULT_HIERARCHICAL_ELEMENTS,
          value_parser = at_least("--hierarchical", 1_usize))]
    pub hierarchical: Vec<usize>,
    /// Scene files solved hierarchically at their own element count (each face at least one
    /// element), e.g. a real model with lights added in JSON.
    #[arg(long = "scene")]
    pub scenes: Vec<std::path::PathBuf>,
    /// Link error of the hierarchical cases.
    #[arg(long, default_value_t = HierarchicalOptions::default().link_error,
          value_parser = fraction("--link-error"))]
    pub link_error: f64,
    /// Render size of each case.
    #[arg(long, default_value_t = bench::DEFAULT_WIDTH, value_parser = at_least("--width", 1_usize))]
    pub width: usize,
    #[arg(long, default_value_t = bench::DEFAULT_HEIGHT, value_parser = at_least("--height", 1_usize))]
    pub height: usize,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Do not print progress.
    #[arg(long, short)]
    pub quiet: bool,
}

#[derive(Args, Debug)]
pub struct MeshArgs {
    /// Length unit of an OBJ file given as SCENE (mm, cm, m, in, ft; default m). glTF is
    /// always metres.
    #[arg(long)]
    pub units: Option<String>,
    /// Let the scene name files outside its own folder and its subfolders (absolute paths,
    /// `../`, symbolic links that lead out); by default they are refused. Only for scenes you
    /// trust.
    #[arg(long)]
    pub allow_outside_paths: bool,
    /// Target number of elements over the whole scene [default: 2000, or the render's
    /// --quality preset].
    #[arg(long, value_parser = at_least("--elements", 1_usize))]
    pub elements: Option<usize>,
    /// Largest element area in m² (applied together with --elements).
    #[arg(long, value_parser = positive("--max-element-area"))]
    pub max_element_area: Option<f64>,
    /// Form-factor estimator.
    #[arg(long, value_parser = core_names::<Estimator>(Estimator::NAMES.iter().copied()), default_value_t = FormFactorOptions::default().estimator)]
    pub form_factors: Estimator,
    /// Most visibility rays per element pair (contour: pairs get rays in proportion to their
    /// form factor, at least one), or sample pairs per element pair (Monte Carlo).
    #[arg(long, default_value_t = FormFactorOptions::default().rays_per_pair,
          value_parser = between("--rays-per-pair", 1, MAX_RAYS_PER_PAIR))]
    pub rays_per_pair: u32,
    /// Visibility rays per element pair when one element emits light.
    #[arg(long, default_value_t = FormFactorOptions::default().emitter_rays_per_pair,
          value_parser = between("--emitter-rays-per-pair", 1, MAX_RAYS_PER_PAIR))]
    pub emitter_rays_per_pair: u32,
    /// Seed of all random sampling: the same seed gives the same result on any thread count.
    #[arg(long, default_value_t = FormFactorOptions::default().seed)]
    pub seed: u64,
    /// Do not print progress or the summary.
    #[arg(long, short)]
    pub quiet: bool,
}

#[derive(Args, Debug)]
pub struct SolverArgs {
    /// Solver. `auto` picks gauss-seidel up to 10 000 elements and hierarchical beyond (the
    /// dense matrix grows as n²), and says which it chose.
    #[arg(long, value_parser = core_names::<SolverKind>(solver_names()), default_value_t = SolveOptions::default().solver)]
    pub solver: SolverKind,
    /// Hierarchical solver: refine a link while the uncertain part of what it carries exceeds
    /// this fraction of its receiver's irradiance (smaller: more accurate, more links).
    #[arg(long, default_value_t = HierarchicalOptions::default().link_error,
          value_parser = fraction("--link-error"))]
    pub link_error: f64,
    /// Hierarchical solver: rounds of splitting elements below the mesh where even their
    /// leaf links miss the link error, each followed by a new solve (0: the mesh's elements
    /// stay the leaves).
    #[arg(long, default_value_t = HierarchicalOptions::default().subdivision_rounds,
          value_parser = between("--subdivision-rounds", 0, MAX_REFINE_LEVELS))]
    pub subdivision_rounds: u32,
    /// Stop at this relative residual ‖E − M·B‖ / ‖E‖.
    #[arg(long, default_value_t = SolveOptions::default().tolerance,
          value_parser = positive("--tolerance"))]
    pub tolerance: f64,
    /// Give up after this many sweeps.
    #[arg(long, default_value_t = SolveOptions::default().max_iterations,
          value_parser = at_least("--max-iterations", 1_usize))]
    pub max_iterations: usize,
}

#[derive(Args, Debug)]
pub struct RenderArgs {
    /// A scene file, or the name of a built-in scene (see `radiosity scenes`). Default: cornell.
    pub scene: Option<String>,
    /// Output image; the extension picks the format (.png, .exr, .pfm). Default: SCENE.png.
    /// `-`: standard output, in the --format given.
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    /// Image format: needed for `-o -` (standard output); with a file it must agree with the
    /// extension.
    #[arg(long, value_parser = core_names::<ImageFormat>(["png", "exr", "pfm"]))]
    pub format: Option<ImageFormat>,
    #[arg(long, default_value_t = RenderOptions::default().width, value_parser = at_least("--width", 1_usize))]
    pub width: usize,
    #[arg(long, default_value_t = RenderOptions::default().height, value_parser = at_least("--height", 1_usize))]
    pub height: usize,
    /// A camera of the scene by name (default: "default", else the first, else a framing one).
    #[arg(long)]
    pub camera: Option<String>,
    /// Exposure in stops for PNG output: pixel values are scaled by 2^exposure.
    #[arg(long, default_value_t = DEFAULT_EXPOSURE, allow_negative_numbers = true, value_parser = finite_stops)]
    pub exposure: f32,
    /// Anti-aliasing samples per pixel (stratified, box filter) [default: from --quality].
    #[arg(long, value_parser = between("--samples", 1, MAX_SAMPLES_PER_PIXEL))]
    pub samples: Option<usize>,
    /// Show each element's constant radiosity instead of interpolating.
    #[arg(long)]
    pub flat: bool,
    /// Preset of meshing (high: with adaptive subdivision), final gather and sampling;
    /// explicit options override its parts.
    #[arg(long, value_parser = core_names::<Quality>(Quality::NAMES.iter().copied()), default_value_t = Quality::default())]
    pub quality: Quality,
    /// Final gather: shadow rays per emitter per pixel sample [default: from --quality].
    #[arg(long, value_parser = between("--shadow-rays", 1, MAX_GATHER_RAYS))]
    pub shadow_rays: Option<u32>,
    /// Final gather: hemisphere rays per pixel sample for indirect light; 0 interpolates the
    /// solved indirect light [default: from --quality].
    #[arg(long, value_parser = between("--gather-rays", 0, MAX_GATHER_RAYS))]
    pub gather_rays: Option<u32>,
    /// Final gather: hemisphere rays per pixel sample near contact lines, where indirect
    /// light is gathered even with --gather-rays 0 [default: from --quality].
    #[arg(long, value_parser = between("--contact-rays", 0, MAX_GATHER_RAYS))]
    pub contact_rays: Option<u32>,
    /// No final gather: show the interpolated solution (as --quality draft does).
    #[arg(long, conflicts_with_all = ["shadow_rays", "gather_rays", "contact_rays"])]
    pub no_gather: bool,
    /// Write a false-colour image of a photometric quantity instead of the picture (PNG, with
    /// a colour bar and isolines): `lux`, the illuminance on each visible surface (683 lm/W ×
    /// the Rec. 709 luminance of its irradiance), computed with the final gather.
    #[arg(long, value_name = "QUANTITY", value_parser = ["lux"], conflicts_with_all = ["no_gather", "shots", "progress_images"])]
    pub false_colour: Option<String>,
    /// Progressive refinement (needs --solver progressive): stop after N shots, or sooner at
    /// the tolerance, and render that intermediate state, the light not yet shot shown as
    /// Cohen et al.'s ambient term.
    #[arg(long, value_name = "N", value_parser = at_least_one("--shots"))]
    pub shots: Option<usize>,
    /// Progressive refinement (needs --solver progressive): also write an image of the state
    /// after every --every shots into DIR, named shots-NNNNNN with the output's extension.
    #[arg(long, value_name = "DIR", requires = "every")]
    pub progress_images: Option<PathBuf>,
    /// Shots between the images of --progress-images.
    #[arg(long, value_name = "K", requires = "progress_images", value_parser = at_least_one("--every"))]
    pub every: Option<usize>,
    #[command(flatten)]
    pub mesh: MeshArgs,
    #[command(flatten)]
    pub solver: SolverArgs,
}

#[derive(Args, Debug)]
pub struct SolveArgs {
    /// A scene file, or the name of a built-in scene.
    pub scene: String,
    /// Output JSON file (default: standard output).
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    /// Also write one CSV row per element: id, surface, area, centroid, normal, radiosity.
    #[arg(long)]
    pub elements_out: Option<PathBuf>,
    /// Also path trace every surface independently (as `radiosity check`) and add the report
    /// under the "check" key.
    #[arg(long)]
    pub check: bool,
    /// Points per surface of --check [default: sized for a 0.5 % standard error].
    #[arg(
        long,
        value_name = "N",
        requires = "check",
        conflicts_with = "check_target_error",
        value_parser = at_least("--check-samples", 2 * BATCHES)
    )]
    pub check_samples: Option<usize>,
    /// Relative standard error each surface's sample of --check is sized for, as `radiosity
    /// check --target-error` [default: 0.005].
    #[arg(long, value_name = "E", requires = "check", value_parser = fraction("--check-target-error"))]
    pub check_target_error: Option<f64>,
    /// Also give each surface's mean luminance (cd/m²) and illuminance (lux): 683 lm/W times
    /// the Rec. 709 luminance of the radiometric values.
    #[arg(long)]
    pub photometric: bool,
    #[command(flatten)]
    pub quality: SolutionQualityArgs,
    #[command(flatten)]
    pub mesh: MeshArgs,
    #[command(flatten)]
    pub solver: SolverArgs,
}

#[derive(Args, Debug)]
pub struct CheckArgs {
    /// A scene file, or the name of a built-in scene.
    pub scene: String,
    /// Path-traced points per surface (rounded up to a multiple of 32, the batches)
    /// [default: sized per surface by a pilot run for --target-error].
    #[arg(long, value_name = "N", conflicts_with = "target_error",
          value_parser = at_least("--samples", 2 * BATCHES))]
    pub samples: Option<usize>,
    /// Relative standard error each surface's sample is sized for (0.005: 0.5 %).
    #[arg(long, value_name = "E", default_value_t = CheckOptions::default().target_relative_error,
          value_parser = fraction("--target-error"))]
    pub target_error: f64,
    /// Print the report as JSON instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Also write the report as JSON to this file.
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    #[command(flatten)]
    pub quality: SolutionQualityArgs,
    #[command(flatten)]
    pub mesh: MeshArgs,
    #[command(flatten)]
    pub solver: SolverArgs,
}

#[derive(Args, Debug)]
pub struct CompareArgs {
    /// The image under test.
    pub a: PathBuf,
    /// The reference image.
    pub b: PathBuf,
    /// Write a false-colour image of |A − B| / mean(B) with a colour bar (PNG).
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    /// Tile size in pixels for the worst-tiles list.
    #[arg(long, default_value_t = compare::DEFAULT_TILE, value_parser = at_least("--tile", 1_usize))]
    pub tile: usize,
    /// How many of the worst tiles to list.
    #[arg(long, default_value_t = compare::DEFAULT_WORST)]
    pub worst: usize,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

#[derive(Args, Debug)]
pub struct ExportArgs {
    /// A scene file, or the name of a built-in scene.
    pub scene: String,
    /// Output file: .glb, .gltf (with a .bin beside it) or .ply (required unless --html is
    /// given).
    #[arg(short, long, required_unless_present = "html")]
    pub output: Option<PathBuf>,
    /// Also (or instead of -o) write the viewer's page as static files into DIR, the model
    /// beside it as DIR/model.glb: it works from any static web server. DIR must be missing,
    /// empty or an earlier such export (which is replaced whole).
    #[arg(long, value_name = "DIR")]
    pub html: Option<PathBuf>,
    #[command(flatten)]
    pub quality: SolutionQualityArgs,
    #[command(flatten)]
    pub mesh: MeshArgs,
    #[command(flatten)]
    pub solver: SolverArgs,
}

/// The most points `radiosity grid` computes.
pub const MAX_GRID_POINTS: usize = 1_000_000;

#[derive(Args, Debug)]
pub struct GridArgs {
    /// A scene file, or the name of a built-in scene. Default: cornell.
    pub scene: Option<String>,
    /// A plane normal to an axis at a coordinate in the scene's units, e.g. y=0.8: it faces
    /// +axis (receives the light arriving from the +axis side) and the grid covers the
    /// scene's bounding box in the other two axes.
    #[arg(long, value_name = "AXIS=VALUE", value_parser = plane,
          required_unless_present = "surface", conflicts_with = "surface")]
    pub plane: Option<GridPlane>,
    /// A surface by name: the grid points inside its polygon (outside its holes), facing its
    /// front normal.
    #[arg(long, value_name = "NAME")]
    pub surface: Option<String>,
    /// Distance between neighbouring grid points, in the scene's units.
    #[arg(long, value_name = "S", value_parser = positive_length("--spacing"))]
    pub spacing: f64,
    /// Offset of the points along the plane's or surface's normal, in the scene's units
    /// (e.g. --plane y=0 --height 0.85: a desk-height work plane over a floor at y = 0).
    #[arg(long, value_name = "H", default_value_t = 0.0, allow_negative_numbers = true,
          value_parser = finite_length("--height"))]
    pub height: f64,
    /// Write one CSV row per point: x,y,z (scene units), lux, E_r,E_g,E_b (W/m²).
    #[arg(short, long, value_name = "OUT.csv")]
    pub output: Option<PathBuf>,
    /// Write the grid, its points and the summary as JSON.
    #[arg(long, value_name = "OUT.json")]
    pub json: Option<PathBuf>,
    /// Write a false-colour image of the illuminance with a colour bar in lux (PNG).
    #[arg(long, value_name = "OUT.png")]
    pub image: Option<PathBuf>,
    /// Hemisphere rays per point for the interreflected light and the sky (0: direct light
    /// only).
    #[arg(long, value_name = "N", default_value_t = IrradianceOptions::default().hemisphere_rays,
          value_parser = between("--rays", 0, MAX_RECEIVER_RAYS))]
    pub rays: u32,
    #[command(flatten)]
    pub quality: SolutionQualityArgs,
    #[command(flatten)]
    pub mesh: MeshArgs,
    #[command(flatten)]
    pub solver: SolverArgs,
}

/// The plane of `radiosity grid --plane AXIS=VALUE`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GridPlane {
    /// 0, 1 or 2 for x, y, z.
    pub axis: usize,
    /// The coordinate, in the scene's units.
    pub value: f64,
}

/// Parses `AXIS=VALUE`, e.g. `y=0.8`.
fn plane(text: &str) -> Result<GridPlane, String> {
    let usage = "--plane takes AXIS=VALUE with AXIS x, y or z and a finite coordinate in the \
                 scene's units, e.g. y=0.8 (the plane faces +AXIS)";
    let Some((axis, value)) = text.split_once('=') else {
        return Err(usage.into());
    };
    let axis = match axis.trim().to_ascii_lowercase().as_str() {
        "x" => 0,
        "y" => 1,
        "z" => 2,
        _ => return Err(usage.into()),
    };
    match value.trim().parse::<f64>() {
        Ok(value) if value.is_finite() => Ok(GridPlane { axis, value }),
        _ => Err(usage.into()),
    }
}

/// A parser of lengths that must be positive and finite, with a message naming the option.
fn positive_length(option: &'static str) -> impl Fn(&str) -> Result<f64, String> + Clone {
    move |text: &str| match text.parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok(v),
        _ => Err(format!(
            "{option} takes a positive, finite length in the scene's units, e.g. 0.25"
        )),
    }
}

/// A parser of finite lengths (any sign), with a message naming the option.
fn finite_length(option: &'static str) -> impl Fn(&str) -> Result<f64, String> + Clone {
    move |text: &str| match text.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        _ => Err(format!(
            "{option} takes a finite length in the scene's units, e.g. 0.85"
        )),
    }
}

/// Shots between the frames `radiosity view --solver progressive` publishes.
pub const DEFAULT_FRAME_SHOTS: usize = 200;

#[derive(Args, Debug)]
pub struct ViewArgs {
    /// A scene file, the name of a built-in scene, or a .glb file that `radiosity export`
    /// wrote (served as it is, without solving). Default: cornell.
    pub scene: Option<String>,
    /// Port to listen on, on 127.0.0.1 only (0: a free port).
    #[arg(long, default_value_t = 0)]
    pub port: u16,
    /// Do not open the page in the default browser (only print its address).
    #[arg(long)]
    pub no_open: bool,
    /// With --solver progressive: send the page the solution so far every N shots (with the
    /// ambient term of the light not yet shot), and its shots and residual.
    #[arg(long, value_name = "N", default_value_t = DEFAULT_FRAME_SHOTS, value_parser = at_least_one("--frame-shots"))]
    pub frame_shots: usize,
    #[command(flatten)]
    pub quality: SolutionQualityArgs,
    #[command(flatten)]
    pub mesh: MeshArgs,
    #[command(flatten)]
    pub solver: SolverArgs,
}

#[derive(Args, Debug)]
pub struct ViewFactorArgs {
    /// A scene file, or the name of a built-in scene.
    pub scene: String,
    /// Output file (default: standard output).
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    /// Output format (default: from the output's extension, else csv).
    #[arg(long, value_enum)]
    pub format: Option<FormatArg>,
    #[command(flatten)]
    pub mesh: MeshArgs,
}

/// The most worker threads `--threads` takes: far more than the cores of any machine this runs
/// on, and few enough that starting them takes no noticeable time.
pub const MAX_THREADS: usize = 1024;

/// A parser of whole numbers from `min` up, with a message naming the option, the value and
/// the range.
fn at_least<T>(option: &'static str, min: T) -> impl Fn(&str) -> Result<T, String> + Clone
where
    T: FromStr + PartialOrd + Copy + std::fmt::Display + Send + Sync + 'static,
{
    move |text: &str| match text.trim().parse::<T>() {
        Ok(n) if n >= min => Ok(n),
        _ => Err(format!(
            "{option} takes a whole number of at least {min}, not {text:?}"
        )),
    }
}

/// A parser of whole numbers in `min..=max`, with a message naming the option, the value and
/// the range.
fn between<T>(option: &'static str, min: T, max: T) -> impl Fn(&str) -> Result<T, String> + Clone
where
    T: FromStr + PartialOrd + Copy + std::fmt::Display + Send + Sync + 'static,
{
    move |text: &str| match text.trim().parse::<T>() {
        Ok(n) if n >= min && n <= max => Ok(n),
        _ => Err(format!(
            "{option} takes a whole number from {min} to {max}, not {text:?}"
        )),
    }
}

/// A parser of positive, finite numbers, with a message naming the option and the value.
fn positive(option: &'static str) -> impl Fn(&str) -> Result<f64, String> + Clone {
    move |text: &str| match text.trim().parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok(v),
        _ => Err(format!(
            "{option} takes a positive, finite number, not {text:?}"
        )),
    }
}

/// A parser of relative errors: numbers strictly between 0 and 1, with a message naming the
/// option and the value.
fn fraction(option: &'static str) -> impl Fn(&str) -> Result<f64, String> + Clone {
    move |text: &str| match text.trim().parse::<f64>() {
        Ok(v) if v > 0.0 && v < 1.0 => Ok(v),
        _ => Err(format!(
            "{option} takes a number between 0 and 1 (exclusive), e.g. 0.01, not {text:?}"
        )),
    }
}

/// A parser of counts that must be at least 1, with a message naming the option.
fn at_least_one(option: &'static str) -> impl Fn(&str) -> Result<usize, String> + Clone {
    move |text: &str| match text.parse::<usize>() {
        Ok(0) => Err(format!("{option} must be at least 1")),
        Ok(n) => Ok(n),
        Err(_) => Err(format!(
            "{option} takes a whole number of shots, at least 1"
        )),
    }
}

/// The exposure's parser: a finite number of stops. NaN would write a black PNG and an
/// infinity a white one, both with exit 0; refused as usage errors instead.
fn finite_stops(text: &str) -> Result<f32, String> {
    match text.parse::<f32>() {
        Ok(stops) if stops.is_finite() => Ok(stops),
        Ok(_) => Err("--exposure takes a finite number of stops (0: as solved)".into()),
        Err(_) => Err("--exposure takes a number of stops, e.g. 1 or -0.5".into()),
    }
}

/// A parser of the names of a core option enum: clap lists `names` as the possible values
/// (in `--help` and in its error for another value) and the core's `FromStr` makes the value.
fn core_names<T>(names: impl IntoIterator<Item = &'static str>) -> impl TypedValueParser<Value = T>
where
    T: FromStr<Err = UnknownName> + Clone + Send + Sync + 'static,
{
    PossibleValuesParser::new(names).try_map(|name| name.parse::<T>())
}

/// The core's solver names, `auto` (the default) first as the command line has always listed
/// them.
fn solver_names() -> impl Iterator<Item = &'static str> {
    let auto = SolverKind::Auto.name();
    std::iter::once(auto).chain(
        SolverKind::NAMES
            .iter()
            .copied()
            .filter(move |n| *n != auto),
    )
}

/// The preset of a command that reads the solution for its numbers (no image).
#[derive(Args, Debug)]
pub struct SolutionQualityArgs {
    /// Preset of the solution's mesh: draft (uniform, 2000 elements: what these commands did
    /// before they had presets), default (1000 elements refined adaptively at shadows,
    /// contacts and fast changes of the solved light, as the render's high preset), high (the
    /// same from 2000). --elements overrides the base count; refinement stops before the
    /// dense limit, and the hierarchical solver's gradient rounds are its own subdivision
    /// below the mesh (--subdivision-rounds).
    #[arg(long, value_parser = core_names::<Quality>(Quality::NAMES.iter().copied()), default_value_t = Quality::default())]
    pub quality: Quality,
}

#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum FormatArg {
    Csv,
    Json,
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::CommandFactory;

    fn parse(args: &[&str]) -> Command {
        Cli::try_parse_from(std::iter::once("radiosity").chain(args.iter().copied()))
            .unwrap()
            .command
    }

    #[test]
    fn the_arguments_are_consistent() {
        Cli::command().debug_assert();
    }

    /// Every default the command line shares with the core is the core's, so that they cannot
    /// drift apart.
    #[test]
    fn the_defaults_are_the_cores() {
        let Command::Render(render) = parse(&["render"]) else {
            unreachable!()
        };
        let Command::Check(check) = parse(&["check", "cornell"]) else {
            unreachable!()
        };
        let Command::Bench(bench_args) = parse(&["bench"]) else {
            unreachable!()
        };
        let Command::Compare(compare_args) = parse(&["compare", "a.exr", "b.exr"]) else {
            unreachable!()
        };
        let Command::View(view) = parse(&["view"]) else {
            unreachable!()
        };
        let Command::Grid(grid) = parse(&["grid", "--plane", "y=0", "--spacing", "1"]) else {
            unreachable!()
        };
        assert_eq!(
            grid.rays,
            radiosity::pipeline::irradiance::IrradianceOptions::default().hemisphere_rays
        );
        assert_eq!(grid.mesh.seed, FormFactorOptions::default().seed);
        assert_eq!(grid.quality.quality, Quality::default());
        assert_eq!(
            grid.plane,
            Some(GridPlane {
                axis: 1,
                value: 0.0
            })
        );
        let solve = SolveOptions::default();
        let form_factors = FormFactorOptions::default();
        let hierarchical = HierarchicalOptions::default();
        let image = RenderOptions::default();
        for (solver, mesh) in [
            (&render.solver, &render.mesh),
            (&check.solver, &check.mesh),
            (&view.solver, &view.mesh),
        ] {
            assert_eq!(solver.solver, solve.solver);
            assert_eq!(solver.tolerance, solve.tolerance);
            assert_eq!(solver.max_iterations, solve.max_iterations);
            assert_eq!(solver.link_error, hierarchical.link_error);
            assert_eq!(solver.subdivision_rounds, hierarchical.subdivision_rounds);
            assert_eq!(mesh.form_factors, form_factors.estimator);
            assert_eq!(mesh.rays_per_pair, form_factors.rays_per_pair);
            assert_eq!(
                mesh.emitter_rays_per_pair,
                form_factors.emitter_rays_per_pair
            );
            assert_eq!(mesh.seed, form_factors.seed);
        }
        assert_eq!(bench_args.link_error, hierarchical.link_error);
        assert_eq!(bench_args.elements, bench::DEFAULT_DENSE_ELEMENTS);
        assert_eq!(
            bench_args.hierarchical,
            bench::DEFAULT_HIERARCHICAL_ELEMENTS
        );
        assert_eq!(bench_args.width, bench::DEFAULT_WIDTH);
        assert_eq!(bench_args.height, bench::DEFAULT_HEIGHT);
        assert_eq!(compare_args.tile, compare::DEFAULT_TILE);
        assert_eq!(compare_args.worst, compare::DEFAULT_WORST);
        assert_eq!(render.exposure, DEFAULT_EXPOSURE);
        assert_eq!(
            radiosity::shade::Shading::from_flat_flag(render.flat),
            image.shading
        );
        assert_eq!(render.width, image.width);
        assert_eq!(render.height, image.height);
        assert_eq!(render.quality, Quality::default());
        assert_eq!(check.quality.quality, Quality::default());
        assert_eq!(view.quality.quality, Quality::default());
        assert_eq!((view.port, view.no_open, view.scene), (0, false, None));
        assert_eq!(
            check.target_error,
            CheckOptions::default().target_relative_error
        );
        // Defaults that clap cannot show itself (the options are optional, the preset
        // decides) are written in the help text: they must be the core's too.
        let help = Cli::command()
            .find_subcommand_mut("solve")
            .expect("a solve subcommand")
            .render_long_help()
            .to_string();
        let elements = radiosity::mesh::MeshOptions::default().target_elements;
        let target_error = CheckOptions::default().target_relative_error;
        for text in [
            format!("[default: {elements}, or"),
            format!("[default: {target_error}]"),
        ] {
            assert!(help.contains(&text), "{text:?} not in:\n{help}");
        }
    }

    /// The values of the enum options are the core's names, each parsed to its value.
    #[test]
    fn the_enum_options_take_the_cores_names() {
        for (name, kind) in SolverKind::NAMES.iter().zip(SolverKind::ALL) {
            let Command::Solve(solve) = parse(&["solve", "cornell", "--solver", name]) else {
                unreachable!()
            };
            assert_eq!(solve.solver.solver, *kind);
        }
        for (name, quality) in Quality::NAMES.iter().zip(Quality::ALL) {
            let Command::Render(render) = parse(&["render", "--quality", name]) else {
                unreachable!()
            };
            assert_eq!(render.quality, *quality);
        }
        for (name, estimator) in Estimator::NAMES.iter().zip(Estimator::ALL) {
            let Command::Export(export) =
                parse(&["export", "cornell", "-o", "x.glb", "--form-factors", name])
            else {
                unreachable!()
            };
            assert_eq!(export.mesh.form_factors, *estimator);
        }
        let mut listed: Vec<&str> = solver_names().collect();
        let mut names = SolverKind::NAMES.to_vec();
        listed.sort();
        names.sort();
        assert_eq!(listed, names);
        assert!(parse_error(&["solve", "cornell", "--solver", "sor"]).contains("gauss-seidel"));
    }

    fn parse_error(args: &[&str]) -> String {
        Cli::try_parse_from(std::iter::once("radiosity").chain(args.iter().copied()))
            .unwrap_err()
            .to_string()
    }
}
