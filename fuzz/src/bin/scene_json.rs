//! The JSON scene reader: the input as `input.json`, read by `load_scene` (UTF-8 and BOM
//! handling, JSON, validation of surfaces, materials, lights and cameras), then meshed.
fn main() {
    let scratch = radiosity_fuzz::Scratch::new("scene_json");
    afl::fuzz!(|data: &[u8]| {
        let path = scratch.write("input.json", data);
        if let Ok(scene) = radiosity::io::scene_file::load_scene(&path) {
            radiosity_fuzz::mesh_small(&scene);
        }
    });
}
