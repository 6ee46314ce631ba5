//! Linear RGB triples: reflectances (unitless), light intensities and radiance.
//! Light times surface is the component-wise product; lights add.

use std::ops::{Add, AddAssign, Div, Mul, MulAssign, Sub};

/// A linear RGB triple. Not clamped: radiance has no upper bound. Laid out as three
/// f32 in this order (`repr(C)`), so that a film of them can be read as floats.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[repr(C)]
pub struct Rgb {
    pub r: f32,
    pub g: f32,
    pub b: f32,
}

impl Rgb {
    pub const BLACK: Rgb = Rgb::new(0.0, 0.0, 0.0);
    pub const WHITE: Rgb = Rgb::new(1.0, 1.0, 1.0);

    pub const fn new(r: f32, g: f32, b: f32) -> Self {
        Self { r, g, b }
    }

    pub const fn grey(v: f32) -> Self {
        Self::new(v, v, v)
    }

    pub fn from_array([r, g, b]: [f32; 3]) -> Self {
        Self::new(r, g, b)
    }

    pub fn to_array(self) -> [f32; 3] {
        [self.r, self.g, self.b]
    }

    pub fn is_black(self) -> bool {
        self.r == 0.0 && self.g == 0.0 && self.b == 0.0
    }

    pub fn is_finite(self) -> bool {
        self.r.is_finite() && self.g.is_finite() && self.b.is_finite()
    }

    pub fn max_component(self) -> f32 {
        self.r.max(self.g).max(self.b)
    }

    /// The mean of the three channels (1 for white, exactly).
    pub fn mean(self) -> f32 {
        (self.r + self.g + self.b) / 3.0
    }

    /// Rec. 709 luminance of a linear color.
    pub fn luminance(self) -> f32 {
        0.2126 * self.r + 0.7152 * self.g + 0.0722 * self.b
    }

    pub fn map(self, f: impl Fn(f32) -> f32) -> Self {
        Self::new(f(self.r), f(self.g), f(self.b))
    }
}

impl Add for Rgb {
    type Output = Rgb;
    fn add(self, o: Rgb) -> Rgb {
        Rgb::new(self.r + o.r, self.g + o.g, self.b + o.b)
    }
}

impl AddAssign for Rgb {
    fn add_assign(&mut self, o: Rgb) {
        *self = *self + o;
    }
}

impl Sub for Rgb {
    type Output = Rgb;
    fn sub(self, o: Rgb) -> Rgb {
        Rgb::new(self.r - o.r, self.g - o.g, self.b - o.b)
    }
}

/// Component-wise product: light times surface.
impl Mul for Rgb {
    type Output = Rgb;
    fn mul(self, o: Rgb) -> Rgb {
        Rgb::new(self.r * o.r, self.g * o.g, self.b * o.b)
    }
}

impl MulAssign for Rgb {
    fn mul_assign(&mut self, o: Rgb) {
        *self = *self * o;
    }
}

impl Mul<f32> for Rgb {
    type Output = Rgb;
    fn mul(self, s: f32) -> Rgb {
        Rgb::new(self.r * s, self.g * s, self.b * s)
    }
}

impl Mul<Rgb> for f32 {
    type Output = Rgb;
    fn mul(self, c: Rgb) -> Rgb {
        c * self
    }
}

impl Div<f32> for Rgb {
    type Output = Rgb;
    fn div(self, s: f32) -> Rgb {
        Rgb::new(self.r / s, self.g / s, self.b / s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The notes' color products: light x surface, component by component.
    #[test]
    fn light_times_surface_is_component_wise() {
        let yellow_surface = Rgb::new(0.8, 0.8, 0.0);
        assert_eq!(Rgb::WHITE * yellow_surface, Rgb::new(0.8, 0.8, 0.0));
        let yellow_light = Rgb::new(1.0, 1.0, 0.0);
        let cyan_surface = Rgb::new(0.0, 1.0, 1.0);
        assert_eq!(yellow_light * cyan_surface, Rgb::new(0.0, 1.0, 0.0));
        let blue_light = Rgb::new(0.0, 0.0, 1.0);
        assert_eq!(blue_light * yellow_surface, Rgb::BLACK);
        let red_light = Rgb::new(1.0, 0.0, 0.0);
        assert_eq!(red_light * yellow_surface, Rgb::new(0.8, 0.0, 0.0));
        let green_light = Rgb::new(0.0, 1.0, 0.0);
        assert_eq!(green_light * Rgb::new(0.8, 0.0, 0.0), Rgb::BLACK);
    }

    #[test]
    fn lights_add() {
        assert_eq!(Rgb::new(1.0, 0.0, 0.0) + Rgb::new(0.0, 1.0, 0.0), Rgb::new(1.0, 1.0, 0.0));
    }

    #[test]
    fn conversions_and_predicates() {
        let c = Rgb::new(0.25, 2.0, -3.0);
        assert_eq!(Rgb::from_array([0.25, 2.0, -3.0]), c);
        assert_eq!(c.to_array(), [0.25, 2.0, -3.0]);
        assert!(c.is_finite());
        for bad in [Rgb::new(f32::NAN, 0.0, 0.0), Rgb::new(0.0, f32::INFINITY, 0.0), Rgb::new(0.0, 0.0, -f32::INFINITY)]
        {
            assert!(!bad.is_finite(), "{bad:?}");
        }
        assert_eq!(Rgb::new(0.5, 3.0, 1.0).max_component(), 3.0);
        assert_eq!(c.map(|v| v * 2.0), Rgb::new(0.5, 4.0, -6.0));
        // Rec. 709: 0.2126 * 2 + 0.7152 * 3 + 0.0722 * 5 = 2.9318.
        assert!((Rgb::new(2.0, 3.0, 5.0).luminance() - 2.9318).abs() < 1e-6);
    }

    #[test]
    fn arithmetic_is_component_wise() {
        let (a, b) = (Rgb::new(1.0, 2.0, 4.0), Rgb::new(0.5, 3.0, 8.0));
        assert_eq!(a - b, Rgb::new(0.5, -1.0, -4.0));
        let mut m = a;
        m *= b;
        assert_eq!(m, Rgb::new(0.5, 6.0, 32.0));
        assert_eq!(a * 3.0, Rgb::new(3.0, 6.0, 12.0));
        assert_eq!(3.0 * a, Rgb::new(3.0, 6.0, 12.0));
        assert_eq!(a / 4.0, Rgb::new(0.25, 0.5, 1.0));
    }
}
