//! The orbit camera: a target point, yaw and pitch around it, a distance. The basis comes from
//! yaw alone (right = (cos yaw, 0, −sin yaw)), so looking straight down is exact and orbiting
//! never flips. Pixel coordinates have their origin at the viewport's top-left.

use glam::{Mat4, Vec3, Vec4};
use serde::{Deserialize, Serialize};

use super::pick::Ray;
use crate::scene::{Object, Scene};

/// The preset views (`editroom render --view`, keys T/F/I in the app).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ViewPreset {
    Top,
    Front,
    Iso,
}

impl std::str::FromStr for ViewPreset {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "top" => Ok(ViewPreset::Top),
            "front" => Ok(ViewPreset::Front),
            "iso" => Ok(ViewPreset::Iso),
            _ => Err(format!("unknown view \"{s}\" (expected top, front or iso)")),
        }
    }
}

pub const MIN_PITCH: f32 = -10.0 * std::f32::consts::PI / 180.0;
pub const MAX_PITCH: f32 = std::f32::consts::FRAC_PI_2;
pub const MIN_DISTANCE: f32 = 0.3;
pub const MAX_DISTANCE: f32 = 80.0;

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct OrbitCamera {
    pub target: [f32; 3],
    /// Radians; 0 looks from the front (+z) toward the back wall, positive turns the eye
    /// toward +x.
    pub yaw: f32,
    /// Radians above the horizon, in `[MIN_PITCH, π/2]`.
    pub pitch: f32,
    pub distance: f32,
    /// Vertical field of view in radians.
    pub fov_y: f32,
}

impl Default for OrbitCamera {
    fn default() -> Self {
        OrbitCamera { target: [0.0, 0.8, 0.0], yaw: 0.6, pitch: 0.6, distance: 7.0, fov_y: 45f32.to_radians() }
    }
}

impl OrbitCamera {
    pub fn target(&self) -> Vec3 {
        Vec3::from(self.target)
    }

    /// Unit vector from the target toward the eye.
    pub fn back(&self) -> Vec3 {
        let (sy, cy) = self.yaw.sin_cos();
        let (sp, cp) = self.pitch.sin_cos();
        Vec3::new(cp * sy, sp, cp * cy)
    }

    pub fn eye(&self) -> Vec3 {
        self.target() + self.back() * self.distance
    }

    pub fn forward(&self) -> Vec3 {
        -self.back()
    }

    pub fn right(&self) -> Vec3 {
        let (sy, cy) = self.yaw.sin_cos();
        Vec3::new(cy, 0.0, -sy)
    }

    pub fn up(&self) -> Vec3 {
        self.right().cross(self.forward()).normalize()
    }

    pub fn view(&self) -> Mat4 {
        Mat4::look_to_rh(self.eye(), self.forward(), self.up())
    }

    pub fn near_far(&self) -> (f32, f32) {
        ((self.distance * 0.02).clamp(0.02, 0.5), self.distance * 4.0 + 30.0)
    }

    pub fn projection(&self, aspect: f32) -> Mat4 {
        let (n, f) = self.near_far();
        Mat4::perspective_rh(self.fov_y, aspect.max(1e-3), n, f)
    }

    pub fn view_proj(&self, width: f32, height: f32) -> Mat4 {
        self.projection(width / height.max(1.0)) * self.view()
    }

    /// Turns by a mouse drag of `(dx, dy)` pixels: right drag turns the room right, down
    /// drag raises the eye. Pitch is clamped, never wrapped.
    pub fn orbit(&mut self, dx: f32, dy: f32) {
        const SPEED: f32 = 0.008;
        self.yaw = (self.yaw - dx * SPEED).rem_euclid(std::f32::consts::TAU);
        self.pitch = (self.pitch + dy * SPEED).clamp(MIN_PITCH, MAX_PITCH);
    }

