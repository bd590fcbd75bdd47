//! The rail as a Timoshenko beam (model.md 2f): the two-node interdependent-interpolation element
//! (Reddy 1997; Friedman and Kosmatka 1993), DOFs w and psi (the cross-section's rotation) at each
//! node. Its deflection is a cubic and its rotation a quadratic tied to it by the shear parameter
//! phi = 12 EI / (kGA h^2), so that the shear strain gamma = w' - psi is constant in the element and
//! the element is exact for a static point load at its nodes, with no shear locking. As phi -> 0 the
//! shapes become the Euler-Bernoulli Hermite cubics (psi -> w').
//!
//! The element's dynamic accuracy is what the issue found: its frequencies converge as h^2 (not h^4
//! as Hermite's), +3.9 % at the pinned-pinned mode with 2 elements per 0.625 m bay, +0.24 % with 8.
//! So the rail meshes each element of the track's mesh with [`SUBDIVISION`] of them (see
//! `Rail::elements_per_mesh_element`).

use super::beam::Shape;

/// Interdependent-interpolation elements per element of the track's mesh (`track.elements`,
/// `track.sleeper.elements`): 4 puts the pinned-pinned frequency at the default 2 elements per bay
/// within 0.25 % of the closed form (the contract asks 0.5 %).
pub const SUBDIVISION: usize = 4;

/// phi = 12 EI / (kGA h^2): the element's shear flexibility against its bending flexibility.
pub fn shear_parameter(ei: f64, kga: f64, h: f64) -> f64 {
    12.0 * ei / (kga * h * h)
}

/// The deflection's shape functions and their x-derivatives at local coordinate xi in [0, 1] of an
/// element of length h (DOFs w, psi of the left node, then of the right), with the flexibility at
/// that point that the wheel sees beyond them on a rail of bending stiffness EI
/// ([`shear_flexibility`]).
pub(crate) fn shape(xi: f64, h: f64, phi: f64, ei: f64) -> Shape {
    let (x2, x3) = (xi * xi, xi * xi * xi);
    let mu = 1.0 / (1.0 + phi);
    let half = 0.5 * phi;
    Shape {
        first_dof: 0,
        second_dof: 2,
        shear_flexibility: shear_flexibility(xi, h, phi, ei),
        n: [
            mu * (1.0 - 3.0 * x2 + 2.0 * x3 + phi * (1.0 - xi)),
            mu * h * (xi - 2.0 * x2 + x3 + half * (xi - x2)),
            mu * (3.0 * x2 - 2.0 * x3 + phi * xi),
            mu * h * (x3 - x2 - half * (xi - x2)),
        ],
        dn: [
            mu * (-6.0 * xi + 6.0 * x2 - phi) / h,
            mu * (1.0 - 4.0 * xi + 3.0 * x2 + half * (1.0 - 2.0 * xi)),
            mu * (6.0 * xi - 6.0 * x2 + phi) / h,
            mu * (3.0 * x2 - 2.0 * xi - half * (1.0 - 2.0 * xi)),
        ],
        ddn: [
            mu * (-6.0 + 12.0 * xi) / (h * h),
            mu * (-4.0 + 6.0 * xi - phi) / h,
            mu * (6.0 - 12.0 * xi) / (h * h),
            mu * (6.0 * xi - 2.0 + phi) / h,
        ],
    }
}

