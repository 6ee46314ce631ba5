//! Node animations sampled at one time (`--time T`, in seconds), as glTF 2.0 defines them
//! (section 3.11 and Appendix C of the specification): channels that target a node's
//! translation, rotation, scale or morph-target weights, interpolated LINEAR (slerp for
//! rotations), STEP or CUBICSPLINE (cubic Hermite splines with the file's tangents).
//!
//! - Every animation in the file applies at once; where two channels target the same
//!   property of the same node, the later one (in document order) wins.
//! - A time before a sampler's first key takes the first key's value, one after its last
//!   key the last key's value.
//! - A node given as a matrix is decomposed into translation, rotation and scale when a
//!   channel animates it (the specification allows animating TRS nodes only), with a note.
//! - Without a time nothing is read here: the nodes keep their own transforms and weights.

use glam::{DMat4, DQuat, DVec3, DVec4, Mat4};
use gltf::animation::{Interpolation, Property};

use super::Loader;
use crate::error::LoadError;

/// Each node's local transform and morph weights at the loader's time (the file's own, the
/// rest pose, without one), indexed by node.
pub(super) struct NodePoses {
    /// parent_from_node, as composed by the node walk.
    pub locals: Vec<DMat4>,
    /// The morph weights an animation set, or `None` where the node's (else its mesh's)
    /// own weights apply.
    pub weights: Vec<Option<Vec<f32>>>,
}

/// What the channels set on one node; `None` keeps the node's own value.
#[derive(Clone, Debug, Default)]
struct Animated {
    translation: Option<DVec3>,
    rotation: Option<DQuat>,
    scale: Option<DVec3>,
    weights: Option<Vec<f32>>,
}

/// One sampler's keys, read and checked.
struct Keys {
    /// Key times in seconds, finite and non-decreasing.
    times: Vec<f64>,
    /// The output values, `width` per element; CUBICSPLINE stores three elements a key
    /// (in-tangent, value, out-tangent).
    values: Vec<f64>,
    width: usize,
    interpolation: Interpolation,
}

impl Keys {
    /// Element `e` of the output (`width` values).
    fn element(&self, e: usize) -> &[f64] {
        &self.values[e * self.width..][..self.width]
    }

    /// The value of key `k` (the middle element of a CUBICSPLINE key).
    fn value(&self, k: usize) -> &[f64] {
        match self.interpolation {
            Interpolation::CubicSpline => self.element(3 * k + 1),
            Interpolation::Linear | Interpolation::Step => self.element(k),
        }
    }

    /// The value at `time`, component by component; `slerp` interpolates LINEAR keys as
    /// unit quaternions.
    fn sample(&self, time: f64, slerp: bool) -> Vec<f64> {
        // Keys at or before `time`; the interval is [k - 1, k].
        let k = self.times.partition_point(|&t| t <= time);
        if k == 0 {
            return self.value(0).to_vec();
        }
        if k == self.times.len() {
            return self.value(k - 1).to_vec();
        }
        let (t0, t1) = (self.times[k - 1], self.times[k]);
        // t0 <= time < t1, so the interval is not empty.
        let u = (time - t0) / (t1 - t0);
        let (v0, v1) = (self.value(k - 1), self.value(k));
        match self.interpolation {
            Interpolation::Step => v0.to_vec(),
            Interpolation::Linear if slerp => {
                let q = |v: &[f64]| DVec4::new(v[0], v[1], v[2], v[3]).normalize();
                slerp_unit(q(v0), q(v1), u).to_array().to_vec()
            }
            Interpolation::Linear => v0.iter().zip(v1).map(|(a, b)| a + u * (b - a)).collect(),
            Interpolation::CubicSpline => {
                // p(u) = (2u³ - 3u² + 1) v0 + td (u³ - 2u² + u) b0 + (-2u³ + 3u²) v1
                //        + td (u³ - u²) a1, with b0 the out-tangent of the first key and
                // a1 the in-tangent of the second, both scaled by the interval td.
                let td = t1 - t0;
                let (u2, u3) = (u * u, u * u * u);
                let (h00, h10, h01, h11) =
                    (2.0 * u3 - 3.0 * u2 + 1.0, u3 - 2.0 * u2 + u, -2.0 * u3 + 3.0 * u2, u3 - u2);
                let b0 = self.element(3 * (k - 1) + 2);
                let a1 = self.element(3 * k);
                (0..self.width).map(|c| h00 * v0[c] + td * h10 * b0[c] + h01 * v1[c] + td * h11 * a1[c]).collect()
            }
        }
    }
}