    /// Moves the target so the point under the cursor follows a drag of `(dx, dy)` pixels in a
    /// viewport `height` pixels tall.
    pub fn pan(&mut self, dx: f32, dy: f32, height: f32) {
        let per_px = 2.0 * self.distance * (self.fov_y / 2.0).tan() / height.max(1.0);
        let t = self.target() - self.right() * dx * per_px + self.up() * dy * per_px;
        self.target = t.to_array();
    }

    /// Zooms by `factor` (< 1 moves closer).
    pub fn zoom(&mut self, factor: f32) {
        if factor.is_finite() && factor > 0.0 {
            self.distance = (self.distance * factor).clamp(MIN_DISTANCE, MAX_DISTANCE);
        }
    }

    /// The distance at which a sphere of `radius` fills the view of aspect `aspect`.
    pub fn fit_distance(&self, radius: f32, aspect: f32) -> f32 {
        let half_v = self.fov_y / 2.0;
        let half_h = (half_v.tan() * aspect).atan();
        (radius / half_v.min(half_h).sin()).clamp(MIN_DISTANCE, MAX_DISTANCE)
    }

    /// A preset view of the whole room.
    pub fn preset(scene: &Scene, view: ViewPreset, aspect: f32) -> OrbitCamera {
        let mut c = OrbitCamera::default();
        c.set_preset(scene, view, aspect);
        c
    }

    pub fn set_preset(&mut self, scene: &Scene, view: ViewPreset, aspect: f32) {
        let (lo, hi) = scene.room.floor_bounds();
        let (cx, cz) = ((lo[0] + hi[0]) / 2.0, (lo[1] + hi[1]) / 2.0);
        let (hx, hz) = ((hi[0] - lo[0]) / 2.0 + 0.15, (hi[1] - lo[1]) / 2.0 + 0.15);
        let h = scene.room.height();
        // A narrower lens from above keeps the plan undistorted; the others see more.
        self.fov_y = if view == ViewPreset::Top { 30f32.to_radians() } else { 45f32.to_radians() };
        match view {
            ViewPreset::Top => self.frame_top([lo[0] - 0.15, lo[1] - 0.15], [hi[0] + 0.15, hi[1] + 0.15], h, aspect),
            ViewPreset::Front => {
                self.yaw = 0.0;
                self.pitch = 18f32.to_radians();
                self.target = [cx, h * 0.35, cz];
                let r = (hx * hx + hz * hz * 0.25 + h * h * 0.2).sqrt();
                self.distance = self.fit_distance(r, aspect) + hz;
            }
            ViewPreset::Iso => {
                self.yaw = 35f32.to_radians();
                self.pitch = 38f32.to_radians();
                self.target = [cx, h * 0.2, cz];
                let r = (hx * hx + hz * hz + (h * 0.5) * (h * 0.5)).sqrt();
                self.distance = self.fit_distance(r * 0.92, aspect);
            }
        }
    }

    /// Looks straight down on the floor rectangle `lo`–`hi` (`[x, z]`, metres) so that it fills
    /// a view of aspect `aspect`, from above a room `height` tall: x across the view, z along it.
    pub fn frame_top(&mut self, lo: [f32; 2], hi: [f32; 2], height: f32, aspect: f32) {
        self.fov_y = 30f32.to_radians();
        self.yaw = 0.0;
        self.pitch = MAX_PITCH;
        self.target = [(lo[0] + hi[0]) / 2.0, 0.0, (lo[1] + hi[1]) / 2.0];
        let (hx, hz) = ((hi[0] - lo[0]) / 2.0, (hi[1] - lo[1]) / 2.0);
        let tv = (self.fov_y / 2.0).tan();
        let th = tv * aspect.max(1e-3);
        self.distance = ((hx / th).max(hz / tv) * 1.04 + height).clamp(MIN_DISTANCE, MAX_DISTANCE);
    }

    /// Looks at an object from the current direction, close enough to fill most of the view.
    pub fn focus(&mut self, o: &Object, aspect: f32) {
        self.target = o.position;
        let r = 0.5 * (o.size[0] * o.size[0] + o.size[1] * o.size[1] + o.size[2] * o.size[2]).sqrt();
        self.distance = self.fit_distance(r * 1.4, aspect);
    }

