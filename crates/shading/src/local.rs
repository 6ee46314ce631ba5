//! The local illumination sum of the notes, term by term.

use glam::Vec3;

use crate::{Light, Model, Reflectance, Rgb, Units, Visibility, phong};

/// The shaded point: all vectors unit length and in one space.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurfacePoint {
    pub position: Vec3,
    /// Shading normal, on the viewer's side.
    pub normal: Vec3,
    pub to_viewer: Vec3,
}

/// The largest value one light's term may take: `f32::MAX / 2^20`, so that sums over
/// lights, samples and bounces stay finite. Larger values (intensities near 1e30 at
/// distances near zero) are clamped to it and counted in [`LocalTerms::n_clamped`].
pub const MAX_TERM: f32 = f32::MAX / 1048576.0;

/// The three terms of local illumination (Phong radiance, not physical radiance).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LocalTerms {
    pub ambient: Rgb,
    pub diffuse: Rgb,
    pub specular: Rgb,
    /// How many term values were clamped to [`MAX_TERM`].
    pub n_clamped: u32,
}

impl LocalTerms {
    pub fn total(&self) -> Rgb {
        self.ambient + self.diffuse + self.specular
    }
}

impl std::ops::AddAssign for LocalTerms {
    fn add_assign(&mut self, o: LocalTerms) {
        self.ambient += o.ambient;
        self.diffuse += o.diffuse;
        self.specular += o.specular;
        self.n_clamped += o.n_clamped;
    }
}

/// `Ia*ka + sum_L vis_L att_L (IdL kd max(N.L,0) + IsL ks spec)`, plus each light's own
/// ambient emission times ka and its attenuation.
///
/// A shadow ray is asked for only when the light can contribute: inside its cone and
/// range, in front of the surface (`N.L > 0`), and with a non-zero diffuse or specular
/// product.
pub fn local_illumination(
    surface: &SurfacePoint,
    reflectance: &Reflectance,
    lights: &[Light],
    ambient_light: Rgb,
    visibility: &mut impl Visibility,
) -> LocalTerms {
    let mut terms = LocalTerms { ambient: ambient_light * reflectance.ka, ..LocalTerms::default() };
    for (light_idx, light) in lights.iter().enumerate() {
        terms += light_contribution(surface, reflectance, light_idx, light, visibility);
    }
    terms
}

/// One light's share of [`local_illumination`] (without the scene's ambient light).
pub fn light_contribution(
    surface: &SurfacePoint,
    reflectance: &Reflectance,
    light_idx: usize,
    light: &Light,
    visibility: &mut impl Visibility,
) -> LocalTerms {
    let mut terms = LocalTerms::default();
    let Some(sample) = light.sample(surface.position) else {
        return terms;
    };
    // Viewer units: the light in watts; normalised ones (viewer units too) as it stands.
    let viewer = reflectance.units != Units::Classic;
    let watts = if reflectance.units == Units::Viewer { light.watts_per_unit as f64 } else { 1.0 };
    let att = sample.attenuation as f64 * watts;
    terms.ambient = scaled(light.ambient * reflectance.ka, att, &mut terms.n_clamped);

    let (n, l, v) = (surface.normal, sample.to_light, surface.to_viewer);
    let cos = phong::diffuse(n, l);
    if cos <= 0.0 {
        return terms;
    }
    let spec = phong::specular(reflectance.model, n, l, v, reflectance.shininess) as f64;
    let (diffuse_factor, specular_factor) = if viewer {
        let cos = cos as f64;
        (cos * std::f64::consts::FRAC_1_PI, spec * lobe_normalisation(reflectance) * cos)
    } else {
        (cos as f64, spec)
    };
    let diffuse = scaled(light.diffuse * reflectance.kd, att * diffuse_factor, &mut terms.n_clamped);
    let specular = scaled(light.specular * reflectance.ks, att * specular_factor, &mut terms.n_clamped);
    if diffuse.is_black() && specular.is_black() {
        return terms;
    }
    let share = visibility.light_share(light_idx, &sample);
    if share.is_black() {
        return terms;
    }
    // A share of 1 (an unblocked light) leaves the terms' bits as they are.
    terms.diffuse = diffuse * share;
    terms.specular = specular * share;
    terms
}

