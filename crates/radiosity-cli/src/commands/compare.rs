//! `radiosity compare A B`: how far an image A (under test) is from a reference B.
//!
//! The numbers come from [`radiosity::tools::compare`]; this module reads the files, checks the options
//! before any work (a wrong `-o` extension must not cost a comparison of two large images), and
//! prints the result as text or JSON.

use crate::args::CompareArgs;
use anyhow::{Context as _, Result};
use radiosity::io::image_file::read_image;
use radiosity::tools::compare::{
    Comparison, DIFFERENCE_TOP, Tile, check_png_path, compare, difference_image, write_png,
};
use std::fmt::Write as _;
use std::io::Write as _;

pub fn run(args: &CompareArgs) -> Result<()> {
    if let Some(path) = &args.output {
        check_png_path(path)?;
        for input in [&args.a, &args.b] {
            radiosity::io::atomic::refuse_overwriting_input(path, input, "image")?;
        }
    }
    if args.tile == 0 {
        anyhow::bail!("--tile 0 cuts the image into nothing. Fix: give --tile 1 or more");
    }
    let a = read_image(&args.a)?;
    let b = read_image(&args.b)?;
    let context = || {
        format!(
            "comparing {} (A) with {} (B, the reference)",
            args.a.display(),
            args.b.display()
        )
    };
    let comparison = compare(&a, &b, args.tile, args.worst).with_context(context)?;
    if let Some(path) = &args.output {
        let diff = difference_image(&a, &b, DIFFERENCE_TOP).with_context(context)?;
        write_png(path, &diff)?;
    }

    let text = if args.json {
        let mut s = serde_json::to_string_pretty(&comparison)?;
        s.push('\n');
        s
    } else {
        report(args, &comparison)
    };
    std::io::stdout().lock().write_all(text.as_bytes())?;
    if !args.json
        && let Some(path) = &args.output
    {
        eprintln!(
            "wrote {} (|A − B| / mean B, 0 to {:.0} %)",
            path.display(),
            DIFFERENCE_TOP * 100.0
        );
    }
    Ok(())
}

/// The text report: sizes, relative MAE and RMSE, means, worst tiles.
fn report(args: &CompareArgs, c: &Comparison) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "A: {} ({}×{}), B: {} ({}×{})",
        args.a.display(),
        c.width,
        c.height,
        args.b.display(),
        c.width,
        c.height
    );
    for (name, channels, overall) in [
        ("relative MAE ", &c.relative_mae, c.relative_mae_overall),
        ("relative RMSE", &c.relative_rmse, c.relative_rmse_overall),
    ] {
        let _ = write!(out, "{name}");
        for (label, value) in ["r", "g", "b"].iter().zip(channels) {
            let shown = value.map_or_else(|| "n/a".to_string(), percent);
            let _ = write!(out, " {label} {shown:<9}");
        }
        let _ = writeln!(out, " overall {}", percent(overall));
    }
    let triple = |m: &[f64; 3]| format!("({}, {}, {})", value(m[0]), value(m[1]), value(m[2]));
    let _ = writeln!(
        out,
        "mean A {}  mean B {}",
        triple(&c.mean_a),
        triple(&c.mean_b)
    );
    if args.worst > 0 {
        let size = c.tile_size;
        if c.worst_tiles.is_empty() {
            let _ = writeln!(
                out,
                "worst {size}×{size} tiles: none, the images are identical"
            );
        } else {
            let _ = writeln!(
                out,
                "worst {size}×{size} tiles (error relative to the tile's reference; mean \
                 luminance of A and B):"
            );
            for tile in &c.worst_tiles {
                let _ = writeln!(out, "  {}", tile_line(tile, size));
            }
        }
    }
    out
}

fn tile_line(tile: &Tile, size: usize) -> String {
    let mut place = format!("(x {}, y {}", tile.x, tile.y);
    if (tile.width, tile.height) != (size, size) {
        let _ = write!(place, ", {}×{}", tile.width, tile.height);
    }
    place.push(')');
    let error = match tile.relative_error {
        Some(e) => percent(e),
        None => format!("black reference, |A − B| {}", value(tile.absolute_error)),
    };
    format!(
        "{place:<16} {error:<9} (A {}, B {})",
        value(tile.mean_a_luminance),
        value(tile.mean_b_luminance)
    )
}

/// A fraction as a percentage with three significant digits: `0.94 %`, `2.10 %`, `23.1 %`.
fn percent(fraction: f64) -> String {
    let p = fraction * 100.0;
    if p == 0.0 {
        return "0 %".into();
    }
    let decimals = (2 - p.abs().log10().floor() as i32).clamp(0, 6) as usize;
    format!("{p:.decimals$} %")
}

/// A radiance with four significant digits, in scientific notation when very small or large.
fn value(v: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    let magnitude = v.abs().log10().floor() as i32;
    if (-3..5).contains(&magnitude) {
        let decimals = (3 - magnitude).max(0) as usize;
        format!("{v:.decimals$}")
    } else {
        format!("{v:.3e}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn number_formats() {
        assert_eq!(percent(0.0094), "0.940 %");
        assert_eq!(percent(0.231), "23.1 %");
        assert_eq!(percent(0.0), "0 %");
        assert_eq!(percent(2.5), "250 %");
        assert_eq!(value(0.19654), "0.1965");
        assert_eq!(value(12.0), "12.00");
        assert_eq!(value(1e-6), "1.000e-6");
    }
}
