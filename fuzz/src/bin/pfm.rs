//! The pfm image reader that `radiosity compare` uses: the input as `input.pfm`, read by
//! `read_image`.
fn main() {
    let scratch = radiosity_fuzz::Scratch::new("pfm");
    afl::fuzz!(|data: &[u8]| {
        let path = scratch.write("input.pfm", data);
        let _ = radiosity::io::image_file::read_image(&path);
    });
}
