//! The reference step: assemble the whole coupled system B(t) q̈ + C(t) q̇ + K(t) q = F(t)
//! at the end of the step, as written in the paper (eqs. 6-9), and solve the Newmark
//! equation (K + a0 B + a1 C) d = F - C ẋ* - K x* for the increment with a sparse LU.
//! Slow and plain: it is the check on the fast solver.
//!
//! Unknowns: the track DOFs, then per vehicle either all 10 DOFs (two-way Hertz) or the six
//! sprung DOFs (rigid: the wheelsets follow the rail, V = N q).

use crate::model::config::ContactModel;
use crate::model::contact::constraint_force;
use crate::model::newmark::Newmark;
use crate::model::simulation::{State, System};
use crate::model::track::Shape;
use crate::model::vehicle::{wheelset_dof, Vector10, DOFS, SPRUNG, WHEELSETS};
use faer::linalg::solvers::Solve;
use faer::sparse::{SparseColMat, Triplet};
use faer::Mat;

/// The three matrices of the system and its load, as triplets.
struct Assembly {
    n: usize,
    mass: Vec<Triplet<usize, usize, f64>>,
    damping: Vec<Triplet<usize, usize, f64>>,
    stiffness: Vec<Triplet<usize, usize, f64>>,
    load: Vec<f64>,
}

impl Assembly {
    fn add(list: &mut Vec<Triplet<usize, usize, f64>>, row: usize, col: usize, val: f64) {
        if val != 0.0 {
            list.push(Triplet { row, col, val });
        }
    }
}

pub fn advance(sys: &System, nm: &Newmark, state: &mut State) -> Result<(), String> {
    let t1 = state.time + nm.h;
    let rigid = sys.config.contact == ContactModel::Rigid;
    let per_vehicle = if rigid { SPRUNG } else { DOFS };
    let shapes: Vec<Option<Shape>> = (0..sys.train.axles()).map(|j| sys.track.shape_at(sys.train.axle_position(j, t1))).collect();
    let asm = assemble(sys, &shapes, per_vehicle, rigid, t1);
    // Old state in the unknowns' order.
    let pack = |track: &[f64], veh: &[f64]| -> Vec<f64> {
        let mut u = track.to_vec();
        for iv in 0..sys.train.vehicles {
            u.extend_from_slice(&veh[DOFS * iv..DOFS * iv + per_vehicle]);
        }
        u
    };
    let (x, xd, xdd) = (pack(&state.q, &state.x), pack(&state.qd, &state.xd), pack(&state.qdd, &state.xdd));
    let mut x_pred = vec![0.0; asm.n];
    let mut v_pred = vec![0.0; asm.n];
    nm.predict_all(&x, &xd, &xdd, &mut x_pred, &mut v_pred);
    let mut rhs = asm.load.clone();
    let mut effective = Vec::with_capacity(asm.mass.len() + asm.damping.len() + asm.stiffness.len());
    for (list, scale, pred) in [(&asm.mass, nm.a0, None), (&asm.damping, nm.a1, Some(&v_pred)), (&asm.stiffness, 1.0, Some(&x_pred))] {
        for t in list {
            effective.push(Triplet { row: t.row, col: t.col, val: scale * t.val });
            if let Some(p) = pred {
                rhs[t.row] -= t.val * p[t.col];
            }
        }
    }
    for (i, free) in sys.track.free.iter().enumerate() {
        if !free {
            effective.push(Triplet { row: i, col: i, val: 1.0 });
        }
    }
    let matrix = SparseColMat::<usize, f64>::try_new_from_triplets(asm.n, asm.n, &effective).map_err(|e| format!("assembly: {e:?}"))?;
    let lu = matrix.sp_lu().map_err(|e| format!("sparse LU: {e:?}"))?;
    let mut sol = Mat::<f64>::from_fn(asm.n, 1, |i, _| rhs[i]);
    lu.solve_in_place(sol.as_mut());
    let d: Vec<f64> = (0..asm.n).map(|i| sol[(i, 0)]).collect();
    let (mut x1, mut xd1, mut xdd1) = (vec![0.0; asm.n], vec![0.0; asm.n], vec![0.0; asm.n]);
    nm.correct_all(&x_pred, &v_pred, &d, &mut x1, &mut xd1, &mut xdd1);
    unpack(sys, state, &shapes, per_vehicle, rigid, [&x1, &xd1, &xdd1]);
    Ok(())
}

fn assemble(sys: &System, shapes: &[Option<Shape>], per_vehicle: usize, rigid: bool, t1: f64) -> Assembly {
    let nt = sys.track.dofs();
    let t = &sys.config.track;
    let n = nt + per_vehicle * sys.train.vehicles;
    let mut asm = Assembly { n, mass: vec![], damping: vec![], stiffness: vec![], load: vec![0.0; n] };
    // Track: B = m M, C = c M + mu EI Kb, K = EI Kb + k M.
    for i in 0..nt {
        for j in i.saturating_sub(3)..(i + 4).min(nt) {
            let (mij, kij) = (sys.track.mass.get(i, j), sys.track.bending.get(i, j));
            Assembly::add(&mut asm.mass, i, j, t.mass * mij);
            Assembly::add(&mut asm.damping, i, j, t.c * mij + t.mu * t.ei * kij);
            Assembly::add(&mut asm.stiffness, i, j, t.ei * kij + t.k * mij);
        }
    }
    let mats = &sys.vehicle;
    for iv in 0..sys.train.vehicles {
        let base = nt + per_vehicle * iv;
        for a in 0..per_vehicle {
            for b in 0..per_vehicle {
                Assembly::add(&mut asm.mass, base + a, base + b, mats.mass[(a, b)]);
                Assembly::add(&mut asm.damping, base + a, base + b, mats.damping[(a, b)]);
                Assembly::add(&mut asm.stiffness, base + a, base + b, mats.stiffness[(a, b)]);
            }
        }
        if !rigid {
            for w in 0..WHEELSETS {
                Assembly::add(&mut asm.stiffness, base + wheelset_dof(w), base + wheelset_dof(w), sys.config.kh);
            }
        }
    }
    for (j, shape) in shapes.iter().enumerate() {
        let Some(s) = shape else { continue };
        for a in 0..4 {
            asm.load[s.first_dof + a] += sys.train.axle_load * s.n[a];
        }
        if rigid {
            add_rigid_axle(&mut asm, sys, s, nt + per_vehicle * (j / WHEELSETS), j % WHEELSETS);
        } else {
            add_hertz_axle(&mut asm, sys.config.kh, s, nt + per_vehicle * (j / WHEELSETS) + wheelset_dof(j % WHEELSETS));
        }
    }
    for &(d, f) in &sys.config.moving_forces {
        if let Some(s) = sys.track.shape_at(sys.train.front(t1) - d) {
            for a in 0..4 {
                asm.load[s.first_dof + a] += f * s.n[a];
            }
        }
    }
    asm
}

