//! What carries the rail (model.md section 2b): the paper's continuous Winkler layer, or rail pads
//! on discrete sleepers with one substructure spring under each (two layers), or sleepers on
//! ballast masses on the subgrade with shear between neighbouring ballast masses (three layers,
//! after Zhai). The support concept lives in [`Support`]; every match on it is exhaustive.
//!
//! DOF layout (by position, so the band stays narrow): the rail's nodes (w, w') in order, and the
//! sleeper DOF z_i (support 3: then the ballast DOF z_b,i) right after the rail DOFs of the node
//! sleeper i sits on. With e rail elements per bay, bay i holds the DOFs of nodes i e .. i e + e - 1
//! and of sleeper i: a uniform stride of 2 e + 1 (support 2) or 2 e + 2 (support 3), so one bay is a
//! period of the DOF vector; the node at x = L closes the vector with its two DOFs. The continuous
//! track is the same layout with one element per period and no layer DOFs.
//!
//! The layers' matrices follow from U = 1/2 sum k (elongation)^2 (the same for the dampers):
//! pad k_p (W(x_i) - z_i), substructure k_s z_i; or ballast k_b (z_i - z_b,i), subgrade k_f z_b,i
//! and shear k_w (z_b,i - z_b,i+1).

use super::super::defaults;
use super::super::numerics::banded::{SymBand, HALF_BAND};
use super::super::validation::{in_range, number, reject, ConfigError};
use serde::{Deserialize, Serialize};

/// The support under the rail (`track.support`; its codes and `Default`, the start, are the seam's).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Support {
    /// The paper's continuous viscoelastic Winkler layer k, c.
    Continuous,
    /// Rail pads and sleepers on one substructure spring-damper (ballast and subgrade together).
    TwoLayer,
    /// Rail pads, sleepers, ballast masses on the subgrade, shear-coupled ballast (Zhai).
    ThreeLayer,
}

impl Support {
    pub const ALL: [Support; 3] = [Self::Continuous, Self::TwoLayer, Self::ThreeLayer];

    /// DOFs of the layers under one sleeper: none, z_i, or z_i and z_b,i.
    pub fn layer_dofs(self) -> usize {
        match self {
            Self::Continuous => 0,
            Self::TwoLayer => 1,
            Self::ThreeLayer => 2,
        }
    }

    pub fn describe(self) -> &'static str {
        match self {
            Self::Continuous => "continuous Winkler foundation",
            Self::TwoLayer => "pads and sleepers on one substructure spring (two layers)",
            Self::ThreeLayer => "pads, sleepers and shear-coupled ballast masses on the subgrade (three layers)",
        }
    }
}

/// The discrete supports' data (model.md 2b; per sleeper, both rail seats together). Defaults are
/// this project's choice: the series stiffness of support 2 equals k l_s of the paper's track.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct SleeperConfig {
    /// Sleeper spacing l_s, m (`track.sleeper.spacing`).
    pub spacing: f64,
    /// Rail elements per bay, even (`track.sleeper.elements`).
    pub elements_per_bay: usize,
    /// Sleeper mass M_s (one whole sleeper), kg (`track.sleeper.m`).
    pub sleeper_mass: f64,
    /// Pad stiffness k_p and damping c_p (`track.pad.k`, `track.pad.c`).
    pub pad_k: f64,
    pub pad_c: f64,
    /// Support 2: substructure k_s, c_s (`track.substructure.k`, `.c`).
    pub substructure_k: f64,
    pub substructure_c: f64,
    /// Support 3: ballast k_b, c_b, mass M_b (`track.ballast.k`, `.c`, `.m`).
    pub ballast_k: f64,
    pub ballast_c: f64,
    pub ballast_mass: f64,
    /// Support 3: subgrade k_f, c_f (`track.subgrade.k`, `.c`).
    pub subgrade_k: f64,
    pub subgrade_c: f64,
    /// Support 3: shear k_w, c_w between neighbouring ballast masses (`track.ballast.shear.k`, `.c`).
    pub shear_k: f64,
    pub shear_c: f64,
}

