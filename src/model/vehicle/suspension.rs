//! The suspensions of one vehicle as matrices: the primary (wheelset to bogie) and secondary
//! (bogie to body) spring-dampers, from the elongations of model.md section 3, and the body's
//! bending mode.

use super::wheelset_dof;
use super::{BodyBending, VehicleConfig, VehicleMatrix, VehicleVector, BODY_BENDING, BODY_PHI, BODY_Z, BOGIE};

/// Mass, damping and stiffness matrices of one vehicle, from
/// U = 1/2 Σ k e², D = 1/2 Σ c ė² over the suspension elongations e (and the bending mode's
/// modal mass, stiffness and damping).
#[derive(Clone, Debug, PartialEq)]
pub struct VehicleMatrices {
    pub mass: VehicleMatrix,
    pub damping: VehicleMatrix,
    pub stiffness: VehicleMatrix,
    pub bending: BodyBending,
    /// The secondary suspension's elongation at bogie k per unit of each DOF,
    /// e_k = zt_k - (zc + xi_k phic + phi(xi_k) z_b): also where a force between bogie and body
    /// acts (a force f extending it loads the vehicle with f times this).
    pub secondary: [VehicleVector; 2],
}

pub fn matrices(v: &VehicleConfig) -> VehicleMatrices {
    let bending = BodyBending::of(v);
    let mut mass = VehicleMatrix::zeros();
    let mut damping = VehicleMatrix::zeros();
    let mut stiffness = VehicleMatrix::zeros();
    for (i, m) in [v.mc, v.jc, v.mt, v.jt, v.mt, v.jt].into_iter().enumerate() {
        mass[(i, i)] = m;
    }
    for j in 0..super::WHEELSETS {
        mass[(wheelset_dof(j), wheelset_dof(j))] = v.mw;
    }
    let b = BODY_BENDING;
    match bending {
        // Held at zero: its equation is z_b'' + z_b = 0 with nothing acting on it.
        BodyBending::Rigid => (mass[(b, b)], stiffness[(b, b)]) = (1.0, 1.0),
        BodyBending::Flexible(mode) => {
            (mass[(b, b)], stiffness[(b, b)], damping[(b, b)]) = (mode.modal_mass, mode.stiffness, mode.damping);
        }
    }
    let shape = bending.at_bogies();
    let secondary = [0, 1].map(|k| {
        let mut g = VehicleVector::zeros();
        g[BOGIE[k].0] = 1.0;
        g[BODY_Z] = -1.0;
        g[BODY_PHI] = -[v.a, -v.a][k];
        g[BODY_BENDING] = -shape[k];
        g
    });
    for (k, g) in secondary.iter().enumerate() {
        stiffness += v.k2 * g * g.transpose();
        damping += v.c2 * g * g.transpose();
        for (side, eta) in [(0, v.b), (1, -v.b)] {
            // primary: e = V_j - (zt_k + eta phit_k)
            let mut g = VehicleVector::zeros();
            g[wheelset_dof(2 * k + side)] = 1.0;
            g[BOGIE[k].0] = -1.0;
            g[BOGIE[k].1] = -eta;
            stiffness += v.k1 * g * g.transpose();
            damping += v.c1 * g * g.transpose();
        }
    }
    VehicleMatrices {
        mass,
        damping,
        stiffness,
        bending,
        secondary,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_rigid_vertical_translation_strains_no_spring() {
        let m = matrices(&VehicleConfig::default());
        let mut up = VehicleVector::zeros();
        for i in [BODY_Z, BOGIE[0].0, BOGIE[1].0]
            .into_iter()
            .chain((0..4).map(wheelset_dof))
        {
            up[i] = 1.0;
        }
        assert!((m.stiffness * up).norm() < 1e-6);
        assert!((m.damping * up).norm() < 1e-6);
        assert!((m.stiffness - m.stiffness.transpose()).norm() == 0.0);
    }
}
