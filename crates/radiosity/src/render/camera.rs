//! Pinhole camera rays.

use crate::scene::Camera;
use glam::DVec3;

/// Generates primary rays for an image of the given size.
#[derive(Clone, Copy, Debug)]
pub struct RayGenerator {
    eye: DVec3,
    forward: DVec3,
    right: DVec3,
    up: DVec3,
    half_height: f64,
    half_width: f64,
    width: f64,
    height: f64,
}

impl RayGenerator {
    /// Rays of `camera` for an image of `width` × `height` pixels.
    pub fn new(camera: &Camera, width: usize, height: usize) -> RayGenerator {
        let forward = (camera.target - camera.eye).normalize();
        // Right-handed: with forward +z and up +y, image right is −x (as in the Cornell box).
        let right = forward.cross(camera.up).normalize();
        let up = right.cross(forward);
        let half_height = (camera.fov_y_degrees.to_radians() * 0.5).tan();
        RayGenerator {
            eye: camera.eye,
            forward,
            right,
            up,
            half_height,
            half_width: half_height * width as f64 / height as f64,
            width: width as f64,
            height: height as f64,
        }
    }

    /// Where every ray starts: the camera's eye, in metres.
    pub fn eye(&self) -> DVec3 {
        self.eye
    }

    /// Unit direction through image position (x, y) in pixels, (0, 0) the top-left corner.
    pub fn direction(&self, x: f64, y: f64) -> DVec3 {
        let sx = (2.0 * x / self.width - 1.0) * self.half_width;
        let sy = (1.0 - 2.0 * y / self.height) * self.half_height;
        (self.forward + self.right * sx + self.up * sy).normalize()
    }
}
