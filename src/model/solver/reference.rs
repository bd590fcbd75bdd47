//! The reference step: assemble the whole coupled system B(t) q̈ + C(t) q̇ + K(t) q = F(t)
//! at the end of the step, as written in the paper (eqs. 6-9), and solve the Newmark
//! equation (K + a0 B + a1 C) d = F - C ẋ* - K x* for the increment with a sparse LU.
//! Slow and plain: it is the check on the fast solver.
//!
//! Unknowns: the track DOFs, then per vehicle either all its DOFs (the Hertz laws, each wheel a
//! spring linearised by its law) or the sprung DOFs (rigid: the wheelsets follow the rail,
//! V = N q + r); a rigid body's bending coordinate, held at zero, is none.

use super::StepFailure;
use crate::model::contact::rigid::constraint_force;
use crate::model::contact::{AxleContact, ContactLaw, ContactSet};
use crate::model::inputs::Inputs;
use crate::model::numerics::newmark::Newmark;
use crate::model::rail::{AtWheel, RailMotion};
use crate::model::state::State;
use crate::model::system::System;
use crate::model::track::Shape;
use crate::model::train::{vehicle_axles, vehicle_dof, vehicle_dofs, Axle, TrainMotion};
use crate::model::vehicle::{wheelset_dof, BodyBending, VehicleVector, BODY_BENDING, DOFS, SPRUNG};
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

/// The vehicle DOFs that are unknowns, in order: all of them with springs, the sprung ones when
/// the wheelsets follow the rail; without a rigid body's z_b, which stays at zero.
fn vehicle_unknowns(law: ContactLaw, bending: BodyBending) -> Vec<usize> {
    let last = if law.is_constraint() { SPRUNG } else { DOFS };
    let held = match bending {
        BodyBending::Rigid => Some(BODY_BENDING),
        BodyBending::Flexible(_) => None,
    };
    (0..last).filter(|&d| Some(d) != held).collect()
}

/// One step, the contact law iterated to convergence: each iteration assembles and factors the
/// whole system with the wheels' current linearisation.
pub fn advance(sys: &System, nm: &Newmark, contacts: &mut ContactSet, state: &mut State) -> Result<(), StepFailure> {
    let unknowns = vehicle_unknowns(sys.law, sys.vehicle.bending);
    start_at_prediction(sys, nm, contacts, state);
    for _ in 0..sys.config.solver.contact_iterations {
        let solution = solve(sys, nm, contacts, state, &unknowns)?;
        if relinearise(sys, contacts, &solution[0], &unknowns) {
            unpack(
                sys,
                contacts,
                state,
                &unknowns,
                [&solution[0], &solution[1], &solution[2]],
            );
            return Ok(());
        }
    }
    Err(StepFailure::NotConverged { axle: 0 })
}

/// The law's first linearisation at the predicted compression δ* = V* - N q* - r (as the fast
/// solver starts).
fn start_at_prediction(sys: &System, nm: &Newmark, contacts: &mut ContactSet, state: &State) {
    if !sys.law.iterates() {
        return;
    }
    for j in 0..contacts.axles.len() {
        let (axle, shape, irregularity) = (
            contacts.axles[j].axle,
            contacts.axles[j].shape,
            contacts.axles[j].irregularity,
        );
        let k = axle.dof();
        let v = nm.predict(state.x[k], state.xd[k], state.xdd[k]).0;
        let w = shape.map_or(0.0, |s| {
            (0..4)
                .map(|a| s.n[a] * nm.predict(state.q[s.dof(a)], state.qd[s.dof(a)], state.qdd[s.dof(a)]).0)
                .sum()
        });
        contacts.linearise(j, v - w - irregularity.w);
    }
}

