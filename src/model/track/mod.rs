//! The track: an Euler-Bernoulli beam, discretized with Hermite cubic elements (DOFs w, w' at
//! every node), or a Timoshenko beam of interdependent-interpolation elements (DOFs w, psi;
//! [`timoshenko`], model.md 2f), on a viscoelastic Winkler foundation (support 1: DOF 2i = w_i,
//! 2i + 1 = w'_i or psi_i) or on pads, sleepers and ballast ([`supports`]: supports 2 and 3, their
//! DOFs between the rail's).
//!
//! Assembled are the consistent matrices M = ∫ N Nᵀ dx and Kb = ∫ N'' N''ᵀ dx, so that
//! B_tt = m M, C_tt = c M + mu EI Kb, K_tt = EI Kb + k M (model.md section 2); for the discrete
//! supports B_tt = m M, C_tt = mu EI Kb, K_tt = EI Kb plus the layers (model.md section 2b). The
//! Timoshenko rail's Kb is its stiffness per EI, bending and shear together (so the retardation mu
//! acts on both, a material loss of E and G alike), and B_tt gains its rotary inertia rhoI R with
//! R = ∫ N_psi N_psiᵀ dx.

use super::defaults;
use super::numerics::banded::{PeriodicPair, SymBand};
use super::numerics::newmark::Newmark;
use serde::{Deserialize, Serialize};

pub mod beam;
pub mod route;
pub mod supports;
pub mod timoshenko;
pub mod voids;
pub mod window;

use beam::{element_bending, element_mass};
pub use beam::{Rail, RailElement, Shape};
pub use route::{Route, RouteTable};
pub use supports::{Layout, SleeperConfig, Support};
pub use voids::Voids;

/// Boundary conditions at x = 0 and x = L (`track.ends`; its codes and `Default`, the start, are
/// the seam's).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum TrackEnds {
    SimplySupported,
    Clamped,
}

/// How much of the route is compliant track (parameter `track.extent`, model.md 2c; its codes and
/// `Default`, the start, are the seam's).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum TrackExtent {
    /// The section [0, L] between rigid ground (the paper's).
    Section,
    /// Compliant track along the whole route, computed in a window that travels with the train.
    Endless,
}

/// Euler-Bernoulli beam on a viscoelastic Winkler foundation (both rails together).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrackConfig {
    /// Length L of the compliant section, m.
    pub length: f64,
    /// Number of equal Hermite elements.
    pub elements: usize,
    /// Bending stiffness EI, N m^2.
    pub ei: f64,
    /// Mass per length m, kg/m.
    pub mass: f64,
    /// Foundation stiffness k, N/m^2.
    pub k: f64,
    /// Foundation damping c, N s/m^2.
    pub c: f64,
    /// Rail retardation time mu, s (damping mu EI w'''').
    pub mu: f64,
    pub ends: TrackEnds,
    /// What carries the rail (`track.support`).
    #[serde(default)]
    pub support: Support,
    /// Pads, sleepers and ballast of supports 2 and 3.
    #[serde(default)]
    pub sleepers: SleeperConfig,
    /// The section between rigid track, or the endless track in a travelling window (`track.extent`).
    #[serde(default)]
    pub extent: TrackExtent,
    /// Track ahead of the front axle and behind the last one in the endless track's window, m.
    #[serde(default = "default_window_margin")]
    pub window_margin: f64,
    /// The rail's beam theory (`track.rail`).
    #[serde(default)]
    pub rail: Rail,
    /// Timoshenko rail: shear stiffness kGA, N (`track.rail.kGA`).
    #[serde(default = "default_rail_shear")]
    pub rail_shear: f64,
    /// Timoshenko rail: rotary inertia rhoI per length, kg m (`track.rail.rhoI`).
    #[serde(default = "default_rail_rotary_inertia")]
    pub rail_rotary_inertia: f64,
    /// Path of the CSV file of the support along the route (`track.route`, "" = none; model.md 2e).
    #[serde(default)]
    pub route: String,
}

fn default_rail_shear() -> f64 {
    defaults::RAIL_SHEAR
}

fn default_rail_rotary_inertia() -> f64 {
    defaults::RAIL_ROTARY_INERTIA
}

/// The start of `track.window.margin` (docs/window.md has the measurement behind it).
fn default_window_margin() -> f64 {
    defaults::WINDOW_MARGIN
}

impl TrackConfig {
    /// Elements per period of the track: one element of the continuous foundation, one sleeper
    /// bay of the discrete supports.
    pub fn elements_per_period(&self) -> usize {
        match self.support {
            Support::Continuous => 1,
            Support::TwoLayer | Support::ThreeLayer => self.sleepers.elements_per_bay,
        }
    }