    /// The world-space ray through pixel `(px, py)` of a `width × height` viewport.
    pub fn ray(&self, px: f32, py: f32, width: f32, height: f32) -> Ray {
        let inv = self.view_proj(width, height).inverse();
        let nx = 2.0 * px / width.max(1.0) - 1.0;
        let ny = 1.0 - 2.0 * py / height.max(1.0);
        let near = inv * Vec4::new(nx, ny, 0.0, 1.0);
        let far = inv * Vec4::new(nx, ny, 1.0, 1.0);
        let (n, f) = (near.truncate() / near.w, far.truncate() / far.w);
        Ray { origin: n, dir: (f - n).normalize() }
    }

    /// The pixel `(x, y)` and depth (0 near … 1 far) of a world point, or `None` behind the eye.
    pub fn project(&self, p: [f32; 3], width: f32, height: f32) -> Option<[f32; 3]> {
        let c = self.view_proj(width, height) * Vec4::new(p[0], p[1], p[2], 1.0);
        if c.w <= 1e-6 {
            return None;
        }
        let ndc = c.truncate() / c.w;
        Some([(ndc.x + 1.0) / 2.0 * width, (1.0 - ndc.y) / 2.0 * height, ndc.z])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn top_view_has_x_right_and_back_wall_up() {
        let mut c = OrbitCamera { pitch: MAX_PITCH, yaw: 0.0, target: [0.0; 3], distance: 10.0, ..Default::default() };
        let (w, h) = (800.0, 600.0);
        let centre = c.project([0.0, 0.0, 0.0], w, h).unwrap();
        assert!((centre[0] - 400.0).abs() < 1e-3 && (centre[1] - 300.0).abs() < 1e-3);
        let right = c.project([1.0, 0.0, 0.0], w, h).unwrap();
        assert!(right[0] > centre[0] + 10.0 && (right[1] - centre[1]).abs() < 1e-3);
        let back = c.project([0.0, 0.0, -1.0], w, h).unwrap();
        assert!(back[1] < centre[1] - 10.0 && (back[0] - centre[0]).abs() < 1e-3);
        // Orbiting past the top clamps instead of flipping.
        c.orbit(0.0, 500.0);
        assert_eq!(c.pitch, MAX_PITCH);
        assert!(c.up().dot(Vec3::new(0.0, 0.0, -1.0)) > 0.99);
    }

    #[test]
    fn ray_through_projected_pixel_passes_through_point() {
        let c = OrbitCamera { target: [0.5, 0.7, -0.2], yaw: 0.9, pitch: 0.5, distance: 6.0, ..Default::default() };
        let (w, h) = (1280.0, 800.0);
        for p in [[0.0, 0.5, 0.0], [1.5, 0.2, -1.2], [-2.0, 2.0, 1.0]] {
            let px = c.project(p, w, h).unwrap();
            let r = c.ray(px[0], px[1], w, h);
            let to = Vec3::from(p) - r.origin;
            let off = (to - r.dir * to.dot(r.dir)).length();
            assert!(off < 1e-3, "{p:?}: {off}");
        }
    }

    #[test]
    fn orbit_and_pan_keep_a_valid_basis() {
        let mut c = OrbitCamera::default();
        for i in 0..200 {
            c.orbit(37.0, if i % 2 == 0 { 45.0 } else { -60.0 });
            let (r, u, f) = (c.right(), c.up(), c.forward());
            assert!(r.dot(u).abs() < 1e-4 && r.dot(f).abs() < 1e-4 && u.dot(f).abs() < 1e-4);
            assert!(u.y >= -1e-4, "camera upside down at pitch {}", c.pitch);
        }
        let before = c.target();
        c.pan(100.0, 0.0, 800.0);
        assert!((c.target() - before).dot(c.right()) < 0.0);
        c.zoom(1e9);
        assert_eq!(c.distance, MAX_DISTANCE);
    }
}