/// P = kH (V - N q): stiffness kH [N Nᵀ, -N; -Nᵀ, 1] (the wheelset's kH is already in).
fn add_hertz_axle(asm: &mut Assembly, kh: f64, s: &Shape, wheel: usize) {
    for a in 0..4 {
        for b in 0..4 {
            Assembly::add(&mut asm.stiffness, s.first_dof + a, s.first_dof + b, kh * s.n[a] * s.n[b]);
        }
        Assembly::add(&mut asm.stiffness, s.first_dof + a, wheel, -kh * s.n[a]);
        Assembly::add(&mut asm.stiffness, wheel, s.first_dof + a, -kh * s.n[a]);
    }
}

/// V = N q, V̇ = N q̇ + v N' q, V̈ = N q̈ + 2 v N' q̇ + v² N'' q substituted into the wheelset
/// equation, which the track takes (premultiplied by N) as -P; the sprung rows see V, V̇.
fn add_rigid_axle(asm: &mut Assembly, sys: &System, s: &Shape, base: usize, w: usize) {
    let v = sys.config.speed;
    let mats = &sys.vehicle;
    let wd = wheelset_dof(w);
    let (mw, cw, kw) = (mats.mass[(wd, wd)], mats.damping[(wd, wd)], mats.stiffness[(wd, wd)]);
    for a in 0..4 {
        let (ra, na) = (s.first_dof + a, s.n[a]);
        for b in 0..4 {
            let cb = s.first_dof + b;
            Assembly::add(&mut asm.mass, ra, cb, na * mw * s.n[b]);
            Assembly::add(&mut asm.damping, ra, cb, na * (2.0 * v * mw * s.dn[b] + cw * s.n[b]));
            Assembly::add(&mut asm.stiffness, ra, cb, na * (v * v * mw * s.ddn[b] + v * cw * s.dn[b] + kw * s.n[b]));
        }
        for r in 0..SPRUNG {
            // track rows: N (C_Vr ṙ + K_Vr r); sprung rows: C_rV V̇ + K_rV V.
            Assembly::add(&mut asm.damping, ra, base + r, na * mats.damping[(wd, r)]);
            Assembly::add(&mut asm.stiffness, ra, base + r, na * mats.stiffness[(wd, r)]);
            Assembly::add(&mut asm.damping, base + r, ra, mats.damping[(r, wd)] * na);
            Assembly::add(&mut asm.stiffness, base + r, ra, mats.damping[(r, wd)] * v * s.dn[a] + mats.stiffness[(r, wd)] * na);
        }
    }
}

fn unpack(sys: &System, state: &mut State, shapes: &[Option<Shape>], per_vehicle: usize, rigid: bool, new: [&Vec<f64>; 3]) {
    let nt = sys.track.dofs();
    let v = sys.config.speed;
    state.q.copy_from_slice(&new[0][..nt]);
    state.qd.copy_from_slice(&new[1][..nt]);
    state.qdd.copy_from_slice(&new[2][..nt]);
    for iv in 0..sys.train.vehicles {
        let src = nt + per_vehicle * iv;
        let dst = DOFS * iv;
        for (target, from) in [(&mut state.x, new[0]), (&mut state.xd, new[1]), (&mut state.xdd, new[2])] {
            target[dst..dst + per_vehicle].copy_from_slice(&from[src..src + per_vehicle]);
        }
        for w in 0..WHEELSETS {
            let j = WHEELSETS * iv + w;
            let k = dst + wheelset_dof(w);
            if rigid {
                let (x, xd, xdd) = match shapes[j] {
                    Some(s) => (
                        s.interpolate(&state.q),
                        s.interpolate(&state.qd) + v * s.slope(&state.q),
                        s.interpolate(&state.qdd) + 2.0 * v * s.slope(&state.qd) + v * v * s.curvature(&state.q),
                    ),
                    None => (0.0, 0.0, 0.0),
                };
                state.x[k] = x;
                state.xd[k] = xd;
                state.xdd[k] = xdd;
            } else {
                let rail = shapes[j].map_or(0.0, |s| s.interpolate(&state.q));
                state.p[j] = sys.config.kh * (state.x[k] - rail);
            }
        }
        if rigid {
            let slice = |v: &Vec<f64>| Vector10::from_column_slice(&v[dst..dst + DOFS]);
            let p = constraint_force(&sys.vehicle, &slice(&state.x), &slice(&state.xd), &slice(&state.xdd));
            state.p[WHEELSETS * iv..WHEELSETS * (iv + 1)].copy_from_slice(p.as_slice());
        }
    }
}
