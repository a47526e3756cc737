//! The OBJ and MTL readers: the input is an OBJ, then `\n#--- input.mtl ---\n`, then an MTL,
//! written as `input.obj` and `input.mtl` (the seeds say `mtllib input.mtl`), read as a scene
//! by `load_scene` (import, clean-up, assembly into surfaces), then meshed.
fn main() {
    let scratch = radiosity_fuzz::Scratch::new("obj_mtl");
    afl::fuzz!(|data: &[u8]| {
        let (obj, mtl) = radiosity_fuzz::split_obj_mtl(data);
        scratch.write("input.mtl", mtl);
        let path = scratch.write("input.obj", obj);
        if let Ok(scene) = radiosity::io::scene_file::load_scene(&path) {
            radiosity_fuzz::mesh_small(&scene);
        }
    });
}
