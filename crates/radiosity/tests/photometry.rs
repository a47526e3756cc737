//! Photometric files (IES LM-63, EULUMDAT) against the closed forms they were written from.
//!
//! tests/data/photometry/make.py writes every file here from a formula; its docstring lists
//! them. Fluxes are checked within 0.5 % of their closed forms, candela at angles off the
//! files' grids against the formula within the error that bilinear interpolation at the
//! files' steps allows.

#![allow(clippy::unwrap_used)] // tests may panic on failure

use glam::DVec3;
use radiosity::scene::photometry::{
    CandelaDistribution, Photometry, PhotometryFormat, parse_eulumdat, parse_ies, read_photometry,
};
use std::f64::consts::PI;
use std::path::{Path, PathBuf};

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/photometry")
        .join(name)
}

fn read(name: &str) -> Photometry {
    read_photometry(&data(name)).unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// The direction of type C angles (degrees) in the luminaire frame: nadir −Z, C = 0 on +X,
/// C = 90 on +Y.
fn dir(c: f64, gamma: f64) -> DVec3 {
    let (c, g) = (c.to_radians(), gamma.to_radians());
    DVec3::new(g.sin() * c.cos(), g.sin() * c.sin(), -g.cos())
}

fn relative_error(value: f64, expected: f64) -> f64 {
    (value - expected).abs() / expected.abs()
}

fn down(gamma: f64) -> f64 {
    if gamma <= 90.0 {
        gamma.to_radians().cos()
    } else {
        0.0
    }
}

/// The flux of the make.py luminaires written as both IES and LDT.
const LUMINAIRE_FLUX: f64 = 2400.0;
const I_DOWN: f64 = LUMINAIRE_FLUX / PI;
const I_FULL: f64 = LUMINAIRE_FLUX / (2.4 * PI);

fn quadrant(c: f64, g: f64) -> f64 {
    I_DOWN * down(g) * (1.0 + 0.5 * (2.0 * c).to_radians().cos())
}
fn bilateral(c: f64, g: f64) -> f64 {
    I_DOWN * down(g) * (1.0 + 0.5 * c.to_radians().cos())
}
fn mirror90(c: f64, g: f64) -> f64 {
    I_DOWN * down(g) * (1.0 + 0.5 * c.to_radians().sin())
}
fn full(c: f64, g: f64) -> f64 {
    let c = c.to_radians();
    I_FULL * (0.6 + 0.4 * g.to_radians().cos()) * (1.0 + 0.3 * c.cos() + 0.2 * c.sin())
}

/// Off-grid directions: C and γ between the files' 5° and 2.5° steps, all around.
fn off_grid() -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    for i in 0..48 {
        let c = 3.7 + 7.5 * i as f64;
        for g in [1.3, 11.2, 33.3, 47.9, 61.1, 78.6, 88.9] {
            out.push((c, g));
        }
    }
    out
}

#[test]
fn isotropic_flux_is_four_pi_i0() {
    let p = read("isotropic.ies");
    let flux = p.distribution.flux_lm();
    let expected = 4.0 * PI * 1000.0;
    assert!(
        relative_error(flux, expected) < 1e-9,
        "{flux} vs {expected}"
    );
    assert_eq!(p.stated_flux_lm, None, "absolute photometry states no flux");
    for (c, g) in off_grid() {
        assert!((p.distribution.candela(dir(c, g + 90.0)) - 1000.0).abs() < 1e-9);
    }
    assert_eq!(p.distribution.max_candela(), 1000.0);
}

#[test]
fn lambertian_flux_is_pi_i0_and_matches_the_stated_lumens() {
    // 5° steps, a byte-order mark, LM-63-1995, feet.
    let p = read("lambertian.ies");
    let flux = p.distribution.flux_lm();
    let expected = PI * 500.0;
    let error = relative_error(flux, expected);
    assert!(error < 0.005, "{flux} vs {expected}");
    // The rule's own estimate: h²/12 for cos γ at 5°, 0.064 % low.
    assert!((error - 0.000635).abs() < 2e-5, "{error}");
    let stated = p.stated_flux_lm.unwrap();
    assert!(relative_error(stated, flux) < 0.005, "{stated} vs {flux}");
    assert_eq!(p.luminous_size_m, [0.3048, 0.6096, 0.0]);
    assert_eq!(p.description, "Lambertian downlight");
    // Nothing above the horizon: the file stops at 90°.
    assert_eq!(p.distribution.candela(dir(10.0, 95.0)), 0.0);
    assert_eq!(p.distribution.candela(DVec3::Z), 0.0);
    for (c, g) in off_grid() {
        let i = p.distribution.candela(dir(c, g));
        assert!(relative_error(i, 500.0 * down(g)) < 0.005, "{c} {g}: {i}");
    }
}