/// The end-of-step unknowns (x, ẋ, ẍ in the unknowns' order) for the current linearisation.
fn solve(
    sys: &System,
    nm: &Newmark,
    contacts: &ContactSet,
    state: &State,
    unknowns: &[usize],
) -> Result<[Vec<f64>; 3], StepFailure> {
    let asm = assemble(sys, contacts, &state.inputs, unknowns);
    // Old state in the unknowns' order.
    let pack = |track: &[f64], veh: &[f64]| -> Vec<f64> {
        let mut u = track.to_vec();
        for iv in 0..sys.train.vehicles {
            u.extend(unknowns.iter().map(|&d| veh[vehicle_dof(iv, d)]));
        }
        u
    };
    let (x, xd, xdd) = (
        pack(&state.q, &state.x),
        pack(&state.qd, &state.xd),
        pack(&state.qdd, &state.xdd),
    );
    let mut x_pred = vec![0.0; asm.n];
    let mut v_pred = vec![0.0; asm.n];
    nm.predict_all(&x, &xd, &xdd, &mut x_pred, &mut v_pred);
    let mut rhs = asm.load.clone();
    let mut effective = Vec::with_capacity(asm.mass.len() + asm.damping.len() + asm.stiffness.len());
    for (list, scale, pred) in [
        (&asm.mass, nm.a0, None),
        (&asm.damping, nm.a1, Some(&v_pred)),
        (&asm.stiffness, 1.0, Some(&x_pred)),
    ] {
        for t in list {
            effective.push(Triplet {
                row: t.row,
                col: t.col,
                val: scale * t.val,
            });
            if let Some(p) = pred {
                rhs[t.row] -= t.val * p[t.col];
            }
        }
    }
    for (i, free) in sys.track.free.iter().enumerate() {
        if !free {
            effective.push(Triplet {
                row: i,
                col: i,
                val: 1.0,
            });
        }
    }
    let failed = |what: String| StepFailure::Reference(what);
    let matrix = SparseColMat::<usize, f64>::try_new_from_triplets(asm.n, asm.n, &effective)
        .map_err(|e| failed(format!("assembly: {e:?}")))?;
    let lu = matrix.sp_lu().map_err(|e| failed(format!("sparse LU: {e:?}")))?;
    let mut sol = Mat::<f64>::from_fn(asm.n, 1, |i, _| rhs[i]);
    lu.solve_in_place(sol.as_mut());
    let d: Vec<f64> = (0..asm.n).map(|i| sol[(i, 0)]).collect();
    let (mut x1, mut xd1, mut xdd1) = (vec![0.0; asm.n], vec![0.0; asm.n], vec![0.0; asm.n]);
    nm.correct_all(&x_pred, &v_pred, &d, &mut x1, &mut xd1, &mut xdd1);
    Ok([x1, xd1, xdd1])
}

/// The law relinearised at each wheel's compression δ = V - W - r of this solution.
fn relinearise(sys: &System, contacts: &mut ContactSet, x1: &[f64], unknowns: &[usize]) -> bool {
    if !sys.law.iterates() {
        return true;
    }
    let nt = sys.track.dofs();
    let tolerance = sys.config.solver.contact_tolerance;
    let mut consistent = true;
    for j in 0..contacts.axles.len() {
        let (axle, shape, irregularity) = (
            contacts.axles[j].axle,
            contacts.axles[j].shape,
            contacts.axles[j].irregularity,
        );
        let v = x1[nt + unknowns.len() * axle.vehicle + unknown_of(unknowns, wheelset_dof(axle.wheelset))];
        let w = shape.map_or(0.0, |s| s.interpolate(&x1[..nt]));
        consistent &= contacts.relinearise(j, v - w - irregularity.w, tolerance);
    }
    consistent
}

/// Where vehicle DOF `dof` sits among a vehicle's unknowns.
fn unknown_of(unknowns: &[usize], dof: usize) -> usize {
    unknowns.iter().position(|&d| d == dof).expect("the DOF is an unknown")
}