impl Default for SleeperConfig {
    fn default() -> Self {
        Self {
            spacing: defaults::SLEEPER_SPACING,
            elements_per_bay: defaults::SLEEPER_ELEMENTS,
            sleeper_mass: defaults::SLEEPER_MASS,
            pad_k: defaults::PAD_K,
            pad_c: defaults::PAD_C,
            substructure_k: defaults::SUBSTRUCTURE_K,
            substructure_c: defaults::SUBSTRUCTURE_C,
            ballast_k: defaults::BALLAST_K,
            ballast_c: defaults::BALLAST_C,
            ballast_mass: defaults::BALLAST_MASS,
            subgrade_k: defaults::SUBGRADE_K,
            subgrade_c: defaults::SUBGRADE_C,
            shear_k: defaults::SHEAR_K,
            shear_c: defaults::SHEAR_C,
        }
    }
}

/// Relative tolerance on L / l_s being a whole number.
const WHOLE_BAYS: f64 = 1e-9;

impl SleeperConfig {
    /// The number of bays on a section of `length`, if it is a whole number of them.
    pub fn bays(&self, length: f64) -> Option<usize> {
        let n = length / self.spacing;
        let whole = n.round();
        ((n - whole).abs() <= WHOLE_BAYS * n.max(1.0) && whole >= 1.0).then_some(whole as usize)
    }

    /// Series stiffness of the layers under one sleeper, N/m (static point stiffness per sleeper).
    pub fn series_stiffness(&self, support: Support) -> f64 {
        let series = |ks: &[f64]| 1.0 / ks.iter().map(|k| 1.0 / k).sum::<f64>();
        match support {
            Support::Continuous => f64::NAN,
            Support::TwoLayer => series(&[self.pad_k, self.substructure_k]),
            Support::ThreeLayer => series(&[self.pad_k, self.ballast_k, self.subgrade_k]),
        }
    }

    /// Checks the discrete supports' data: every value is checked whatever the support (a
    /// negative stiffness is refused even where it is unused); the section's length (a whole
    /// number of bays) and the element limit (`max_elements`, for bays x elements per bay) only
    /// for the discrete supports on a section. The endless track (`section` None) has no length
    /// of its own: its window is whole bays by construction and checks its element limit itself.
    pub fn validate(&self, support: Support, section: Option<f64>, max_elements: usize) -> Result<(), ConfigError> {
        in_range("track.sleeper.spacing", self.spacing)?;
        let e = self.elements_per_bay;
        if e == 0 || !e.is_multiple_of(2) {
            return Err(reject(
                "track.sleeper.elements",
                e,
                "an even number >= 2 of rail elements per bay, so that each sleeper sits on a node",
            ));
        }
        for (field, x) in [
            ("track.sleeper.m", self.sleeper_mass),
            ("track.pad.k", self.pad_k),
            ("track.substructure.k", self.substructure_k),
            ("track.ballast.k", self.ballast_k),
            ("track.ballast.m", self.ballast_mass),
            ("track.subgrade.k", self.subgrade_k),
        ] {
            in_range(field, x)?;
        }
        for (field, x) in [
            ("track.pad.c", self.pad_c),
            ("track.substructure.c", self.substructure_c),
            ("track.ballast.c", self.ballast_c),
            ("track.subgrade.c", self.subgrade_c),
            ("track.ballast.shear.k", self.shear_k),
            ("track.ballast.shear.c", self.shear_c),
        ] {
            in_range(field, x)?;
        }
        match (support, section) {
            (Support::Continuous, _) | (_, None) => Ok(()),
            (Support::TwoLayer | Support::ThreeLayer, Some(length)) => {
                self.validate_mesh(support, length, max_elements)
            }
        }
    }

