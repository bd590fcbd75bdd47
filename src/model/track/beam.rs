//! The rail's beam theory ([`Rail`], `track.rail`) and its elements: the Euler-Bernoulli Hermite
//! cubics N, N', N'' with the consistent element matrices ∫ N Nᵀ dx and ∫ N'' N''ᵀ dx (model.md
//! section 2), or the Timoshenko rail's interdependent-interpolation element ([`super::timoshenko`],
//! model.md 2f). The track assembles them; the rail under a wheel reads a [`Shape`] of the
//! element's own deflection interpolation.

use super::timoshenko;
use serde::{Deserialize, Serialize};

/// The rail's beam theory (`track.rail`; its codes and `Default`, the start, are the seam's).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Rail {
    /// Bending only (the paper's): DOFs w, w' per node.
    EulerBernoulli,
    /// Shear and rotary inertia too (kGA, rhoI): DOFs w, psi per node.
    Timoshenko,
}

impl Rail {
    /// Elements of the rail per element of the track's mesh (`track.elements`,
    /// `track.sleeper.elements`): the Timoshenko element converges as h² and needs a finer mesh
    /// than the Hermite cubics for the same accuracy ([`timoshenko::SUBDIVISION`]).
    pub fn elements_per_mesh_element(self) -> usize {
        match self {
            Self::EulerBernoulli => 1,
            Self::Timoshenko => timoshenko::SUBDIVISION,
        }
    }
}

/// The element the rail is assembled from, with what its shapes depend on.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum RailElement {
    /// Hermite cubics.
    EulerBernoulli,
    /// The interdependent-interpolation element with shear parameter phi = 12 EI / (kGA h²) on a
    /// rail of bending stiffness EI.
    Timoshenko { phi: f64, ei: f64 },
}

impl RailElement {
    /// The deflection's shape functions at local coordinate xi in [0, 1] of an element of length h.
    pub fn shape(self, xi: f64, h: f64) -> Shape {
        match self {
            Self::EulerBernoulli => hermite(xi, h),
            Self::Timoshenko { phi, ei } => timoshenko::shape(xi, h, phi, ei),
        }
    }
}

/// The rail deflection's shape functions of one element evaluated at a point, with the end
/// conditions applied (entries of eliminated DOFs are zero). The second DOF of a node is w' on the
/// Euler-Bernoulli rail, the rotation psi on the Timoshenko rail.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Shape {
    /// Global index of the element's first DOF (w of its left node).
    pub first_dof: usize,
    /// Global index of w of its right node: first_dof + 2 on a bare rail, further on where a
    /// sleeper's (and ballast mass's) DOFs sit between the two nodes (track::supports).
    pub second_dof: usize,
    pub n: [f64; 4],
    pub dn: [f64; 4],
    pub ddn: [f64; 4],
    /// The deflection under a point force here that N misses through shear, per unit force, m/N:
    /// the Timoshenko element's with its nodes held ([`timoshenko::shear_flexibility`]), which a
    /// wheel sees in series with its contact. 0 on the Euler-Bernoulli rail: the paper's model reads
    /// the Hermite interpolation alone (its element passing is model.md 2's mesh note).
    pub shear_flexibility: f64,
}

impl Shape {
    /// Global index of the element's local DOF a (0, 1: w, w' of the left node; 2, 3: of the right).
    #[inline(always)]
    pub fn dof(&self, a: usize) -> usize {
        if a < 2 {
            self.first_dof + a
        } else {
            self.second_dof + a - 2
        }
    }

    /// The last global DOF index the element touches.
    pub fn last_dof(&self) -> usize {
        self.second_dof + 1
    }

    /// Σ N_a u[dof(a)]
    pub fn interpolate(&self, u: &[f64]) -> f64 {
        self.dot(&self.n, u)
    }
    pub fn slope(&self, u: &[f64]) -> f64 {
        self.dot(&self.dn, u)
    }
    pub fn curvature(&self, u: &[f64]) -> f64 {
        self.dot(&self.ddn, u)
    }
    /// f[dof(a)] += force * N_a (a point force's consistent nodal loads).
    pub fn spread(&self, force: f64, f: &mut [f64]) {
        for a in 0..4 {
            f[self.dof(a)] += force * self.n[a];
        }
    }

    #[inline(always)]
    fn dot(&self, a: &[f64; 4], u: &[f64]) -> f64 {
        let (l, r) = (
            &u[self.first_dof..self.first_dof + 2],
            &u[self.second_dof..self.second_dof + 2],
        );
        a[0] * l[0] + a[1] * l[1] + a[2] * r[0] + a[3] * r[1]
    }
}

/// Hermite cubics on an element of length h at local coordinate xi in [0, 1];
/// derivatives with respect to x.
pub(crate) fn hermite(xi: f64, h: f64) -> Shape {
    let (x2, x3) = (xi * xi, xi * xi * xi);
    Shape {
        first_dof: 0,
        second_dof: 2,
        shear_flexibility: 0.0,
        n: [
            1.0 - 3.0 * x2 + 2.0 * x3,
            h * (xi - 2.0 * x2 + x3),
            3.0 * x2 - 2.0 * x3,
            h * (x3 - x2),
        ],
        dn: [
            (-6.0 * xi + 6.0 * x2) / h,
            1.0 - 4.0 * xi + 3.0 * x2,
            (6.0 * xi - 6.0 * x2) / h,
            3.0 * x2 - 2.0 * xi,
        ],
        ddn: [
            (-6.0 + 12.0 * xi) / (h * h),
            (-4.0 + 6.0 * xi) / h,
            (6.0 - 12.0 * xi) / (h * h),
            (-2.0 + 6.0 * xi) / h,
        ],
    }
}

/// ∫₀ʰ N Nᵀ dx for the Hermite cubics.
pub(crate) fn element_mass(h: f64) -> [[f64; 4]; 4] {
    let s = h / 420.0;
    [
        [156.0 * s, 22.0 * h * s, 54.0 * s, -13.0 * h * s],
        [22.0 * h * s, 4.0 * h * h * s, 13.0 * h * s, -3.0 * h * h * s],
        [54.0 * s, 13.0 * h * s, 156.0 * s, -22.0 * h * s],
        [-13.0 * h * s, -3.0 * h * h * s, -22.0 * h * s, 4.0 * h * h * s],
    ]
}

/// ∫₀ʰ N'' N''ᵀ dx for the Hermite cubics.
pub(crate) fn element_bending(h: f64) -> [[f64; 4]; 4] {
    let s = 1.0 / (h * h * h);
    [
        [12.0 * s, 6.0 * h * s, -12.0 * s, 6.0 * h * s],
        [6.0 * h * s, 4.0 * h * h * s, -6.0 * h * s, 2.0 * h * h * s],
        [-12.0 * s, -6.0 * h * s, 12.0 * s, -6.0 * h * s],
        [6.0 * h * s, 2.0 * h * h * s, -6.0 * h * s, 4.0 * h * h * s],
    ]
}
