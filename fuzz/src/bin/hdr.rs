//! The hdr image reader that `radiosity compare` uses: the input as `input.hdr`, read by
//! `read_image`.
fn main() {
    let scratch = radiosity_fuzz::Scratch::new("hdr");
    afl::fuzz!(|data: &[u8]| {
        let path = scratch.write("input.hdr", data);
        let _ = radiosity::io::image_file::read_image(&path);
    });
}