    fn validate_mesh(&self, support: Support, length: f64, max_elements: usize) -> Result<(), ConfigError> {
        let e = self.elements_per_bay;
        let Some(bays) = self.bays(length) else {
            let n = (length / self.spacing).floor().max(0.0);
            let (below, above) = (n * self.spacing, (n + 1.0) * self.spacing);
            let nearest = if n >= 1.0 {
                format!("{} m or {} m", number(below), number(above))
            } else {
                format!("{} m", number(above))
            };
            return Err(reject(
                "track.length",
                number(length),
                &format!(
                    "a whole number of sleeper bays of track.sleeper.spacing = {} m on {}: the nearest valid lengths are {nearest}",
                    number(self.spacing),
                    support.describe()
                ),
            ));
        };
        if bays.saturating_mul(e) > max_elements {
            return Err(reject(
                "track.sleeper.elements",
                e,
                &format!(
                    "at most {} elements per bay: {bays} bays x track.sleeper.elements may not exceed the element limit {max_elements}",
                    (max_elements / bays).max(1)
                ),
            ));
        }
        Ok(())
    }
}

/// Where every DOF of the track sits: the rail's nodes and the layers' DOFs of every sleeper.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Layout {
    pub support: Support,
    /// Bays (support 1: elements).
    pub bays: usize,
    /// Rail elements per bay (support 1: 1).
    pub per_bay: usize,
    /// DOFs per bay: 2 per_bay + layer DOFs.
    pub stride: usize,
    /// Length of a bay (support 1: the element length), m.
    pub period: f64,
}

impl Layout {
    pub fn continuous(elements: usize, element_length: f64) -> Self {
        Self {
            support: Support::Continuous,
            bays: elements,
            per_bay: 1,
            stride: 2,
            period: element_length,
        }
    }

    pub fn discrete(support: Support, bays: usize, per_bay: usize, spacing: f64) -> Self {
        Self {
            support,
            bays,
            per_bay,
            stride: 2 * per_bay + support.layer_dofs(),
            period: spacing,
        }
    }

    pub fn elements(&self) -> usize {
        self.bays * self.per_bay
    }

    pub fn dofs(&self) -> usize {
        self.bays * self.stride + 2
    }

    /// Index of w at rail node k (w' follows it).
    #[inline]
    pub fn node_dof(&self, k: usize) -> usize {
        let (bay, j) = (k / self.per_bay, k % self.per_bay);
        let after_sleeper = if j > self.per_bay / 2 {
            self.support.layer_dofs()
        } else {
            0
        };
        bay * self.stride + 2 * j + after_sleeper
    }

    /// The rail node sleeper i sits on (support 2, 3).
    pub fn sleeper_node(&self, i: usize) -> usize {
        i * self.per_bay + self.per_bay / 2
    }

    /// DOF of sleeper i's displacement z_i (supports 2 and 3), right after its rail node's.
    pub fn sleeper_dof(&self, i: usize) -> Option<usize> {
        match self.support {
            Support::Continuous => None,
            Support::TwoLayer | Support::ThreeLayer => Some(i * self.stride + self.per_bay + 2),
        }
    }

    /// DOF of the ballast mass under sleeper i (support 3).
    pub fn ballast_dof(&self, i: usize) -> Option<usize> {
        match self.support {
            Support::Continuous | Support::TwoLayer => None,
            Support::ThreeLayer => Some(i * self.stride + self.per_bay + 3),
        }
    }

    /// Half-bandwidth of the track matrices: a rail element spans its two nodes' DOFs and the
    /// layer DOFs between them; shear couples ballast masses one stride apart.
    pub fn half_band(&self) -> usize {
        match self.support {
            Support::Continuous => HALF_BAND,
            Support::TwoLayer => HALF_BAND + 1,
            Support::ThreeLayer => (HALF_BAND + 2).max(self.stride),
        }
    }

