//! The glTF reader on a .glb file: the input as `input.glb`, read as a scene by `load_scene`
//! (container, buffers, accessors, nodes, materials, lights), then meshed.
fn main() {
    let scratch = radiosity_fuzz::Scratch::new("glb");
    afl::fuzz!(|data: &[u8]| {
        let path = scratch.write("input.glb", data);
        if let Ok(scene) = radiosity::io::scene_file::load_scene(&path) {
            radiosity_fuzz::mesh_small(&scene);
        }
    });
}
