//! How local illumination asks about shadows without knowing the scene.

use crate::{LightSample, Rgb};

/// Answers how much of a light sample reaches the shaded point. The renderer implements
/// it over its BVH (a shadow ray from the point toward the light).
pub trait Visibility {
    /// The share of the light of `sample` that reaches the shaded point, per channel
    /// (`light_idx` indexes the light list given to the shading): white when nothing
    /// blocks the way, black when something does, and between for a way through
    /// surfaces that pass part of the light (glTF's alpha BLEND; tinted glass).
    fn light_share(&mut self, light_idx: usize, sample: &LightSample) -> Rgb;
}

/// Every light is visible: no shadows (for tests and analytic scenes).
pub struct Unoccluded;

impl Visibility for Unoccluded {
    fn light_share(&mut self, _light_idx: usize, _sample: &LightSample) -> Rgb {
        Rgb::WHITE
    }
}
