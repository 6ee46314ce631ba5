//! Cameras: glTF perspective and orthographic projections checked and placed by their
//! node's transform.

use glam::Mat4;

use super::Loader;
use crate::camera::{Camera, Projection};
use crate::error::LoadError;

impl Loader<'_> {
    /// The camera of node `what` placed by `world` (render from camera).
    pub(super) fn camera(&self, camera: &gltf::Camera, world: &Mat4, what: &str) -> Result<Camera, LoadError> {
        let name = camera.name().unwrap_or("camera").to_string();
        let (projection, aspect) = match camera.projection() {
            gltf::camera::Projection::Perspective(p) => {
                let yfov = p.yfov();
                if !(yfov > 0.0 && yfov < std::f32::consts::PI) {
                    return Err(self.invalid(what, format!("camera yfov {yfov} is not in (0, pi)")));
                }
                (Projection::Perspective { yfov }, p.aspect_ratio().filter(|a| a.is_finite() && *a > 0.0))
            }
            gltf::camera::Projection::Orthographic(o) => {
                let (xmag, ymag) = (o.xmag().abs(), o.ymag().abs());
                if !(ymag > 0.0 && ymag.is_finite()) {
                    return Err(self.invalid(what, format!("orthographic ymag {} is not positive", o.ymag())));
                }
                (Projection::Orthographic { ymag }, Some(xmag / ymag).filter(|a| a.is_finite() && *a > 0.0))
            }
        };
        Camera::from_transform(name, world, projection, aspect)
            .ok_or_else(|| self.invalid(what, "camera transform is degenerate"))
    }
}

#[cfg(test)]
mod tests {
    use super::super::load_slice;
    use super::super::test_files::triangle_file;

    /// `--camera I` counts camera nodes in document order, depth first.
    #[test]
    fn cameras_come_in_document_order() {
        let nodes =
            r#"[{"mesh": 0, "children": [1, 3]}, {"camera": 0, "children": [2]}, {"camera": 1}, {"camera": 2}]"#;
        let extra = r#", "cameras": [
            {"name": "first", "type": "perspective", "perspective": {"yfov": 0.5, "znear": 0.1}},
            {"name": "second", "type": "orthographic", "orthographic": {"xmag": 1, "ymag": 1, "znear": 0.1, "zfar": 10}},
            {"name": "third", "type": "perspective", "perspective": {"yfov": 0.7, "znear": 0.1}}]"#;
        let scene = load_slice(&triangle_file(nodes, extra), "t.gltf", None).unwrap();
        let names: Vec<&str> = scene.cameras.iter().map(|c| c.name.as_str()).collect();
        assert_eq!(names, ["first", "second", "third"]);
    }
}