    /// Largest distance between the first and last DOF of one rail element.
    pub fn element_span(&self) -> usize {
        HALF_BAND + self.support.layer_dofs()
    }

    /// True for a rail rotation w' (the second DOF of a rail node); false for a rail deflection w,
    /// a sleeper or a ballast mass.
    pub fn is_rail_slope(&self, dof: usize) -> bool {
        let (bay_dofs, layer) = (self.bays * self.stride, self.support.layer_dofs());
        if dof >= bay_dofs {
            return (dof - bay_dofs) % 2 == 1; // the last node
        }
        let offset = dof % self.stride;
        let rail_before_sleeper = self.per_bay + 2; // nodes 0 ..= per_bay / 2 of the bay
        match offset {
            o if o < rail_before_sleeper => o % 2 == 1,
            o if o < rail_before_sleeper + layer => false,
            o => (o - layer) % 2 == 1,
        }
    }

    /// What a DOF displaces: the rail, a sleeper or a ballast mass.
    pub fn dof_kind(&self, dof: usize) -> &'static str {
        let offset = dof % self.stride;
        let sleeper = self.per_bay + 2;
        match self.support.layer_dofs() {
            0 => "rail deflection",
            _ if dof >= self.bays * self.stride => "rail deflection",
            _ if offset == sleeper => "sleeper displacement",
            2 if offset == sleeper + 1 => "ballast mass displacement",
            _ => "rail deflection",
        }
    }

    /// Position along the track of the rail node or sleeper a DOF belongs to, m.
    pub fn dof_position(&self, dof: usize) -> f64 {
        let (bay, offset) = (dof / self.stride, dof % self.stride);
        let h = self.period / self.per_bay as f64;
        let layers = self.support.layer_dofs();
        let sleeper = self.per_bay + 2;
        let node = if offset < sleeper {
            offset / 2
        } else if offset < sleeper + layers {
            self.per_bay / 2
        } else {
            (offset - layers) / 2
        };
        (bay * self.per_bay + node) as f64 * h
    }
}

