//! How local illumination asks about shadows without knowing the scene.

use crate::LightSample;

/// Answers how much of a light sample reaches the shaded point. The renderer implements
/// it over its BVH (a shadow ray from the point toward the light).
pub trait Visibility {
    /// The share of the light of `sample` that reaches the shaded point (`light_idx`
    /// indexes the light list given to the shading): 1 when nothing blocks the way, 0
    /// when something does, and between for a way through surfaces that pass part of
    /// the light (glTF's alpha BLEND).
    fn light_share(&mut self, light_idx: usize, sample: &LightSample) -> f32;
}

/// Every light is visible: no shadows (for tests and analytic scenes).
pub struct Unoccluded;

impl Visibility for Unoccluded {
    fn light_share(&mut self, _light_idx: usize, _sample: &LightSample) -> f32 {
        1.0
    }
}
