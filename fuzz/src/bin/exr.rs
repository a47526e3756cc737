//! The exr image reader that `radiosity compare` uses: the input as `input.exr`, read by
//! `read_image`.
fn main() {
    let scratch = radiosity_fuzz::Scratch::new("exr");
    afl::fuzz!(|data: &[u8]| {
        let path = scratch.write("input.exr", data);
        let _ = radiosity::io::image_file::read_image(&path);
    });
}