fn assemble(sys: &System, contacts: &ContactSet, inputs: &Inputs, unknowns: &[usize]) -> Assembly {
    let nt = sys.track.dofs();
    let per_vehicle = unknowns.len();
    let n = nt + per_vehicle * sys.train.vehicles;
    let mut asm = Assembly {
        n,
        mass: vec![],
        damping: vec![],
        stiffness: vec![],
        load: vec![0.0; n],
    };
    let m = &sys.matrices;
    let hb = m.inertia.half_band();
    for i in 0..nt {
        for j in i.saturating_sub(hb)..(i + hb + 1).min(nt) {
            Assembly::add(&mut asm.mass, i, j, m.inertia.get(i, j));
            Assembly::add(&mut asm.damping, i, j, m.damping.get(i, j));
            Assembly::add(&mut asm.stiffness, i, j, m.stiffness.get(i, j));
        }
    }
    let mats = &sys.vehicle;
    for iv in 0..sys.train.vehicles {
        let base = nt + per_vehicle * iv;
        // The actuators act on the sprung DOFs, which are unknowns with every law.
        let force = inputs.vehicle_forces(iv, &sys.vehicle.secondary);
        for (a, &da) in unknowns.iter().enumerate() {
            asm.load[base + a] += force[da];
            for (b, &db) in unknowns.iter().enumerate() {
                Assembly::add(&mut asm.mass, base + a, base + b, mats.mass[(da, db)]);
                Assembly::add(&mut asm.damping, base + a, base + b, mats.damping[(da, db)]);
                Assembly::add(&mut asm.stiffness, base + a, base + b, mats.stiffness[(da, db)]);
            }
        }
    }
    for contact in &contacts.axles {
        let base = nt + per_vehicle * contact.axle.vehicle;
        if let Some(s) = contact.shape {
            s.spread(sys.train.axle_load, &mut asm.load);
        }
        if sys.law.is_constraint() {
            add_rigid_axle(&mut asm, sys, &contacts.motion, contact, (base, unknowns));
        } else {
            let wheel = unknown_of(unknowns, wheelset_dof(contact.axle.wheelset));
            add_spring_axle(&mut asm, contact, base + wheel);
        }
    }
    for (s, f) in sys.moving_loads(contacts.motion.x_front, contacts.origin) {
        s.spread(f, &mut asm.load);
    }
    asm
}

/// P = f + k (V - N q - r): the wheel row gets k V - k N q = -f + k r, the track rows
/// (Q + P) N moved to the left as k N Nᵀ q - k N V and (Q + f - k r) N on the right
/// (Q is spread by the caller). Off the section N = 0.
fn add_spring_axle(asm: &mut Assembly, contact: &AxleContact, wheel: usize) {
    let (k, f, r) = (contact.spring.stiffness, contact.spring.offset, contact.irregularity.w);
    Assembly::add(&mut asm.stiffness, wheel, wheel, k);
    asm.load[wheel] += k * r - f;
    let Some(s) = contact.shape else { return };
    for a in 0..4 {
        for b in 0..4 {
            Assembly::add(&mut asm.stiffness, s.dof(a), s.dof(b), k * s.n[a] * s.n[b]);
        }
        Assembly::add(&mut asm.stiffness, s.dof(a), wheel, -k * s.n[a]);
        Assembly::add(&mut asm.stiffness, wheel, s.dof(a), -k * s.n[a]);
        asm.load[s.dof(a)] += (f - k * r) * s.n[a];
    }
}