    /// The DOF layout these data give (a validated configuration). The rail's elements are the
    /// mesh's, each split into the rail's elements per mesh element; the period stays the mesh's.
    pub fn layout(&self) -> Layout {
        let split = self.rail.elements_per_mesh_element();
        match self.support {
            Support::Continuous => Layout {
                per_bay: split,
                stride: 2 * split,
                ..Layout::continuous(self.elements, self.length / self.elements as f64)
            },
            Support::TwoLayer | Support::ThreeLayer => Layout::discrete(
                self.support,
                self.sleepers.bays(self.length).unwrap_or(1),
                self.sleepers.elements_per_bay * split,
                self.sleepers.spacing,
            ),
        }
    }

    /// The element the rail is assembled from on elements of length h.
    pub fn rail_element(&self, h: f64) -> RailElement {
        match self.rail {
            Rail::EulerBernoulli => RailElement::EulerBernoulli,
            Rail::Timoshenko => RailElement::Timoshenko {
                phi: timoshenko::shear_parameter(self.ei, self.rail_shear, h),
                ei: self.ei,
            },
        }
    }

    /// The foundation stiffness per length a slow load feels, N/m^2: k, or the layers' series
    /// stiffness per sleeper over the spacing (model.md 2b).
    pub fn equivalent_k(&self) -> f64 {
        match self.support {
            Support::Continuous => self.k,
            Support::TwoLayer | Support::ThreeLayer => {
                self.sleepers.series_stiffness(self.support) / self.sleepers.spacing
            }
        }
    }
}

impl Default for TrackConfig {
    fn default() -> Self {
        Self {
            length: defaults::TRACK_LENGTH,
            elements: defaults::TRACK_ELEMENTS,
            ei: defaults::TRACK_EI,
            mass: defaults::TRACK_MASS,
            k: defaults::TRACK_K,
            c: defaults::TRACK_C,
            mu: defaults::TRACK_MU,
            ends: TrackEnds::default(),
            support: Support::default(),
            sleepers: SleeperConfig::default(),
            extent: TrackExtent::default(),
            window_margin: defaults::WINDOW_MARGIN,
            rail: Rail::default(),
            rail_shear: defaults::RAIL_SHEAR,
            rail_rotary_inertia: defaults::RAIL_ROTARY_INERTIA,
            route: defaults::TRACK_ROUTE.to_string(),
        }
    }
}

impl TrackConfig {
    /// β = (k / 4EI)^(1/4), 1/m: the rate at which the beam's deflection under a point load decays.
    pub fn beta(&self) -> f64 {
        (self.equivalent_k() / (4.0 * self.ei)).powf(0.25)
    }

    /// The static deflection under a point load of `load` N, m, on the infinite beam on the
    /// foundation (for the discrete supports the equivalent one, k_eq = series stiffness / l_s,
    /// within a few 0.1 % of the discrete track's own: model.md 2b). Euler-Bernoulli: F β / 2k.
    /// Timoshenko: the beam's stiffness per wavenumber xi is EI xi⁴ / (1 + s xi²), s = EI / kGA,
    /// so w0 = (F / pi) ∫₀^∞ (1 + s xi²) / (EI xi⁴ + k s xi² + k) dxi
    ///      = F (1 / sqrt(k) + s / sqrt(EI)) / (2 sqrt(2 sqrt(EI k) + k s))
    /// (docs/track.md; it is F β / 2k at s = 0). The divergence bound of the rail is a multiple of it.
    pub fn point_load_deflection(&self, load: f64) -> f64 {
        let k = self.equivalent_k();
        match self.rail {
            Rail::EulerBernoulli => load * self.beta() / (2.0 * k),
            Rail::Timoshenko => {
                let s = self.ei / self.rail_shear;
                load * (1.0 / k.sqrt() + s / self.ei.sqrt()) / (2.0 * (2.0 * (self.ei * k).sqrt() + k * s).sqrt())
            }
        }
    }
}

/// Positions within this fraction of an element short of a node count as on the node.
const NODE_SNAP: f64 = 1e-9;