#[test]
fn cos_n_flux_is_two_pi_i0_over_n_plus_one() {
    let p = read("cos4.ies");
    let flux = p.distribution.flux_lm();
    let expected = 2.0 * PI * 800.0 / 5.0;
    assert!(
        relative_error(flux, expected) < 0.005,
        "{flux} vs {expected}"
    );

    let p = read("cos10.ldt");
    assert_eq!(p.format, PhotometryFormat::Eulumdat);
    let flux = p.distribution.flux_lm();
    let expected = 2.0 * PI * 5000.0 / 11.0;
    assert!(
        relative_error(flux, expected) < 0.005,
        "{flux} vs {expected}"
    );
    let stated = p.stated_flux_lm.unwrap();
    assert!(relative_error(stated, expected) < 1e-6, "{stated}");
    assert!((p.distribution.max_candela() - 5000.0).abs() < 1e-6);
    assert!(
        relative_error(
            p.distribution.candela(dir(77.0, 20.0)),
            5000.0 * down(20.0).powi(10)
        ) < 1e-6
    );
}

/// Checks a file of one of the asymmetric luminaires against its formula.
fn check_against(name: &str, formula: fn(f64, f64) -> f64, closed_flux: f64) -> Photometry {
    let p = read(name);
    let d = &p.distribution;
    // In the frame: C = 0 is +X, C = 90 is +Y, nadir −Z.
    for (c, v) in [
        (0.0, DVec3::X),
        (90.0, DVec3::Y),
        (180.0, -DVec3::X),
        (270.0, -DVec3::Y),
    ] {
        let direction = v - DVec3::Z; // 45° below the horizon
        let expected = formula(c, 45.0);
        assert!(
            relative_error(d.candela(direction), expected) < 1e-5,
            "{name} C{c}"
        );
    }
    // Off the grid. Linear interpolation at 5° in C and 2.5° in γ is within h²/8 of the
    // curvature: (5°)²/8 × 4 × 0.5 / 0.5 = 0.4 % for cos 2C, less for the others.
    let mut worst: f64 = 0.0;
    for (c, g) in off_grid() {
        let expected = formula(c, g);
        let got = d.candela(dir(c, g));
        worst = worst.max(relative_error(got, expected));
    }
    assert!(worst < 0.005, "{name}: worst off-grid error {worst}");
    let flux = d.flux_lm();
    assert!(
        relative_error(flux, closed_flux) < 0.005,
        "{name}: {flux} vs {closed_flux}"
    );
    p
}

#[test]
fn quadrant_symmetry_is_mirrored_into_all_four_quadrants() {
    for name in ["quadrant.ies", "quadrant.ldt"] {
        let p = check_against(name, quadrant, LUMINAIRE_FLUX);
        // The mirror images of C = 20 are 160, 200 and 340.
        let i = p.distribution.candela(dir(20.0, 30.0));
        for c in [160.0, 200.0, 340.0] {
            assert!(
                (p.distribution.candela(dir(c, 30.0)) - i).abs() < 1e-9 * i,
                "{name}"
            );
        }
    }
}

#[test]
fn bilateral_symmetry_is_about_the_c0_c180_plane() {
    for name in ["bilateral.ies", "bilateral.ldt"] {
        let p = check_against(name, bilateral, LUMINAIRE_FLUX);
        let d = &p.distribution;
        // C and −C alike, C and 180 − C not.
        assert!((d.candela(dir(30.0, 40.0)) - d.candela(dir(330.0, 40.0))).abs() < 1e-9);
        assert!(d.candela(dir(30.0, 40.0)) > 1.5 * d.candela(dir(150.0, 40.0)));
    }
}

