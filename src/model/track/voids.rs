//! Voided sleepers (model.md 2e): the layer under a sleeper with a gap g > 0 (support 2: k_s, c_s
//! to the ground; support 3: k_b, c_b to its ballast mass) bears only when closed,
//!   F = k (e - g) + c e_t  while e >= g and that is >= 0, else F = 0,
//! with e the layer's compression (z_i, or z_i - z_b,i) and e_t its rate.
//!
//! How it is solved: the track's matrices hold a voided layer only while it bears, and a bearing
//! layer's offset -k g is a constant force k g on its DOFs ([`super::TrackMatrices`]'s preload).
//! Within a step the set of bearing layers is iterated to convergence (the simulation solves the
//! step for an assumed set, reads the set the end state gives, and solves again from the step's
//! start until the two agree), each solve with the wheels' contact set iterated inside it; the
//! start's static equilibrium iterates the same way. A change of the set reassembles the matrices
//! (the load's and the reference solver's); the fast stepper factors the track with every voided
//! layer bearing and takes the open ones out as a low-rank correction ([`Voids::open_layers`],
//! solver/open_layers.rs), so that neither a change of the set nor a shift that only moves the
//! voids through the window refactors it.

use super::route::Route;
use super::{Shape, Support, Track, TrackConfig};

/// One voided sleeper of the computed track.
#[derive(Clone, Debug, PartialEq)]
pub struct Void {
    /// The sleeper's index in the computed track.
    pub sleeper: usize,
    /// The gap g, m.
    pub gap: f64,
    /// The layer's stiffness and damping there (the route's values).
    pub k: f64,
    pub c: f64,
    /// The layer's compression from the track vector: z_i (support 2), z_i - z_b,i (support 3).
    pub layer: Shape,
}

/// The voided sleepers (gap > 0) of the computed track, by sleeper index.
#[derive(Clone, Debug, PartialEq)]
pub struct Voids {
    pub voids: Vec<Void>,
}

impl Voids {
    /// The voids of `track` (its rear end at route position `origin`); None when it has none.
    pub fn new(track: &Track, cfg: &TrackConfig, route: &Route, origin: f64) -> Option<Self> {
        let voids: Vec<Void> = (0..track.sleepers())
            .filter_map(|i| {
                let x = origin + track.sleeper_x(i);
                let gap = route.gap(x);
                (gap > 0.0).then(|| {
                    let local = route.sleeper(&cfg.sleepers, x);
                    let z = track.layout.sleeper_dof(i).expect("a sleeper has a DOF");
                    let (k, c, below) = match track.layout.support {
                        Support::TwoLayer => (local.substructure_k, local.substructure_c, 0.0),
                        Support::ThreeLayer => (local.ballast_k, local.ballast_c, -1.0),
                        Support::Continuous => unreachable!("the continuous support has no sleepers"),
                    };
                    Void {
                        sleeper: i,
                        gap,
                        k,
                        c,
                        layer: Shape {
                            first_dof: z,
                            second_dof: z,
                            n: [1.0, below, 0.0, 0.0],
                            ..Shape::default()
                        },
                    }
                })
            })
            .collect();
        (!voids.is_empty()).then_some(Self { voids })
    }

    /// The void of sleeper i, if it has one.
    pub fn of_sleeper(&self, i: usize) -> Option<usize> {
        self.voids.binary_search_by_key(&i, |v| v.sleeper).ok()
    }

    /// The layers open in `bearing`, as the fast stepper takes them out of its track with every
    /// layer bearing (solver/open_layers.rs): each compression's shape (sleeper and ballast DOFs,
    /// never fixed: only the rail's end nodes are), k and c; a layer with neither changes nothing.
    pub fn open_layers<'a>(&'a self, bearing: &'a [bool]) -> impl Iterator<Item = (Shape, f64, f64)> + 'a {
        self.voids
            .iter()
            .zip(bearing)
            .filter(|&(v, &bears)| !bears && (v.k > 0.0 || v.c > 0.0))
            .map(|(v, _)| (v.layer, v.k, v.c))
    }

    /// Which layers bear in the state (q, q̇): closed (e >= g) and pushing (k (e - g) + c e_t >= 0).
    pub fn bearing(&self, q: &[f64], qd: &[f64], out: &mut [bool]) {
        for (v, bears) in self.voids.iter().zip(out) {
            let (e, e_t) = (v.layer.interpolate(q), v.layer.interpolate(qd));
            *bears = e >= v.gap && v.k * (e - v.gap) + v.c * e_t >= 0.0;
        }
    }

    /// The force in void j's layer in the state (q, q̇), N (0 while open), and its open gap, m.
    pub fn force_and_gap(&self, j: usize, q: &[f64], qd: &[f64]) -> (f64, f64) {
        let v = &self.voids[j];
        let (e, e_t) = (v.layer.interpolate(q), v.layer.interpolate(qd));
        if e >= v.gap {
            ((v.k * (e - v.gap) + v.c * e_t).max(0.0), 0.0)
        } else {
            (0.0, v.gap - e)
        }
    }
}