#[derive(Clone, Debug)]
pub struct Track {
    pub length: f64,
    pub elements: usize,
    pub element_length: f64,
    /// Where every DOF sits (rail nodes, sleepers, ballast masses).
    pub layout: Layout,
    /// false for DOFs fixed by the end conditions.
    pub free: Vec<bool>,
    /// ∫ N Nᵀ dx, with eliminated DOFs' rows and columns zero.
    pub mass: SymBand,
    /// ∫ N'' N''ᵀ dx (Timoshenko: the stiffness per EI), with eliminated DOFs' rows and columns zero.
    pub bending: SymBand,
    /// The rail's element, whose shapes [`Track::shape_at`] evaluates.
    pub element: RailElement,
    /// The Timoshenko rail's ∫ N_psi N_psiᵀ dx (None on the Euler-Bernoulli rail), with eliminated
    /// DOFs' rows and columns zero.
    pub rotary: Option<SymBand>,
}

impl Track {
    pub fn new(cfg: &TrackConfig) -> Self {
        let layout = cfg.layout();
        let ne = layout.elements();
        let h = cfg.length / ne as f64;
        let ndof = layout.dofs();
        let mut free = vec![true; ndof];
        let last = layout.node_dof(ne);
        free[0] = false;
        free[last] = false;
        if cfg.ends == TrackEnds::Clamped {
            free[1] = false;
            free[last + 1] = false;
        }
        let element = cfg.rail_element(h);
        let (me, ke, re) = element_matrices(element, h);
        let band = || SymBand::with_half_band(ndof, layout.half_band());
        let (mut mass, mut bending) = (band(), band());
        let mut rotary = re.map(|_| band());
        for e in 0..ne {
            let (left, right) = (layout.node_dof(e), layout.node_dof(e + 1));
            let dof = |a: usize| if a < 2 { left + a } else { right + a - 2 };
            for a in 0..4 {
                for b in a..4 {
                    let (i, j) = (dof(a), dof(b));
                    if free[i] && free[j] {
                        mass.add(i, j, me[a][b]);
                        bending.add(i, j, ke[a][b]);
                        if let (Some(r), Some(re)) = (rotary.as_mut(), re.as_ref()) {
                            r.add(i, j, re[a][b]);
                        }
                    }
                }
            }
        }
        Self {
            length: cfg.length,
            elements: ne,
            element_length: h,
            layout,
            free,
            mass,
            bending,
            element,
            rotary,
        }
    }

    pub fn dofs(&self) -> usize {
        self.free.len()
    }

    /// Length after which the track repeats: the element length (support 1), one sleeper bay
    /// (supports 2 and 3), m.
    pub fn period(&self) -> f64 {
        self.layout.period
    }

    /// DOFs in one period: 2 (support 1), 2 x elements per bay + 1 (support 2), + 2 (support 3).
    pub fn dofs_per_period(&self) -> usize {
        self.layout.stride
    }

    /// Number of sleepers (0 for the continuous support).
    pub fn sleepers(&self) -> usize {
        match self.layout.support {
            Support::Continuous => 0,
            Support::TwoLayer | Support::ThreeLayer => self.layout.bays,
        }
    }

    /// Position of sleeper i, (i + 1/2) l_s.
    pub fn sleeper_x(&self, i: usize) -> f64 {
        (i as f64 + 0.5) * self.layout.period
    }

    /// The sleeper nearest x (the right-hand one on a tie), or None without sleepers. Sleeper i
    /// is nearest on [i l_s, (i + 1) l_s).
    pub fn nearest_sleeper(&self, x: f64) -> Option<usize> {
        let n = self.sleepers();
        (n > 0).then(|| ((x / self.layout.period + NODE_SNAP).floor().max(0.0) as usize).min(n - 1))
    }

    /// DOF of the rail's w at sleeper i.
    pub fn rail_dof_at_sleeper(&self, i: usize) -> usize {
        self.layout.node_dof(self.layout.sleeper_node(i))
    }

    /// Shape functions at x, or None off the compliant section [0, L].
    /// A point on a node belongs to the element on its right (x = L to the last element).
    pub fn shape_at(&self, x: f64) -> Option<Shape> {
        if !(0.0..=self.length).contains(&x) {
            return None;
        }
        let h = self.element_length;
        // A wheel whose position lands on a node up to round-off is on that node: N'' jumps
        // there, and the element must not depend on the last bits of a summed position.
        let e = ((x / h + NODE_SNAP).floor() as usize).min(self.elements - 1);
        let xi = ((x - e as f64 * h) / h).clamp(0.0, 1.0);
        let mut s = self.element.shape(xi, h);
        s.first_dof = self.layout.node_dof(e);
        s.second_dof = self.layout.node_dof(e + 1);
        for a in 0..4 {
            if !self.free[s.dof(a)] {
                s.n[a] = 0.0;
                s.dn[a] = 0.0;
                s.ddn[a] = 0.0;
            }
        }
        Some(s)
    }
}