#[test]
fn symmetry_about_the_c90_c270_plane() {
    for name in ["mirror90.ies", "mirror90.ldt"] {
        let p = check_against(name, mirror90, LUMINAIRE_FLUX);
        let d = &p.distribution;
        assert!((d.candela(dir(30.0, 40.0)) - d.candela(dir(150.0, 40.0))).abs() < 1e-9);
        assert!(d.candela(dir(60.0, 40.0)) > 2.0 * d.candela(dir(300.0, 40.0)));
    }
}

#[test]
fn no_symmetry_over_the_whole_sphere_wraps_at_360() {
    for name in ["full.ies", "full.ldt"] {
        let p = check_against(name, full, LUMINAIRE_FLUX);
        let d = &p.distribution;
        // Across C = 360/0, where full.ldt has no 360° plane and interpolates from 355 to 0.
        for c in [356.0, 357.5, 359.0, 359.9, 0.1, 1.0] {
            for g in [30.0, 120.0, 178.0] {
                let e = relative_error(d.candela(dir(c, g)), full(c, g));
                assert!(e < 0.002, "{name} C{c} γ{g}: {e}");
            }
        }
        // Light above the horizon too.
        assert!(relative_error(d.candela(DVec3::Z), full(0.0, 180.0)) < 1e-5);
    }
}

#[test]
fn the_same_luminaire_as_ies_and_as_ldt_gives_the_same_candela_and_flux() {
    for name in ["quadrant", "bilateral", "mirror90", "full"] {
        let ies = read(&format!("{name}.ies"));
        let ldt = read(&format!("{name}.ldt"));
        assert_eq!(ies.format, PhotometryFormat::Ies);
        assert_eq!(ldt.format, PhotometryFormat::Eulumdat);
        let mut compared = 0;
        for (c, g) in off_grid() {
            for g in [g, g + 90.0] {
                let (a, b) = (
                    ies.distribution.candela(dir(c, g)),
                    ldt.distribution.candela(dir(c, g)),
                );
                if a == 0.0 {
                    assert_eq!(b, 0.0, "{name} C{c} γ{g}");
                    continue;
                }
                assert!(relative_error(b, a) < 0.005, "{name} C{c} γ{g}: {a} vs {b}");
                compared += 1;
            }
        }
        assert!(
            compared >= 336,
            "{name}: only {compared} directions compared"
        );
        let (fi, fl) = (ies.distribution.flux_lm(), ldt.distribution.flux_lm());
        assert!(relative_error(fl, fi) < 0.005, "{name}: {fi} vs {fl}");
        // Both files state their flux consistently: 2 × 1200 lamp lumens (IES, relative
        // photometry at 100 %), 3000 lm of lamps × LOR 80 % (LDT).
        for (p, flux) in [(&ies, fi), (&ldt, fl)] {
            let stated = p.stated_flux_lm.unwrap();
            assert!(
                (stated - LUMINAIRE_FLUX).abs() < 1e-3,
                "{}: {stated}",
                p.file
            );
            assert!(
                relative_error(flux, stated) < 0.005,
                "{}: {flux} vs {stated}",
                p.file
            );
        }
        assert_eq!(ies.luminous_size_m, [0.6, 0.6, 0.01]);
        assert_eq!(ldt.luminous_size_m, [0.6, 0.6, 0.01]);
        // The LDT is Latin-1: its ü is read as one.
        assert!(ldt.description.contains("für"), "{}", ldt.description);
        assert_eq!(ies.description, format!("RT-{name} {name} test luminaire"));
    }
}

