//! Rebuilds the program when the viewer's page changes: `include_dir!` embeds
//! `assets/viewer/`, and cargo does not otherwise know that the crate reads it.

fn main() {
    println!("cargo:rerun-if-changed=assets/viewer");
}