/// The track's matrices in the equation B q̈ + C q̇ + K q = f (model.md section 2):
/// B = m M (+ rhoI R on the Timoshenko rail), C = c M + mu EI Kb, K = EI Kb + k M.
#[derive(Clone, Debug)]
pub struct TrackMatrices {
    pub inertia: SymBand,
    pub damping: SymBand,
    pub stiffness: SymBand,
    /// C and K's rows that repeat with the track's period, for the load of every step.
    load: PeriodicPair,
    /// Constant forces on the track: k g on each bearing voided layer (its offset, model.md 2e).
    pub preload: Vec<(Shape, f64)>,
    /// Route position of the assembled track's rear end, m.
    pub origin: f64,
}

impl TrackMatrices {
    /// The matrices of `track` with the data `cfg` and, where it differs from them, the `route`'s
    /// (the computed track's rear end at route position `origin`); a voided layer only where
    /// `voids` says it bears.
    pub fn new(
        track: &Track,
        cfg: &TrackConfig,
        route: Option<&Route>,
        origin: f64,
        voids: Option<(&Voids, &[bool])>,
    ) -> Self {
        let rail_inertia = || match &track.rotary {
            None => track.mass.scaled(cfg.mass),
            Some(rotary) => SymBand::combine(cfg.mass, &track.mass, cfg.rail_rotary_inertia, rotary),
        };
        let (inertia, damping, stiffness) = match track.layout.support {
            Support::Continuous => {
                let mut m = (
                    rail_inertia(),
                    SymBand::combine(cfg.c, &track.mass, cfg.mu * cfg.ei, &track.bending),
                    SymBand::combine(cfg.k, &track.mass, cfg.ei, &track.bending),
                );
                if let Some(route) = route {
                    add_foundation_changes(track, (cfg.k, cfg.c), route, origin, &mut m.1, &mut m.2);
                }
                m
            }
            Support::TwoLayer | Support::ThreeLayer => {
                let mut m = (
                    rail_inertia(),
                    track.bending.scaled(cfg.mu * cfg.ei),
                    track.bending.scaled(cfg.ei),
                );
                let sleeper = |i: usize| {
                    let mut local = match route {
                        None => cfg.sleepers.clone(),
                        Some(route) => route.sleeper(&cfg.sleepers, origin + track.sleeper_x(i)),
                    };
                    let open = voids.and_then(|(v, bearing)| v.of_sleeper(i).map(|j| !bearing[j]));
                    if open == Some(true) {
                        (local.substructure_k, local.substructure_c) = (0.0, 0.0);
                        (local.ballast_k, local.ballast_c) = (0.0, 0.0);
                    }
                    local
                };
                supports::add_layers(&track.layout, sleeper, &mut m.0, &mut m.1, &mut m.2);
                m
            }
        };
        let preload = voids.map_or_else(Vec::new, |(v, bearing)| {
            v.voids
                .iter()
                .zip(bearing)
                .filter(|(_, &bears)| bears)
                .map(|(void, _)| (void.layer, void.k * void.gap))
                .collect()
        });
        Self {
            preload,
            origin,
            load: PeriodicPair::new(&damping, &stiffness, track.dofs_per_period()),
            inertia,
            damping,
            stiffness,
        }
    }

    /// The Newmark step matrix K + a0 B + a1 C, with the DOFs the ends fix as identity rows.
    pub fn effective(&self, nm: &Newmark, free: &[bool]) -> SymBand {
        let mut a = SymBand::combine(
            1.0,
            &SymBand::combine(1.0, &self.stiffness, nm.a0, &self.inertia),
            nm.a1,
            &self.damping,
        );
        for (i, free) in free.iter().enumerate() {
            if !free {
                a.make_identity_row(i);
            }
        }
        a
    }

    /// The track's Newmark load from its predictors: -C q̇* - K q*.
    pub fn predicted_load(&self, q_pred: &[f64], v_pred: &[f64], rhs: &mut [f64]) {
        rhs.fill(0.0);
        self.load
            .mul_add(-1.0, &self.damping, v_pred, &self.stiffness, q_pred, rhs);
    }

    /// Kinetic plus elastic (beam and foundation) energy of the track state.
    pub fn energy(&self, q: &[f64], qd: &[f64]) -> f64 {
        0.5 * self.inertia.quadratic_form(qd) + 0.5 * self.stiffness.quadratic_form(q)
    }
}

/// The continuous foundation's changes along the route: (k_e - k) M_e and (c_e - c) M_e on each
/// element whose midpoint's data differ from the parameters (k, c), so that where they do not the
/// matrices stay the uniform track's bit for bit.
/// A 4 x 4 element matrix (w and its rotation at both nodes).
type Element4 = [[f64; 4]; 4];