/// Spherical linear interpolation from unit quaternion `a` to `b` along the shorter arc
/// (`b` is negated when the two are more than 90° apart in 4D); nearly equal ones are
/// interpolated linearly and normalized, where the sine in the division vanishes.
fn slerp_unit(a: DVec4, b: DVec4, u: f64) -> DVec4 {
    let (b, cos) = if a.dot(b) < 0.0 { (-b, -a.dot(b)) } else { (b, a.dot(b)) };
    if cos > 0.9995 {
        return a.lerp(b, u).normalize();
    }
    let angle = cos.min(1.0).acos();
    (a * ((1.0 - u) * angle).sin() + b * (u * angle).sin()) / angle.sin()
}

impl Loader<'_> {
    /// Every node's local transform and morph weights at `self.options.time`: the
    /// animations sampled at that time, or the file's own values without one.
    ///
    /// # Errors
    /// A [`LoadError`] naming the accessor or channel whose keys are malformed (times
    /// not finite or decreasing, counts that do not match, a zero rotation, values not
    /// finite), or a weights channel whose count does not match the node's morph targets.
    pub(super) fn node_poses(&self, notes: &mut Vec<String>) -> Result<NodePoses, LoadError> {
        let own = |node: &gltf::Node| Mat4::from_cols_array_2d(&node.transform().matrix()).as_dmat4();
        let mut locals: Vec<DMat4> = self.doc.nodes().map(|n| own(&n)).collect();
        let mut weights: Vec<Option<Vec<f32>>> = vec![None; locals.len()];
        let Some(time) = self.options.time else { return Ok(NodePoses { locals, weights }) };
        if !time.is_finite() {
            return Err(self.invalid("the animation time (--time)", format!("{time} is not finite")));
        }

        // Every channel of every animation, in document order: later ones override.
        let mut animated: Vec<Animated> = vec![Animated::default(); locals.len()];
        let (mut n_channels, mut first, mut last) = (0, f64::INFINITY, f64::NEG_INFINITY);
        for animation in self.doc.animations() {
            let name = animation.name().map(|n| format!(" '{n}'")).unwrap_or_default();
            for channel in animation.channels() {
                let what = format!("animation {}{name} channel {}", animation.index(), channel.index());
                let target = channel.target();
                let node = target.node();
                let property = target.property();
                let width = match property {
                    Property::Translation | Property::Scale => Some(3),
                    Property::Rotation => Some(4),
                    Property::MorphTargetWeights => None,
                };
                let keys = self.keys(&channel.sampler(), width, &what)?;
                first = first.min(keys.times[0]);
                last = last.max(keys.times[keys.times.len() - 1]);
                n_channels += 1;
                let slot = &mut animated[node.index()];
                let v = keys.sample(time, property == Property::Rotation);
                match property {
                    Property::Translation => slot.translation = Some(DVec3::from_slice(&v)),
                    Property::Scale => slot.scale = Some(DVec3::from_slice(&v)),
                    Property::Rotation => {
                        let q = DQuat::from_xyzw(v[0], v[1], v[2], v[3]);
                        // Cubic splines leave the unit sphere between keys.
                        slot.rotation = Some(q.normalize());
                    }
                    Property::MorphTargetWeights => {
                        let n_targets = node
                            .mesh()
                            .and_then(|m| m.primitives().map(|p| p.morph_targets().count()).max())
                            .unwrap_or(0);
                        if n_targets > 0 && keys.width != n_targets {
                            return Err(self.invalid(
                                &what,
                                format!(
                                    "animates {} morph weights of node {}, whose mesh has {n_targets} morph targets",
                                    keys.width,
                                    node.index()
                                ),
                            ));
                        }
                        slot.weights = Some(v.iter().map(|&w| w as f32).collect());
                    }
                }
            }
        }

        // The animated nodes' transforms, T * R * S from their own values and the
        // channels'.
        let mut decomposed = Vec::new();
        for (node, a) in self.doc.nodes().zip(animated) {
            weights[node.index()] = a.weights;
            if a.translation.is_none() && a.rotation.is_none() && a.scale.is_none() {
                continue;
            }
            if matches!(node.transform(), gltf::scene::Transform::Matrix { .. }) {
                decomposed.push(node.index().to_string());
            }
            let (t, r, s) = node.transform().decomposed();
            let translation = a.translation.unwrap_or(glam::Vec3::from(t).as_dvec3());
            let rotation = a.rotation.unwrap_or(glam::Quat::from_array(r).as_dquat().normalize());
            let scale = a.scale.unwrap_or(glam::Vec3::from(s).as_dvec3());
            locals[node.index()] = DMat4::from_scale_rotation_translation(scale, rotation, translation);
        }
        let n_animations = self.doc.animations().count();
        if n_animations > 0 {
            let plural = |n: usize| if n == 1 { "" } else { "s" };
            notes.push(format!(
                "posed at --time {time} s: {n_animations} animation{}, {n_channels} channel{}, keys from {first} to {last} s \
                 (earlier and later times take the first and last keys)",
                plural(n_animations),
                plural(n_channels),
                // The file's times are f32: shown as such, not as their f64 expansions.
                first = first as f32,
                last = last as f32,
            ));
        } else {
            notes.push(format!("--time {time}: the file has no animations; drawn at rest"));
        }
        if !decomposed.is_empty() {
            notes.push(format!(
                "animated node{} {} given as a matrix, decomposed into translation, rotation and scale",
                if decomposed.len() == 1 { "" } else { "s" },
                decomposed.join(", ")
            ));
        }
        Ok(NodePoses { locals, weights })
    }

    /// A sampler's keys: `width` values an element (translation and scale 3, rotation 4),
    /// or for morph weights (`None`) as many as the output holds per key.
    fn keys(&self, sampler: &gltf::animation::Sampler, width: Option<usize>, what: &str) -> Result<Keys, LoadError> {
        let input = sampler.input();
        let output = sampler.output();
        let input_what = format!("input of {what}");
        let output_what = format!("output of {what}");
        let times = self.components(&input, 1, &input_what, |v| v)?;
        let named = |a: &gltf::Accessor, w: &str| format!("accessor {} ({w})", a.index());
        if let Some(i) = times.iter().position(|t| !t.is_finite()) {
            return Err(self.invalid(named(&input, &input_what), format!("key time {i} is not finite")));
        }
        if let Some(i) = times.windows(2).position(|w| w[1] < w[0]) {
            return Err(self.invalid(
                named(&input, &input_what),
                format!("key times decrease ({} then {})", times[i], times[i + 1]),
            ));
        }
        let interpolation = sampler.interpolation();
        let per_key = if interpolation == Interpolation::CubicSpline { 3 } else { 1 };
        let elements_needed = times.len() * per_key;
        let (values, width) = match width {
            Some(width) => {
                let values = self.components(&output, width, &output_what, |v| v)?;
                if values.len() != elements_needed * width {
                    return Err(self.invalid(
                        named(&output, &output_what),
                        format!(
                            "has {} elements for {} {interpolation:?} keys, which need {elements_needed}",
                            values.len() / width,
                            times.len()
                        ),
                    ));
                }
                (values, width)
            }
            None => {
                let values = self.components(&output, 1, &output_what, |v| v)?;
                if values.len() % elements_needed != 0 {
                    return Err(self.invalid(
                        named(&output, &output_what),
                        format!(
                            "has {} weights, not a multiple of the {elements_needed} elements of {} {interpolation:?} keys",
                            values.len(),
                            times.len()
                        ),
                    ));
                }
                let width = values.len() / elements_needed;
                (values, width)
            }
        };
        if let Some(i) = values.iter().position(|v| !v.is_finite()) {
            return Err(self.invalid(named(&output, &output_what), format!("element {} is not finite", i / width)));
        }
        if width == 4
            && let Some(k) = (0..times.len()).position(|k| {
                let e = k * per_key + per_key / 2;
                values[e * 4..][..4].iter().all(|&c| c == 0.0)
            })
        {
            return Err(self.invalid(named(&output, &output_what), format!("key {k} is a zero quaternion")));
        }
        Ok(Keys { times, values, width, interpolation })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn keys(times: &[f64], values: &[f64], width: usize, interpolation: Interpolation) -> Keys {
        Keys { times: times.to_vec(), values: values.to_vec(), width, interpolation }
    }

    /// LINEAR keys at 1 s and 3 s: halfway is the mean; before and after clamp to the
    /// ends; STEP holds the earlier key until the next.
    #[test]
    fn linear_and_step_keys_interpolate_and_clamp() {
        let linear = keys(&[1.0, 3.0], &[0.0, 10.0, 4.0, 20.0], 2, Interpolation::Linear);
        assert_eq!(linear.sample(2.0, false), [2.0, 15.0]);
        assert_eq!(linear.sample(2.5, false), [3.0, 17.5]);
        assert_eq!(linear.sample(-5.0, false), [0.0, 10.0]);
        assert_eq!(linear.sample(3.0, false), [4.0, 20.0]);
        assert_eq!(linear.sample(9.0, false), [4.0, 20.0]);
        let step = keys(&[1.0, 3.0], &[0.0, 10.0, 4.0, 20.0], 2, Interpolation::Step);
        assert_eq!(step.sample(2.9, false), [0.0, 10.0]);
        assert_eq!(step.sample(3.0, false), [4.0, 20.0]);
        // One key: every time takes it.
        assert_eq!(keys(&[2.0], &[7.0], 1, Interpolation::Linear).sample(0.0, false), [7.0]);
    }

    /// Slerp from the identity to a half turn about z (q = (0, 0, 1, 0)) at u = 1/3 is a
    /// turn of 60°: (0, 0, sin 30°, cos 30°). Keys more than 180° apart take the shorter
    /// way: from the identity to -(0, 0, sin 45°, cos 45°) (the same quarter turn) at u =
    /// 1/2 is an eighth turn.
    #[test]
    fn rotations_slerp_along_the_shorter_arc() {
        let turn = keys(&[0.0, 3.0], &[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0], 4, Interpolation::Linear);
        let q = turn.sample(1.0, true);
        let want = [0.0, 0.0, 0.5, 0.75f64.sqrt()];
        assert!(q.iter().zip(want).all(|(a, b)| (a - b).abs() < 1e-15), "{q:?}");
        let h = std::f64::consts::FRAC_1_SQRT_2;
        let far = keys(&[0.0, 1.0], &[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, -h, -h], 4, Interpolation::Linear);
        let q = far.sample(0.5, true);
        let eighth = std::f64::consts::FRAC_PI_8;
        let want = [0.0, 0.0, eighth.sin(), eighth.cos()];
        assert!(q.iter().zip(want).all(|(a, b)| (a - b).abs() < 1e-15), "{q:?}");
    }

    /// CUBICSPLINE keys (0 s, value 0, out-tangent 3) and (2 s, value 1, in-tangent 0):
    /// at u = 1/2 the Hermite basis gives 0.5 v1 + td 0.125 b0 - td 0.125 a1 =
    /// 0.5 + 2 * 0.125 * 3 = 1.25; at the keys, their values.
    #[test]
    fn cubic_splines_use_the_scaled_tangents() {
        // Elements: (a0, v0, b0), (a1, v1, b1).
        let spline = keys(&[0.0, 2.0], &[9.0, 0.0, 3.0, 0.0, 1.0, 9.0], 1, Interpolation::CubicSpline);
        assert_eq!(spline.sample(1.0, false), [1.25]);
        assert_eq!(spline.sample(0.0, false), [0.0]);
        assert_eq!(spline.sample(2.0, false), [1.0]);
        assert_eq!(spline.sample(-1.0, false), [0.0]);
    }

    use super::super::pose::tests::{Bin, assert_near, error, loaded};
    use glam::Vec3;

    /// The triangle (0, 0, 0), (1, 0, 0), (0, 1, 0) on a node at (0, 0, 5), with a morph
    /// target that lifts vertex 1 by (0, 0, 2), and two animations: "move" (translation
    /// LINEAR from the origin at 0 s to (4, 0, 0) at 2 s; weights LINEAR from 0 to 1) and
    /// "turn" (rotation STEP, as normalized shorts: unturned, then a quarter about z from
    /// 0.5 s; scale CUBICSPLINE from 1 at 0 s to 3 at 2 s, flat tangents). `extra` is a
    /// third animation's JSON (accessor 8 holds (0, 0, -1), accessor 9 the time 0), `times`
    /// the LINEAR keys' times.
    fn animated_file(extra: &str, times: [f32; 2]) -> Vec<u8> {
        let mut bin = Bin::default();
        bin.f32s(&[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0]);
        bin.f32s(&[0.0, 0.0, 0.0, 0.0, 0.0, 2.0, 0.0, 0.0, 0.0]);
        bin.f32s(&times);
        bin.f32s(&[0.0, 0.0, 0.0, 4.0, 0.0, 0.0]);
        bin.f32s(&[0.0, 1.0]);
        bin.f32s(&[0.0, 0.5]);
        bin.u16s(&[0, 0, 0, 32767, 0, 0, 23170, 23170]);
        bin.f32s(&[9.0, 9.0, 9.0, 1.0, 1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 3.0, 3.0, 3.0, 9.0, 9.0, 9.0]);
        bin.f32s(&[0.0, 0.0, -1.0]);
        bin.f32s(&[0.0]);
        bin.file(&format!(
            r#""scenes": [{{"nodes": [0]}}], "nodes": [{{"mesh": 0, "translation": [0, 0, 5]}}],
            "meshes": [{{"primitives": [{{"attributes": {{"POSITION": 0}}, "targets": [{{"POSITION": 1}}]}}]}}],
            "animations": [
                {{"name": "move", "channels": [{{"sampler": 0, "target": {{"node": 0, "path": "translation"}}}},
                                               {{"sampler": 1, "target": {{"node": 0, "path": "weights"}}}}],
                  "samplers": [{{"input": 2, "output": 3}}, {{"input": 2, "output": 4}}]}},
                {{"name": "turn", "channels": [{{"sampler": 0, "target": {{"node": 0, "path": "rotation"}}}},
                                               {{"sampler": 1, "target": {{"node": 0, "path": "scale"}}}}],
                  "samplers": [{{"input": 5, "output": 6, "interpolation": "STEP"}},
                               {{"input": 2, "output": 7, "interpolation": "CUBICSPLINE"}}]}} {extra}],
            "accessors": [{{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]}},
                {{"bufferView": 1, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [0, 0, 2]}},
                {{"bufferView": 2, "componentType": 5126, "count": 2, "type": "SCALAR", "min": [0], "max": [2]}},
                {{"bufferView": 3, "componentType": 5126, "count": 2, "type": "VEC3"}},
                {{"bufferView": 4, "componentType": 5126, "count": 2, "type": "SCALAR"}},
                {{"bufferView": 5, "componentType": 5126, "count": 2, "type": "SCALAR", "min": [0], "max": [0.5]}},
                {{"bufferView": 6, "componentType": 5122, "normalized": true, "count": 2, "type": "VEC4"}},
                {{"bufferView": 7, "componentType": 5126, "count": 6, "type": "VEC3"}},
                {{"bufferView": 8, "componentType": 5126, "count": 1, "type": "VEC3"}},
                {{"bufferView": 9, "componentType": 5126, "count": 1, "type": "SCALAR", "min": [0], "max": [0]}}]"#
        ))
    }

    /// At 1 s: translation (2, 0, 0), weight 0.5 (vertex 1 lifted by 1), a quarter turn
    /// (the STEP key of 0.5 s), scale 2 (the Hermite midpoint of 1 and 3 with flat
    /// tangents): vertex 1 = T R S (1, 0, 1) = (2, 2, 2). Before the first keys the pose
    /// is the first keys' (the triangle as stored), after the last the last's
    /// (translation (4, 0, 0), weight 1, scale 3). Without a time the node's own
    /// transform (0, 0, 5) and no weights.
    #[test]
    fn animations_pose_nodes_and_weights_at_the_time() {
        let file = animated_file("", [0.0, 2.0]);
        let mesh = |time| loaded(&file, time).0.remove(0).0;
        assert_near(&mesh(Some(1.0)), &[Vec3::new(2.0, 0.0, 0.0), Vec3::new(2.0, 2.0, 2.0), Vec3::ZERO], 1e-5);
        assert_eq!(mesh(Some(-1.0)), [Vec3::ZERO, Vec3::X, Vec3::Y]);
        assert_near(&mesh(Some(10.0)), &[Vec3::new(4.0, 0.0, 0.0), Vec3::new(4.0, 3.0, 6.0), Vec3::X], 1e-5);
        let (meshes, notes) = loaded(&file, None);
        assert_eq!(meshes[0].0, [Vec3::new(0.0, 0.0, 5.0), Vec3::new(1.0, 0.0, 5.0), Vec3::new(0.0, 1.0, 5.0)]);
        assert_eq!(notes, ["not rendered: animations (2), drawn at rest; --time T poses them"]);
        let (_, notes) = loaded(&file, Some(1.0));
        assert_eq!(
            notes,
            ["posed at --time 1 s: 2 animations, 4 channels, keys from 0 to 2 s \
              (earlier and later times take the first and last keys)"]
        );
    }

    /// Every animation applies; a later channel on the same property wins: a third
    /// animation holding the translation at (0, 0, -1) moves the 1 s pose by (-2, 0, -1).
    #[test]
    fn later_channels_override_earlier_ones() {
        let extra = r#", {"channels": [{"sampler": 0, "target": {"node": 0, "path": "translation"}}],
                          "samplers": [{"input": 9, "output": 8}]}"#;
        let (meshes, _) = loaded(&animated_file(extra, [0.0, 2.0]), Some(1.0));
        let want = [Vec3::new(0.0, 0.0, -1.0), Vec3::new(0.0, 2.0, 1.0), Vec3::new(-2.0, 0.0, -1.0)];
        assert_near(&meshes[0].0, &want, 1e-5);
    }

    /// Malformed keys are refused at a time, naming the accessor, and not read without.
    #[test]
    fn malformed_keys_name_the_accessor_only_when_a_time_is_given() {
        let decreasing = animated_file("", [2.0, 0.0]);
        assert_eq!(
            error(&decreasing, Some(1.0)),
            "t.gltf: accessor 2 (input of animation 0 'move' channel 0) key times decrease (2 then 0) (at /accessors/2)"
        );
        assert_eq!(loaded(&decreasing, None).0[0].0[0], Vec3::new(0.0, 0.0, 5.0));
        let short = String::from_utf8(animated_file("", [0.0, 2.0]))
            .unwrap()
            .replace(r#""count": 6, "type": "VEC3""#, r#""count": 5, "type": "VEC3""#);
        assert_eq!(
            error(short.as_bytes(), Some(1.0)),
            "t.gltf: accessor 7 (output of animation 1 'turn' channel 1) has 5 elements for 2 CubicSpline keys, which need 6 (at /accessors/7)"
        );
        assert_eq!(error(&decreasing, Some(f64::NAN)), "t.gltf: the animation time (--time) NaN is not finite");
    }
}
