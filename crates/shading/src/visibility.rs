//! How local illumination asks about shadows without knowing the scene.

use crate::LightSample;

/// Answers whether a light sample reaches the shaded point. The renderer implements it
/// over its BVH (a shadow ray from the point toward the light).
pub trait Visibility {
    /// True when nothing blocks the way from the shaded point to the light of `sample`
    /// (`light_idx` indexes the light list given to the shading).
    fn is_unoccluded(&mut self, light_idx: usize, sample: &LightSample) -> bool;
}

/// Every light is visible: no shadows (for tests and analytic scenes).
pub struct Unoccluded;

impl Visibility for Unoccluded {
    fn is_unoccluded(&mut self, _light_idx: usize, _sample: &LightSample) -> bool {
        true
    }
}