/// The rail element's translational mass (per unit mass per length), bending stiffness (per unit
/// EI) and, for a Timoshenko rail, rotary inertia (per unit rhoI) matrices.
fn element_matrices(element: RailElement, h: f64) -> (Element4, Element4, Option<Element4>) {
    match element {
        RailElement::EulerBernoulli => (element_mass(h), element_bending(h), None),
        RailElement::Timoshenko { phi, .. } => {
            let t = timoshenko::element(h, phi);
            (t.mass, t.stiffness, Some(t.rotary))
        }
    }
}

fn add_foundation_changes(
    track: &Track,
    (k, c): (f64, f64),
    route: &Route,
    origin: f64,
    damping: &mut SymBand,
    stiffness: &mut SymBand,
) {
    let h = track.element_length;
    // The foundation's kernel is the rail element's translational mass matrix (per unit mass).
    let (me, _, _) = element_matrices(track.element, h);
    for e in 0..track.elements {
        let (ke, ce) = route.foundation((k, c), origin + (e as f64 + 0.5) * h);
        if (ke, ce) == (k, c) {
            continue;
        }
        let (left, right) = (track.layout.node_dof(e), track.layout.node_dof(e + 1));
        let dof = |a: usize| if a < 2 { left + a } else { right + a - 2 };
        for (a, row) in me.iter().enumerate() {
            for (b, &m) in row.iter().enumerate().skip(a) {
                let (i, j) = (dof(a), dof(b));
                if track.free[i] && track.free[j] {
                    stiffness.add(i, j, (ke - k) * m);
                    damping.add(i, j, (ce - c) * m);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shape_functions_reproduce_a_cubic_and_its_derivatives() {
        let track = Track::new(&TrackConfig {
            length: 10.0,
            elements: 5,
            ends: TrackEnds::SimplySupported,
            ..Default::default()
        });
        let f = |x: f64| 0.1 * x * x * x - x * x + 2.0;
        let df = |x: f64| 0.3 * x * x - 2.0 * x;
        let ddf = |x: f64| 0.6 * x - 2.0;
        // Nodal values of the cubic on interior DOFs only (ends are eliminated, so test inside).
        let mut u = vec![0.0; track.dofs()];
        for node in 0..=5 {
            let x = node as f64 * 2.0;
            u[2 * node] = f(x);
            u[2 * node + 1] = df(x);
        }
        for &x in &[2.3, 4.0, 5.5, 7.9] {
            let s = track.shape_at(x).unwrap();
            assert!((s.interpolate(&u) - f(x)).abs() < 1e-12);
            assert!((s.slope(&u) - df(x)).abs() < 1e-12);
            assert!((s.curvature(&u) - ddf(x)).abs() < 1e-12);
        }
        assert_eq!(
            track.shape_at(4.0).unwrap().first_dof,
            4,
            "a node belongs to the element on its right"
        );
        assert_eq!(
            track.shape_at(10.0).unwrap().first_dof,
            8,
            "x = L belongs to the last element"
        );
        assert!(track.shape_at(10.0 + 1e-9).is_none());
        let just_short = track.shape_at(4.0 - 1e-13).unwrap();
        assert_eq!(
            (just_short.first_dof, just_short.n[0]),
            (4, 1.0),
            "round-off short of a node is on the node"
        );
    }

    #[test]
    fn mass_matrix_integrates_length_and_bending_annihilates_rigid_motion() {
        let track = Track::new(&TrackConfig {
            length: 6.0,
            elements: 3,
            ..Default::default()
        });
        let n = track.dofs();
        // Unconstrained copy to check ∫ 1 dx = L with the consistent mass.
        let (me, ke) = (element_mass(2.0), element_bending(2.0));
        let ones = [1.0, 0.0, 1.0, 0.0];
        let total: f64 = (0..4)
            .flat_map(|a| (0..4).map(move |b| (a, b)))
            .map(|(a, b)| ones[a] * me[a][b] * ones[b])
            .sum();
        assert!((total - 2.0).abs() < 1e-14);
        let tilt = [0.0, 1.0, 2.0, 1.0]; // w = x: bending energy zero
        let e: f64 = (0..4)
            .flat_map(|a| (0..4).map(move |b| (a, b)))
            .map(|(a, b)| tilt[a] * ke[a][b] * tilt[b])
            .sum();
        assert!(e.abs() < 1e-14);
        assert_eq!(n, 8);
        assert!(!track.free[0] && !track.free[6] && track.free[1]);
    }
}