/// The deflection under a point force at local coordinate xi that the nodal interpolation misses,
/// per unit force, m/N: the element's own response with its nodes held (w = psi = 0 at both ends).
///
/// The element's shapes solve the unloaded beam exactly, so its nodal values are exact for a static
/// point force anywhere in it (on a bare span; the foundation's k M inside the element is not), and
/// the exact deflection under the force is N_w u plus that of the clamped-clamped Timoshenko span h
/// under the force at a = xi h, b = h - a. Splitting the span at the force into two such elements,
/// each exact, and condensing the force's node (w, psi) gives, with c = 12 EI / kGA = phi h²,
/// A = a (a² + c), B = b (b² + c) and N = (4 a² + c) B + (4 b² + c) A:
///   f = N A B / (EI (12 (A + B) N - 36 (a² - b²)² a² b²)),
/// 0 at the nodes (for phi > 0), a³ b³ / (3 EI h³) without shear (Euler-Bernoulli's clamped span), and at mid-span
/// h³ / (192 EI) + h / (4 kGA), of which the shear term is about 80x the bending one for the
/// default rail at h = 0.125 m (docs/track.md).
pub(crate) fn clamped_span_flexibility(xi: f64, h: f64, phi: f64, ei: f64) -> f64 {
    let (a, b, c) = (xi * h, (1.0 - xi) * h, phi * h * h);
    let (a2, b2) = (a * a, b * b);
    let (big_a, big_b) = (a * (a2 + c), b * (b2 + c));
    let n = (4.0 * a2 + c) * big_b + (4.0 * b2 + c) * big_a;
    let skew = (a2 - b2) * a * b;
    n * big_a * big_b / (ei * (12.0 * (big_a + big_b) * n - 36.0 * skew * skew))
}

/// The part of [`clamped_span_flexibility`] that shear adds to the Euler-Bernoulli clamped span's
/// a³ b³ / (3 EI h³), m/N: what a wheel inside the element sees in series with its contact
/// (contact::InSeries). The bending part, 1/80 of it at mid-element for the default rail at
/// h = 0.125 m (1.4e-4 of the static deflection), is the Hermite element's too, where the paper's
/// rail leaves it (model.md 2's mesh note): leaving it to both keeps the two rails apart by shear
/// alone, and the Timoshenko rail tending to the Euler-Bernoulli one as kGA grows (model.md 2f).
pub(crate) fn shear_flexibility(xi: f64, h: f64, phi: f64, ei: f64) -> f64 {
    let bending = (xi * (1.0 - xi)).powi(3) * h * h * h / (3.0 * ei);
    clamped_span_flexibility(xi, h, phi, ei) - bending
}

/// The rotation's shape functions psi = N_psi u and their x-derivatives.
fn rotation(xi: f64, h: f64, phi: f64) -> ([f64; 4], [f64; 4]) {
    let mu = 1.0 / (1.0 + phi);
    let x2 = xi * xi;
    (
        [
            mu * 6.0 * (x2 - xi) / h,
            mu * (1.0 - 4.0 * xi + 3.0 * x2 + phi * (1.0 - xi)),
            mu * 6.0 * (xi - x2) / h,
            mu * (3.0 * x2 - 2.0 * xi + phi * xi),
        ],
        [
            mu * 6.0 * (2.0 * xi - 1.0) / (h * h),
            mu * (6.0 * xi - 4.0 - phi) / h,
            mu * 6.0 * (1.0 - 2.0 * xi) / (h * h),
            mu * (6.0 * xi - 2.0 + phi) / h,
        ],
    )
}

/// One element's matrices, each per unit of its coefficient.
pub(crate) struct Element {
    /// ∫ N_w N_wᵀ dx (times m; the continuous foundation's k and c act on it too).
    pub mass: [[f64; 4]; 4],
    /// ∫ N_psi N_psiᵀ dx (times rhoI).
    pub rotary: [[f64; 4]; 4],
    /// (∫ N_psi' N_psi'ᵀ dx + (kGA / EI) ∫ g gᵀ dx) with g = N_w' - N_psi: the beam's stiffness
    /// per EI, bending and shear together.
    pub stiffness: [[f64; 4]; 4],
}

/// 4-point Gauss-Legendre on [0, 1]: exact for the degree-6 products of the cubic deflections.
fn gauss() -> [(f64, f64); 4] {
    let (a, b) = (
        (3.0 / 7.0 - 2.0 / 7.0 * 1.2_f64.sqrt()).sqrt(),
        (3.0 / 7.0 + 2.0 / 7.0 * 1.2_f64.sqrt()).sqrt(),
    );
    let (wa, wb) = ((18.0 + 30.0_f64.sqrt()) / 36.0, (18.0 - 30.0_f64.sqrt()) / 36.0);
    [(-b, wb), (-a, wa), (a, wa), (b, wb)].map(|(x, w)| (0.5 * (x + 1.0), 0.5 * w))
}