/// V = N q + r with V̇ = N q̇ + v N' q + ṙ and V̈ = N q̈ + 2 v N' q̇ + (v² N'' + a N') q + r̈
/// (ṙ, r̈ along the wheel's path) substituted into the wheelset equation, which the track takes
/// (premultiplied by N) as -P; the sprung rows see V, V̇. On rigid ground V = r. The irregularity's
/// known terms go to the right-hand side. The vehicle's sprung unknowns start at `base`.
fn add_rigid_axle(
    asm: &mut Assembly,
    sys: &System,
    motion: &TrainMotion,
    contact: &AxleContact,
    (base, sprung): (usize, &[usize]),
) {
    let (v, acc) = (motion.speed, motion.acceleration);
    let mats = &sys.vehicle;
    let wd = wheelset_dof(contact.axle.wheelset);
    let (mw, cw, kw) = (mats.mass[(wd, wd)], mats.damping[(wd, wd)], mats.stiffness[(wd, wd)]);
    let rough = contact.irregularity;
    for (i, &r) in sprung.iter().enumerate() {
        asm.load[base + i] -= mats.damping[(r, wd)] * rough.w_t + mats.stiffness[(r, wd)] * rough.w;
    }
    let Some(s) = contact.shape else { return };
    let known = mw * rough.w_tt + cw * rough.w_t + kw * rough.w;
    for a in 0..4 {
        let (ra, na) = (s.dof(a), s.n[a]);
        asm.load[ra] -= na * known;
        for b in 0..4 {
            let cb = s.dof(b);
            Assembly::add(&mut asm.mass, ra, cb, na * mw * s.n[b]);
            Assembly::add(&mut asm.damping, ra, cb, na * (2.0 * v * mw * s.dn[b] + cw * s.n[b]));
            Assembly::add(
                &mut asm.stiffness,
                ra,
                cb,
                na * (v * v * mw * s.ddn[b] + acc * mw * s.dn[b] + v * cw * s.dn[b] + kw * s.n[b]),
            );
        }
        for (i, &r) in sprung.iter().enumerate() {
            // track rows: N (C_Vr ṙ + K_Vr r); sprung rows: C_rV V̇ + K_rV V.
            Assembly::add(&mut asm.damping, ra, base + i, na * mats.damping[(wd, r)]);
            Assembly::add(&mut asm.stiffness, ra, base + i, na * mats.stiffness[(wd, r)]);
            Assembly::add(&mut asm.damping, base + i, ra, mats.damping[(r, wd)] * na);
            Assembly::add(
                &mut asm.stiffness,
                base + i,
                ra,
                mats.damping[(r, wd)] * v * s.dn[a] + mats.stiffness[(r, wd)] * na,
            );
        }
    }
}

fn unpack(sys: &System, contacts: &ContactSet, state: &mut State, unknowns: &[usize], new: [&Vec<f64>; 3]) {
    let nt = sys.track.dofs();
    state.q.copy_from_slice(&new[0][..nt]);
    state.qd.copy_from_slice(&new[1][..nt]);
    state.qdd.copy_from_slice(&new[2][..nt]);
    for iv in 0..sys.train.vehicles {
        let src = nt + unknowns.len() * iv;
        for (target, from) in [
            (&mut state.x, new[0]),
            (&mut state.xd, new[1]),
            (&mut state.xdd, new[2]),
        ] {
            for (i, &d) in unknowns.iter().enumerate() {
                target[vehicle_dof(iv, d)] = from[src + i];
            }
        }
        if sys.law.is_constraint() {
            for j in vehicle_axles(iv) {
                let contact = &contacts.axles[j];
                let track = contact
                    .shape
                    .map_or(RailMotion::default(), |s| rail_under(&s, state, &contacts.motion));
                let rail = track.plus(contact.irregularity);
                let k = Axle::new(j).dof();
                (state.x[k], state.xd[k], state.xdd[k]) = (rail.w, rail.w_t, rail.w_tt);
            }
            let slice = |v: &Vec<f64>| VehicleVector::from_column_slice(&v[vehicle_dofs(iv)]);
            let p = constraint_force(&sys.vehicle, &slice(&state.x), &slice(&state.xd), &slice(&state.xdd));
            state.p[vehicle_axles(iv)].copy_from_slice(p.as_slice());
        } else {
            for j in vehicle_axles(iv) {
                let contact = &contacts.axles[j];
                let w = contact.shape.map_or(0.0, |s| s.interpolate(&state.q)) + contact.irregularity.w;
                state.p[j] = contact.spring.offset + contact.spring.stiffness * (state.x[Axle::new(j).dof()] - w);
            }
        }
    }
}

fn rail_under(s: &Shape, state: &State, motion: &TrainMotion) -> RailMotion {
    RailMotion::of(
        AtWheel::sample(s, &state.q),
        AtWheel::sample(s, &state.qd),
        AtWheel::sample(s, &state.qdd),
        motion,
    )
}