/// Adds the layers' mass, damping and stiffness under the rail (supports 2 and 3) to the track's
/// matrices, sleeper i's from `sleeper(i)` (the parameters, or the route's values there); the
/// continuous layer is added by the caller (k M, c M). The shear coupling stays uniform.
pub fn add_layers(
    layout: &Layout,
    sleeper: impl Fn(usize) -> SleeperConfig,
    inertia: &mut SymBand,
    damping: &mut SymBand,
    stiffness: &mut SymBand,
) {
    // A spring-damper between DOFs a and b (b = None: to the ground).
    let mut link = |a: usize, b: Option<usize>, k: f64, c: f64| {
        for (m, v) in [(&mut *stiffness, k), (&mut *damping, c)] {
            m.add(a, a, v);
            if let Some(b) = b {
                m.add(b, b, v);
                m.add(a, b, -v);
            }
        }
    };
    let sleepers = 0..layout.bays;
    match layout.support {
        Support::Continuous => {}
        Support::TwoLayer => {
            for i in sleepers {
                let cfg = sleeper(i);
                let (w, z) = (
                    layout.node_dof(layout.sleeper_node(i)),
                    i * layout.stride + layout.per_bay + 2,
                );
                link(z, Some(w), cfg.pad_k, cfg.pad_c);
                link(z, None, cfg.substructure_k, cfg.substructure_c);
                inertia.add(z, z, cfg.sleeper_mass);
            }
        }
        Support::ThreeLayer => {
            for i in sleepers {
                let cfg = sleeper(i);
                let w = layout.node_dof(layout.sleeper_node(i));
                let (z, zb) = (
                    i * layout.stride + layout.per_bay + 2,
                    i * layout.stride + layout.per_bay + 3,
                );
                link(z, Some(w), cfg.pad_k, cfg.pad_c);
                link(zb, Some(z), cfg.ballast_k, cfg.ballast_c);
                link(zb, None, cfg.subgrade_k, cfg.subgrade_c);
                if i + 1 < layout.bays {
                    link(zb, Some(zb + layout.stride), cfg.shear_k, cfg.shear_c);
                }
                inertia.add(z, z, cfg.sleeper_mass);
                inertia.add(zb, zb, cfg.ballast_mass);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The rail slopes are the second DOF of each rail node (node_dof + 1) and nothing else: not
    /// the rail deflections, the sleepers or the ballast masses (the divergence bound picks by it).
    #[test]
    fn rail_slopes_are_the_second_dof_of_each_rail_node() {
        for layout in [
            Layout::continuous(7, 0.5),
            Layout::discrete(Support::TwoLayer, 5, 2, 0.6),
            Layout::discrete(Support::ThreeLayer, 5, 4, 0.6),
        ] {
            let mut slope = vec![false; layout.dofs()];
            for k in 0..=layout.elements() {
                slope[layout.node_dof(k) + 1] = true;
            }
            let found: Vec<bool> = (0..layout.dofs()).map(|d| layout.is_rail_slope(d)).collect();
            assert_eq!(found, slope, "{:?}", layout.support);
            assert_eq!(found.iter().filter(|&&s| s).count(), layout.elements() + 1);
        }
    }

    #[test]
    fn every_dof_has_one_place_and_a_bay_is_a_period() {
        for support in [Support::TwoLayer, Support::ThreeLayer] {
            for per_bay in [2, 4] {
                let l = Layout::discrete(support, 5, per_bay, 0.6);
                let mut seen = vec![false; l.dofs()];
                for k in 0..=l.elements() {
                    for d in [l.node_dof(k), l.node_dof(k) + 1] {
                        assert!(!seen[d]);
                        seen[d] = true;
                    }
                }
                for i in 0..l.bays {
                    let z = l.sleeper_dof(i).unwrap();
                    assert_eq!(z, l.node_dof(l.sleeper_node(i)) + 2, "z right after its node");
                    assert!(!seen[z]);
                    seen[z] = true;
                    if let Some(b) = l.ballast_dof(i) {
                        assert_eq!(b, z + 1);
                        seen[b] = true;
                    }
                    for k in 0..per_bay {
                        assert_eq!(
                            l.node_dof((i + 1) * per_bay + k),
                            l.node_dof(i * per_bay + k) + l.stride
                        );
                    }
                }
                assert!(seen.iter().all(|&s| s), "{support:?} {per_bay}");
                assert!((l.dof_position(l.sleeper_dof(2).unwrap()) - 2.5 * 0.6).abs() < 1e-12);
                assert_eq!(l.dof_kind(l.sleeper_dof(2).unwrap()), "sleeper displacement");
                assert_eq!(l.dof_kind(l.node_dof(l.elements()) + 1), "rail deflection");
                if let Some(b) = l.ballast_dof(3) {
                    assert_eq!(l.dof_kind(b), "ballast mass displacement");
                }
                assert!((l.dof_position(l.node_dof(7)) - 7.0 * 0.6 / per_bay as f64).abs() < 1e-12);
            }
        }
        assert_eq!(Layout::continuous(10, 0.5).node_dof(7), 14);
    }

    #[test]
    fn whole_bays_and_the_nearest_valid_lengths() {
        let c = SleeperConfig::default();
        assert_eq!(c.bays(100.0), Some(160));
        assert_eq!(c.bays(100.3), None);
        let e = c.validate(Support::TwoLayer, Some(100.3), 10_000).unwrap_err();
        assert_eq!(e.field, "track.length");
        assert!(e.expected.contains("100 m or 100.625 m"), "{e}");
        assert!((c.series_stiffness(Support::TwoLayer) - 6.857e7).abs() < 1e4);
        assert!((c.series_stiffness(Support::ThreeLayer) - 6.83e7).abs() < 1e5);
    }
}
