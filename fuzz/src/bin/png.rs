//! The png image reader that `radiosity compare` uses: the input as `input.png`, read by
//! `read_image`.
fn main() {
    let scratch = radiosity_fuzz::Scratch::new("png");
    afl::fuzz!(|data: &[u8]| {
        let path = scratch.write("input.png", data);
        let _ = radiosity::io::image_file::read_image(&path);
    });
}