/// The factor that makes the specular lobe a normalised BRDF (its reflected energy at
/// normal incidence no more than ks): `(n+2)/(2π)` for Phong's `cos^n` of the mirror
/// angle (Lafortune and Willems 1994), `(n+8)/(8π)` for Blinn's of the halfway angle
/// (the approximation of Akenine-Möller, Haines and Hoffman, Real-Time Rendering, 3rd
/// ed., 2008).
fn lobe_normalisation(reflectance: &Reflectance) -> f64 {
    let n = reflectance.shininess as f64;
    match reflectance.model {
        Model::Phong => (n + 2.0) / (2.0 * std::f64::consts::PI),
        Model::Blinn => (n + 8.0) / (8.0 * std::f64::consts::PI),
    }
}

/// `color * factor` computed in f64 (a 1e30 light at 1e-15 m is 1e60) and clamped to
/// [`MAX_TERM`] per channel; a zero factor gives exact black, never `0 * inf`.
fn scaled(color: Rgb, factor: f64, n_clamped: &mut u32) -> Rgb {
    if factor == 0.0 {
        return Rgb::BLACK;
    }
    let mut clamp = |c: f32| {
        let v = c as f64 * factor;
        if v > MAX_TERM as f64 {
            *n_clamped += 1;
            MAX_TERM
        } else {
            v as f32
        }
    };
    Rgb::new(clamp(color.r), clamp(color.g), clamp(color.b))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{LightSample, Unoccluded};
    use proptest::prelude::*;

    struct CountingBlocker {
        asked: usize,
    }

    impl Visibility for CountingBlocker {
        fn light_share(&mut self, _: usize, _: &LightSample) -> Rgb {
            self.asked += 1;
            Rgb::BLACK
        }
    }

    /// Passes a fixed share of every light.
    struct Share(Rgb);

    impl Visibility for Share {
        fn light_share(&mut self, _: usize, _: &LightSample) -> Rgb {
            self.0
        }
    }

    /// A light seen through surfaces that pass a share of it (glTF's BLEND, tinted glass)
    /// gives that share of its diffuse and specular terms, channel by channel, and all of
    /// its ambient term (a light's ambient light is not shadowed); a share of 1 is the
    /// unblocked light to the bit.
    #[test]
    fn a_light_share_scales_the_shadowed_terms() {
        let light = Light { ambient: Rgb::grey(0.3), ..Light::point(Vec3::new(0.3, 0.2, 1.0), Rgb::grey(2.0)) };
        let lights = std::slice::from_ref(&light);
        let full = local_illumination(&up_surface(), &plastic(), lights, Rgb::BLACK, &mut Unoccluded);
        assert!(!full.diffuse.is_black() && !full.specular.is_black() && !full.ambient.is_black());
        let quarter = local_illumination(&up_surface(), &plastic(), lights, Rgb::BLACK, &mut Share(Rgb::grey(0.25)));
        assert_eq!(quarter.diffuse, full.diffuse * 0.25);
        assert_eq!(quarter.specular, full.specular * 0.25);
        assert_eq!(quarter.ambient, full.ambient);
        let tint = Rgb::new(1.0, 0.5, 0.0);
        let tinted = local_illumination(&up_surface(), &plastic(), lights, Rgb::BLACK, &mut Share(tint));
        assert_eq!(tinted.diffuse, Rgb::new(full.diffuse.r, full.diffuse.g * 0.5, 0.0));
        assert_eq!(local_illumination(&up_surface(), &plastic(), lights, Rgb::BLACK, &mut Share(Rgb::WHITE)), full);
        let none = local_illumination(&up_surface(), &plastic(), lights, Rgb::BLACK, &mut Share(Rgb::BLACK));
        assert_eq!((none.diffuse, none.specular), (Rgb::BLACK, Rgb::BLACK));
    }

    fn plastic() -> Reflectance {
        Reflectance {
            ka: Rgb::new(0.1, 0.2, 0.3),
            kd: Rgb::new(0.5, 0.4, 0.3),
            ks: Rgb::grey(0.5),
            shininess: 10.0,
            model: Model::Phong,
            units: Units::Classic,
        }
    }

    fn up_surface() -> SurfacePoint {
        SurfacePoint { position: Vec3::ZERO, normal: Vec3::Z, to_viewer: Vec3::Z }
    }

    /// Viewer units (../shared/BRIEF.md): a KHR light of 4·683 cd at 2 m, 45° off the
    /// normal, the viewer in the mirror direction (R = V, so the lobe's cosine is 1):
    /// E = 683·4/683/4 cos 45° = cos 45° W/m², diffuse kd E/π, specular
    /// ks (n+2)/(2π) E for Phong and ks (n+8)/(8π) E for Blinn (N = H there too), the
    /// ambient term Ia·ka as in classic units. The references are written out from the
    /// formulas in f64, not taken from the code.
    #[test]
    fn viewer_units_are_lambert_and_a_normalised_lobe_in_watts() {
        let l = Vec3::new(1.0, 0.0, 1.0).normalize();
        let mut light = Light::point(2.0 * l, Rgb::grey(4.0 * 683.0));
        light.watts_per_unit = crate::PHOTOMETRIC;
        let surface = SurfacePoint { position: Vec3::ZERO, normal: Vec3::Z, to_viewer: Vec3::new(-l.x, 0.0, l.z) };
        let e = std::f64::consts::FRAC_1_SQRT_2;
        let pi = std::f64::consts::PI;
        for (model, norm) in [(Model::Phong, 12.0 / (2.0 * pi)), (Model::Blinn, 18.0 / (8.0 * pi))] {
            let viewer = Reflectance { units: Units::Viewer, model, ..plastic() };
            let t =
                local_illumination(&surface, &viewer, std::slice::from_ref(&light), Rgb::grey(0.5), &mut Unoccluded);
            let close = |got: Rgb, want: [f64; 3]| {
                let got = [got.r, got.g, got.b];
                (0..3).all(|i| ((got[i] as f64 - want[i]) / want[i]).abs() < 1e-6)
            };
            assert!(close(t.diffuse, [0.5 * e / pi, 0.4 * e / pi, 0.3 * e / pi]), "{model:?}: {:?}", t.diffuse);
            assert!(close(t.specular, [0.5 * norm * e; 3]), "{model:?}: {:?}", t.specular);
            assert_eq!(t.ambient, Rgb::new(0.05, 0.1, 0.15));
            // Classic units see the same light as 683 times brighter, without 1/π.
            let classic = Reflectance { model, ..plastic() };
            let c = local_illumination(&surface, &classic, std::slice::from_ref(&light), Rgb::BLACK, &mut Unoccluded);
            assert!(close(c.diffuse, [0.5 * 683.0 * e, 0.4 * 683.0 * e, 0.3 * 683.0 * e]), "{:?}", c.diffuse);
            assert!(close(c.specular, [0.5 * 683.0; 3]), "{:?}", c.specular);
        }
    }

    /// Light straight above at 2 m with intensity 4: 1 arrives; N.L = 1, R = V, spec = 1.
    /// diffuse = kd, specular = ks, ambient = Ia*ka.
    #[test]
    fn every_term_exact_for_a_light_overhead() {
        let light = Light::point(Vec3::new(0.0, 0.0, 2.0), Rgb::grey(4.0));
        let t = local_illumination(&up_surface(), &plastic(), &[light], Rgb::grey(0.5), &mut Unoccluded);
        assert_eq!(t.ambient, Rgb::new(0.05, 0.1, 0.15));
        assert_eq!(t.diffuse, Rgb::new(0.5, 0.4, 0.3));
        assert_eq!(t.specular, Rgb::grey(0.5));
    }

    /// The notes' question: a yellow surface under blue light is black; under white it
    /// is yellow; a cyan surface under yellow light is green.
    #[test]
    fn notes_color_questions() {
        let shade = |light_color: Rgb, kd: Rgb| {
            let light = Light::point(Vec3::new(0.0, 0.0, 1.0), light_color);
            local_illumination(&up_surface(), &Reflectance::diffuse(kd), &[light], Rgb::BLACK, &mut Unoccluded).total()
        };
        let yellow = Rgb::new(0.8, 0.8, 0.0);
        assert_eq!(shade(Rgb::new(0.0, 0.0, 1.0), yellow), Rgb::BLACK);
        assert_eq!(shade(Rgb::WHITE, yellow), yellow);
        assert_eq!(shade(Rgb::new(1.0, 1.0, 0.0), Rgb::new(0.0, 1.0, 1.0)), Rgb::new(0.0, 1.0, 0.0));
    }

    #[test]
    fn separate_light_colors_multiply_their_own_terms() {
        let mut light = Light::point(Vec3::new(0.0, 0.0, 1.0), Rgb::BLACK);
        light.ambient = Rgb::new(1.0, 0.0, 0.0);
        light.diffuse = Rgb::new(0.0, 1.0, 0.0);
        light.specular = Rgb::new(0.0, 0.0, 1.0);
        let t = local_illumination(&up_surface(), &plastic(), &[light], Rgb::BLACK, &mut Unoccluded);
        assert_eq!(t.ambient, Rgb::new(0.1, 0.0, 0.0));
        assert_eq!(t.diffuse, Rgb::new(0.0, 0.4, 0.0));
        assert_eq!(t.specular, Rgb::new(0.0, 0.0, 0.5));
    }

    #[test]
    fn shadowed_light_leaves_only_ambient_and_no_ray_for_lights_behind() {
        let above = Light::point(Vec3::new(0.0, 0.0, 1.0), Rgb::WHITE);
        let below = Light::point(Vec3::new(0.0, 0.0, -1.0), Rgb::WHITE);
        let mut blocker = CountingBlocker { asked: 0 };
        let t = local_illumination(&up_surface(), &plastic(), &[above, below], Rgb::grey(1.0), &mut blocker);
        assert_eq!(t.total(), plastic().ka);
        assert_eq!(blocker.asked, 1, "the light below the surface must not cost a shadow ray");
    }

    #[test]
    fn black_surface_costs_no_shadow_ray() {
        let light = Light::point(Vec3::new(0.0, 0.0, 1.0), Rgb::WHITE);
        let mut blocker = CountingBlocker { asked: 0 };
        local_illumination(&up_surface(), &Reflectance::diffuse(Rgb::BLACK), &[light], Rgb::BLACK, &mut blocker);
        assert_eq!(blocker.asked, 0);
    }

    /// Intensities from 1e-30 to 1e30, at distances from 1e-20 to 1e20, give
    /// finite terms that never exceed MAX_TERM, and the clamp is counted.
    #[test]
    fn extreme_intensities_and_distances_stay_finite() {
        let mut clamped_somewhere = false;
        for intensity in [1e-30f32, 1e-10, 1.0, 1e10, 1e30] {
            for height in [1e-20f32, 1e-6, 1.0, 1e6, 1e20] {
                let light = Light::point(Vec3::new(0.0, 0.0, height), Rgb::grey(intensity));
                let t = local_illumination(&up_surface(), &plastic(), &[light], Rgb::BLACK, &mut Unoccluded);
                for c in [t.ambient, t.diffuse, t.specular] {
                    assert!(c.is_finite() && c.max_component() <= MAX_TERM, "I = {intensity}, d = {height}: {t:?}");
                }
                assert!(t.total().is_finite());
                clamped_somewhere |= t.n_clamped > 0;
                if intensity == 1.0 && height == 1.0 {
                    assert_eq!((t.diffuse, t.n_clamped), (plastic().kd, 0));
                }
            }
        }
        assert!(clamped_somewhere);
    }

    proptest! {
        /// Superposition: the sum over two lights equals the sum of each alone.
        #[test]
        fn lights_add(x1 in -3.0f32..3.0, y1 in -3.0f32..3.0, z1 in 0.1f32..3.0,
                      x2 in -3.0f32..3.0, y2 in -3.0f32..3.0, z2 in -3.0f32..3.0,
                      vx in -1.0f32..1.0, vy in -1.0f32..1.0) {
            let s = SurfacePoint { position: Vec3::ZERO, normal: Vec3::Z, to_viewer: Vec3::new(vx, vy, 1.0).normalize() };
            let a = Light::point(Vec3::new(x1, y1, z1), Rgb::new(1.0, 0.5, 0.2));
            let b = Light::spot(Vec3::new(x2, y2, z2), -Vec3::new(x2, y2, z2), 0.3, 0.6, Rgb::new(0.2, 0.5, 1.0));
            let both = local_illumination(&s, &plastic(), &[a.clone(), b.clone()], Rgb::BLACK, &mut Unoccluded).total();
            let sum = local_illumination(&s, &plastic(), &[a], Rgb::BLACK, &mut Unoccluded).total()
                + local_illumination(&s, &plastic(), &[b], Rgb::BLACK, &mut Unoccluded).total();
            prop_assert!((both - sum).max_component().abs() <= 1e-6 * sum.max_component().max(1.0));
            prop_assert!((sum - both).max_component().abs() <= 1e-6 * sum.max_component().max(1.0));
        }
    }

    #[test]
    fn total_is_the_sum_of_the_three_terms() {
        let t = LocalTerms {
            ambient: Rgb::new(1.0, 2.0, 3.0),
            diffuse: Rgb::new(0.5, 0.5, 0.5),
            specular: Rgb::new(0.25, 0.0, 1.0),
            n_clamped: 0,
        };
        assert_eq!(t.total(), Rgb::new(1.75, 2.5, 4.5));
    }

    /// A point light of 8 cd at 2 m, 60 degrees off the normal: E = 8/4 * cos 60 = 1, so
    /// the diffuse term is kd exactly as 1/d^2 and N.L multiply. Seen from straight
    /// above, R.V = cos 60 = 0.5 and the lobe with n = 10 is 0.5^10, so the specular
    /// term is ks * 8/4 * 0.5^10 = 9.765625e-4 (grey ks 0.5).
    #[test]
    fn diffuse_and_specular_scale_with_falloff_and_cosine() {
        let l = Vec3::new(3f32.sqrt() / 2.0, 0.5, 0.0);
        let light = Light::point(2.0 * l, Rgb::grey(8.0));
        let surface = SurfacePoint { position: Vec3::ZERO, normal: Vec3::Y, to_viewer: Vec3::Y };
        let t = light_contribution(&surface, &plastic(), 0, &light, &mut Unoccluded);
        let kd = plastic().kd;
        assert!((t.diffuse - kd).to_array().iter().all(|d| d.abs() < 1e-6), "{:?}", t.diffuse);
        assert!((t.specular.r / 9.765625e-4 - 1.0).abs() < 1e-5, "{:?}", t.specular);
    }

    #[test]
    fn a_term_of_exactly_max_term_is_not_clamped() {
        let mut n = 0;
        assert_eq!(scaled(Rgb::grey(MAX_TERM), 1.0, &mut n), Rgb::grey(MAX_TERM));
        assert_eq!(n, 0);
        assert_eq!(scaled(Rgb::grey(MAX_TERM), 2.0, &mut n), Rgb::grey(MAX_TERM));
        assert_eq!(n, 3);
    }
}