#[test]
fn an_lm63_2019_file_with_keywords_and_a_tilt_block() {
    let p = read("lm63_2019_tilt.ies");
    assert_eq!(
        p.description,
        "RT-600-LED Recessed LED panel 600 x 600, opal diffuser"
    );
    assert_eq!(p.luminous_size_m, [0.6, 0.6, 0.05]);
    assert_eq!(p.stated_flux_lm, None);
    let formula = |c: f64, g: f64| 1200.0 * down(g) * (1.0 + 0.2 * (2.0 * c).to_radians().cos());
    let d = &p.distribution;
    // On the file's grid (10° in C, 5° in γ) exactly, mirrored into every quadrant (not at
    // the nadir, where this formula has a C but a direction has none).
    for c in [0.0, 30.0, 90.0, 150.0, 250.0, 340.0] {
        for g in [5.0, 25.0, 60.0, 85.0] {
            assert!(
                (d.candela(dir(c, g)) - formula(c, g)).abs() < 1e-3,
                "C{c} γ{g}"
            );
        }
    }
    // Off it, within the interpolation error at 10° in C: (10°)²/8 × 4 × 0.2 / 0.8 = 0.4 %.
    for (c, g) in off_grid() {
        let e = relative_error(d.candela(dir(c, g)), formula(c, g));
        assert!(e < 0.006, "C{c} γ{g}: {e}");
    }
    assert_eq!(d.candela(dir(45.0, 135.0)), 0.0);
    assert!(relative_error(d.flux_lm(), 1200.0 * PI) < 0.005);
    assert!((d.max_candela() - 1440.0).abs() < 1e-3);
}

/// The error of reading bad/`name`, which must fail.
fn error_of(name: &str) -> String {
    let path = data(&format!("bad/{name}"));
    match read_photometry(&path) {
        Ok(_) => panic!("{name} was read"),
        Err(e) => {
            let message = e.to_string();
            assert!(message.contains(&path.display().to_string()), "{message}");
            assert!(message.contains("Fix: "), "{message}");
            message
        }
    }
}

/// The line the message names: "…: line N (…".
fn line_named(message: &str) -> usize {
    let at = message.find(": line ").unwrap() + ": line ".len();
    let digits: String = message[at..]
        .chars()
        .take_while(char::is_ascii_digit)
        .collect();
    digits.parse().unwrap()
}

#[test]
fn malformed_files_name_the_file_and_the_line() {
    // The bases read.
    assert!(read_photometry(&data("bad/base.ies")).is_ok());
    assert!(read_photometry(&data("bad/base.ldt")).is_ok());
    for (name, line, says) in [
        ("cut_short.ies", 11, "needs 28 values"),
        (
            "more_counted.ies",
            8,
            "check the numbers of vertical and horizontal angles on line 5",
        ),
        ("fewer_counted.ies", 5, "more follow from line 10 on"),
        ("negative_candela.ies", 10, "-60 is negative"),
        ("not_a_number.ies", 10, "\"6O\" is not a finite number"),
        ("type_b.ies", 5, "type B"),
        ("tilt_file.ies", 4, "TILT=INCLUDE"),
        ("cut_short.ldt", 51, "has 9"),
        ("negative.ldt", 51, "-5 is negative"),
        ("not_a_number.ldt", 23, "light output ratio"),
        ("isym.ldt", 3, "symmetry indicator"),
    ] {
        let message = error_of(name);
        assert_eq!(line_named(&message), line, "{message}");
        assert!(message.contains(says), "{message}");
    }
}

#[test]
fn strings_parse_like_files_and_tables_build_directly() {
    let text = std::fs::read_to_string(data("bad/base.ies")).unwrap();
    let p = parse_ies(&text, "given.ies").unwrap();
    assert_eq!(p.file, "given.ies");
    assert!((p.distribution.candela(dir(45.0, 45.0)) - 65.0).abs() < 1e-9);
    let text = std::fs::read_to_string(data("bad/base.ldt")).unwrap();
    let p = parse_eulumdat(&text, "given.ldt").unwrap();
    assert!(relative_error(p.distribution.candela(dir(0.0, 45.0)), 100.0 * down(45.0)) < 1e-6);
    // An own table: C dependence in the frame, wrapping at 360.
    let d = CandelaDistribution::new(
        vec![0.0, 90.0],
        vec![0.0, 90.0, 180.0, 270.0],
        vec![
            vec![1.0, 1.0],
            vec![2.0, 2.0],
            vec![3.0, 3.0],
            vec![4.0, 4.0],
        ],
    )
    .unwrap();
    assert!((d.candela(dir(315.0, 30.0)) - 2.5).abs() < 1e-9);
    assert!((d.flux_lm() - 2.0 * PI * 2.5).abs() < 1e-9);
    assert!(CandelaDistribution::new(vec![90.0, 0.0], vec![0.0], vec![vec![1.0, 1.0]]).is_err());
}