/// The element's matrices on length h with shear parameter phi.
pub(crate) fn element(h: f64, phi: f64) -> Element {
    let mut e = Element {
        mass: [[0.0; 4]; 4],
        rotary: [[0.0; 4]; 4],
        stiffness: [[0.0; 4]; 4],
    };
    // The shear strain is constant: gamma = mu phi [-1/h, -1/2, 1/h, -1/2] u, written out rather
    // than as N_w' - N_psi, whose difference of O(1) terms would lose it as kGA grows. Its energy
    // kGA h gamma², per EI: (12 / h) phi mu² (g u)².
    let mu = 1.0 / (1.0 + phi);
    let g = [-1.0 / h, -0.5, 1.0 / h, -0.5];
    let shear = 12.0 / h * phi * mu * mu;
    for (xi, w) in gauss() {
        let n = shape(xi, h, phi, 1.0).n;
        let (psi, dpsi) = rotation(xi, h, phi);
        for a in 0..4 {
            for b in 0..4 {
                e.mass[a][b] += w * h * n[a] * n[b];
                e.rotary[a][b] += w * h * psi[a] * psi[b];
                e.stiffness[a][b] += w * h * dpsi[a] * dpsi[b];
            }
        }
    }
    for a in 0..4 {
        for b in 0..4 {
            e.stiffness[a][b] += shear * g[a] * g[b];
        }
    }
    e
}

#[cfg(test)]
mod tests {
    use super::super::beam::{element_bending, element_mass, hermite};
    use super::*;

    /// The element's stiffness against the closed form of the two-node Timoshenko beam
    /// (Przemieniecki 1968): EI / ((1 + phi) h³) [12, 6h, -12, 6h; 6h, (4 + phi) h², -6h,
    /// (2 - phi) h²; ...], which the interdependent shapes reproduce exactly.
    #[test]
    fn stiffness_is_the_closed_form_timoshenko_element() {
        for (h, phi) in [(0.3125, 0.26), (0.1, 3.0), (1.0, 1e-3)] {
            let s = 1.0 / ((1.0 + phi) * h * h * h);
            let k = [
                [12.0, 6.0 * h, -12.0, 6.0 * h],
                [6.0 * h, (4.0 + phi) * h * h, -6.0 * h, (2.0 - phi) * h * h],
                [-12.0, -6.0 * h, 12.0, -6.0 * h],
                [6.0 * h, (2.0 - phi) * h * h, -6.0 * h, (4.0 + phi) * h * h],
            ];
            let e = element(h, phi);
            for (a, row) in k.iter().enumerate() {
                for (b, kab) in row.iter().enumerate() {
                    let want = s * kab;
                    assert!(
                        (e.stiffness[a][b] - want).abs() < 1e-12 * s * h * h,
                        "h {h} phi {phi} [{a}][{b}]: {} vs {want}",
                        e.stiffness[a][b]
                    );
                }
            }
        }
    }

    /// The element's own flexibility at xi against an independent condensation: the clamped span h
    /// split at the force into two elements (each exact for nodal forces), assembled, its ends held,
    /// the force's node (w, psi) solved for a unit force. Plus its limits: the Euler-Bernoulli
    /// clamped span a³ b³ / (3 EI h³) and the mid-span h³ / (192 EI) + h / (4 kGA).
    #[test]
    fn the_clamped_span_flexibility_is_its_condensation_under_the_force() {
        let (ei, kga) = (1.2831e7, 4.97e8);
        for h in [0.125, 0.5] {
            let phi = shear_parameter(ei, kga, h);
            for xi in [0.0, 1e-6, 0.1, 0.37, 0.5, 0.8, 1.0] {
                let f = clamped_span_flexibility(xi, h, phi, ei);
                let (a, b) = (xi * h, (1.0 - xi) * h);
                let condensed = if a == 0.0 || b == 0.0 {
                    0.0
                } else {
                    // The force's node is the right node of [0, a] and the left node of [a, h].
                    let (ka, kb) = (
                        element(a, shear_parameter(ei, kga, a)).stiffness,
                        element(b, shear_parameter(ei, kga, b)).stiffness,
                    );
                    let (kww, kwp, kpp) = (
                        ei * (ka[2][2] + kb[0][0]),
                        ei * (ka[2][3] + kb[0][1]),
                        ei * (ka[3][3] + kb[1][1]),
                    );
                    kpp / (kww * kpp - kwp * kwp)
                };
                let scale = h / kga;
                assert!(
                    (f - condensed).abs() < 1e-9 * scale,
                    "h {h} xi {xi}: {f:e} vs condensed {condensed:e}"
                );
            }
            let mid = clamped_span_flexibility(0.5, h, phi, ei);
            let want = h.powi(3) / (192.0 * ei) + h / (4.0 * kga);
            assert!((mid / want - 1.0).abs() < 1e-12, "mid-span {mid:e} vs {want:e}");
            let xi = 0.3;
            let eb = clamped_span_flexibility(xi, h, 0.0, ei);
            let want = (xi * (1.0 - xi)).powi(3) * h.powi(3) / (3.0 * ei);
            assert!((eb / want - 1.0).abs() < 1e-12, "without shear {eb:e} vs {want:e}");
            let shear = shear_flexibility(0.5, h, phi, ei);
            assert!(
                (shear / (h / (4.0 * kga)) - 1.0).abs() < 1e-12,
                "mid-span shear {shear:e}"
            );
            assert_eq!(shear_flexibility(0.0, h, phi, ei), 0.0, "at a node");
            assert_eq!(shear_flexibility(1.0, h, phi, ei), 0.0, "at a node");
        }
    }

    /// phi -> 0 (kGA -> infinity) gives the Hermite element: shapes, mass and stiffness.
    #[test]
    fn without_shear_flexibility_it_is_the_hermite_element() {
        let (h, phi) = (0.5, 1e-12);
        let (e, me, ke) = (element(h, phi), element_mass(h), element_bending(h));
        for a in 0..4 {
            for b in 0..4 {
                assert!((e.mass[a][b] - me[a][b]).abs() < 1e-12, "mass [{a}][{b}]");
                assert!(
                    (e.stiffness[a][b] - ke[a][b]).abs() < 1e-9 * ke[0][0],
                    "stiffness [{a}][{b}]"
                );
            }
        }
        let (t, hm) = (shape(0.3, h, phi, 1.0), hermite(0.3, h));
        for a in 0..4 {
            assert!((t.n[a] - hm.n[a]).abs() < 1e-12 && (t.dn[a] - hm.dn[a]).abs() < 1e-11);
            assert!((t.ddn[a] - hm.ddn[a]).abs() < 1e-10);
        }
    }

    /// The shear strain written out is N_w' - N_psi, and the derivatives are the shapes'.
    #[test]
    fn the_shear_strain_and_derivatives_follow_from_the_shapes() {
        let (h, phi) = (0.2, 0.7);
        let mu = 1.0 / (1.0 + phi);
        let g = [-1.0 / h, -0.5, 1.0 / h, -0.5];
        for xi in [0.0, 0.2, 0.55, 1.0] {
            let s = shape(xi, h, phi, 1.0);
            let (psi, dpsi) = rotation(xi, h, phi);
            let d = 1e-6;
            let (sp, sm) = (shape(xi + d, h, phi, 1.0), shape(xi - d, h, phi, 1.0));
            let (pp, pm) = (rotation(xi + d, h, phi).0, rotation(xi - d, h, phi).0);
            for a in 0..4 {
                assert!((s.dn[a] - psi[a] - mu * phi * g[a]).abs() < 1e-12, "gamma {a} at {xi}");
                let fd = |p: f64, m: f64| (p - m) / (2.0 * d * h);
                assert!((fd(sp.n[a], sm.n[a]) - s.dn[a]).abs() < 1e-6, "w' {a}");
                assert!((fd(sp.dn[a], sm.dn[a]) - s.ddn[a]).abs() < 1e-5, "w'' {a}");
                assert!((fd(pp[a], pm[a]) - dpsi[a]).abs() < 1e-5, "psi' {a}");
            }
        }
    }
}
