//! The start of a run (model.md 2d): the train at x0 with its initial speed, the host's inputs
//! held, and the static equilibrium under the axle loads and those inputs, with the accelerations
//! the equations of motion give at t = 0.

use super::contact::rigid::constraint_force;
use super::contact::ContactSet;
use super::inputs::Inputs;
use super::numerics::banded::{BandLdlt, SymBand};
use super::rail::{AtWheel, RailMotion};
use super::state::{Clock, State};
use super::system::System;
use super::track::Shape;
use super::train::{vehicle_axles, vehicle_dofs, Axle, TrainMotion};
use super::vehicle::{wheelset_dof, VehicleVector, DOFS, SPRUNG, WHEELSETS};

impl State {
    /// The start of model.md 2d: the train front at x0 with the initial speed, the host's inputs
    /// `inputs` (one pair of actuator forces per vehicle) held, and the vertical state the static
    /// equilibrium under the axle loads and those inputs on the track as it lies and the rail as it
    /// is ([`static_equilibrium`]). The initial accelerations follow from the equations at t = 0
    /// ([`initial_accelerations`]). With nothing on the compliant track, a level rail under every
    /// wheel and no actuator force (the paper's runs) the equilibrium is the zero state, which is
    /// then set as such: those runs keep their numbers bit for bit.
    pub fn at_start(sys: &System, contacts: &mut ContactSet, inputs: &Inputs) -> Self {
        let n = sys.track.dofs();
        let nx = DOFS * sys.train.vehicles;
        let motion = TrainMotion::start(sys.config.x0, sys.config.speed);
        let axles = sys.train.axles();
        let window_start = sys.window.as_ref().map_or(0, |w| w.centred(motion.x_front));
        let origin = sys.origin(window_start);
        contacts.update(
            (&sys.track, origin),
            &sys.train,
            &sys.irregularity,
            &motion,
            &vec![true; axles],
        );
        let mut state = State {
            clock: Clock::default(),
            motion,
            q: vec![0.0; n],
            qd: vec![0.0; n],
            qdd: vec![0.0; n],
            x: vec![0.0; nx],
            xd: vec![0.0; nx],
            xdd: vec![0.0; nx],
            p: vec![0.0; axles],
            in_contact: contacts.axles.iter().map(|a| a.in_contact).collect(),
            inputs: inputs.clone(),
            window_start,
            // A validated configuration resolves its irregularity at the initial speed.
            refinement: sys.refinement.needed(motion.speed).unwrap_or(sys.refinement.max),
        };
        if loaded(sys, contacts, inputs) {
            static_equilibrium(sys, contacts, &mut state);
            initial_accelerations(sys, contacts, &mut state);
        }
        state
    }
}

/// Whether anything moves the start away from the zero state: an axle or a moving force on the
/// compliant track, an irregularity under a wheel, or an actuator force.
fn loaded(sys: &System, contacts: &ContactSet, inputs: &Inputs) -> bool {
    !contacts.on_track.is_empty()
        || contacts.axles.iter().any(|a| a.irregularity != RailMotion::default())
        || inputs.actuator.iter().flatten().any(|&f| f != 0.0)
        || sys
            .moving_loads(contacts.motion.x_front, contacts.origin)
            .next()
            .is_some()
}

/// The static equilibrium of model.md 2d, for every law.
///
/// Each vehicle is statically determinate (a body on two bogies, each bogie on two wheelsets): a
/// displacement of its wheelsets moves it rigidly and stresses no spring, so its wheel loads do
/// not depend on the track. Every wheel carries Q plus what the actuators redistribute, which
/// follows from the vehicle's static equations with the wheelsets held: the sprung part deflects
/// by r_F = K_rr⁻¹ F_r and the wheelset rows K_Vr r + K_VV V = -P give P_F = -K_Vr r_F (V = 0 adds
/// nothing, by determinacy). So the track is solved alone under the known loads Q + P_F,
/// K_tt q = Σ N_j (Q + P_F,j) (plus any moving forces); then each wheelset sits on the rail,
/// V = W + r + δ with δ the compression at which the law carries P_F (δ = 0 without actuators:
/// the Hertz laws' P = 0, the nonlinear law at its delta0), and the sprung part at
/// K_rr r = F_r - K_rV V, the suspensions' static elongations. Velocities are zero but for what
/// the rigid constraint implies for a moving train, V̇ = N q̇ + v N' q + v r'.
fn static_equilibrium(sys: &System, contacts: &ContactSet, state: &mut State) {
    let (mats, q_axle) = (&sys.vehicle, sys.train.axle_load);
    let k_rr = mats.stiffness.fixed_view::<SPRUNG, SPRUNG>(0, 0).into_owned();
    // A validated vehicle has positive springs, so its sprung part held at the wheels is stable.
    let Some(k_rr_inv) = k_rr.try_inverse() else { return };
    let k_rv = mats.stiffness.fixed_view::<SPRUNG, WHEELSETS>(0, SPRUNG).into_owned();
    let k_vr = mats.stiffness.fixed_view::<WHEELSETS, SPRUNG>(SPRUNG, 0).into_owned();
    let forces: Vec<VehicleVector> = (0..sys.train.vehicles)
        .map(|iv| state.inputs.vehicle_forces(iv, &sys.vehicle.secondary))
        .collect();
    for (iv, f) in forces.iter().enumerate() {
        let p_f = -(k_vr * (k_rr_inv * f.fixed_rows::<SPRUNG>(0)));
        state.p[vehicle_axles(iv)].copy_from_slice(p_f.as_slice());
    }
    let mut load = vec![0.0; sys.track.dofs()];
    for (axle, s) in contacts.on_track() {
        s.spread(q_axle + state.p[axle.index], &mut load);
    }
    for (s, f) in sys.moving_loads(contacts.motion.x_front, contacts.origin) {
        s.spread(f, &mut load);
    }
    if load.iter().any(|&f| f != 0.0) {
        let mut stiffness = sys.matrices.stiffness.clone();
        for (i, free) in sys.track.free.iter().enumerate() {
            if !free {
                stiffness.make_identity_row(i);
            }
        }
        // K_tt = EI Kb + k M is positive definite for validated data (k > 0).
        if let Ok(factor) = BandLdlt::factor(&stiffness) {
            factor.solve_in_place(&mut load);
            state.q = load;
        }
    }
    let speed = state.motion.speed;
    for contact in &contacts.axles {
        let j = contact.axle.index;
        let rail = contact
            .shape
            .map_or(AtWheel::default(), |s| AtWheel::sample(&s, &state.q));
        let law = sys.law.in_series(contact.shape.as_ref());
        let delta = law.compression_carrying(state.p[j], q_axle);
        let k = contact.axle.dof();
        state.x[k] = rail.value + contact.irregularity.w + delta;
        if sys.law.is_constraint() {
            state.xd[k] = speed * rail.slope + contact.irregularity.w_t;
        }
        state.in_contact[j] = law.touches(delta, q_axle);
    }
    for (iv, f) in forces.iter().enumerate() {
        let range = vehicle_dofs(iv);
        let wheels = VehicleVector::from_column_slice(&state.x[range.clone()])
            .fixed_rows::<WHEELSETS>(SPRUNG)
            .into_owned();
        let sprung = k_rr_inv * (f.fixed_rows::<SPRUNG>(0) - k_rv * wheels);
        state.x[range.start..range.start + SPRUNG].copy_from_slice(sprung.as_slice());
    }
}

/// Accelerations at t = 0 from the equations of motion at the start state (model.md 5): zero up
/// to round-off in a static equilibrium, except where the rigid constraint moves the wheels
/// (v² N'' q and v² r'' for a moving train). The Hertz laws' forces are those of the state; a law
/// that holds the wheelsets to the rail puts their mass on the track, their acceleration is the
/// rail's, V̈ = N q̈ + 2 v N' q̇ + v² N'' q + r̈, and the contact force follows from the wheelset
/// equation.
fn initial_accelerations(sys: &System, contacts: &ContactSet, state: &mut State) {
    let mats = &sys.vehicle;
    let Some(mass_inv) = mats.mass.try_inverse() else {
        return;
    };
    let residual: Vec<VehicleVector> = (0..sys.train.vehicles)
        .map(|iv| {
            let range = vehicle_dofs(iv);
            let (x, xd) = (
                VehicleVector::from_column_slice(&state.x[range.clone()]),
                VehicleVector::from_column_slice(&state.xd[range]),
            );
            state.inputs.vehicle_forces(iv, &sys.vehicle.secondary) - mats.damping * xd - mats.stiffness * x
        })
        .collect();
    let rigid = sys.law.is_constraint();
    if !rigid {
        for contact in &contacts.axles {
            let rail = contact.shape.map_or(0.0, |s| s.interpolate(&state.q)) + contact.irregularity.w;
            let delta = state.x[contact.axle.dof()] - rail;
            state.p[contact.axle.index] = sys
                .law
                .in_series(contact.shape.as_ref())
                .force(delta, sys.train.axle_load);
        }
    }
    let mut mass = sys.matrices.inertia.clone();
    let mut load = vec![0.0; sys.track.dofs()];
    let carried = sys.law.mass_on_rail(sys.config.vehicle.mw);
    for (axle, s) in contacts.on_track() {
        let wheel_load = if rigid {
            // The wheelset equation with V̈ = N q̈ + (the rest): N q̈'s part is the point mass.
            let convected = RailMotion::of(
                AtWheel::sample(&s, &state.q),
                AtWheel::sample(&s, &state.qd),
                AtWheel::default(),
                &state.motion,
            );
            let rough = contacts.axles[axle.index].irregularity.w_tt;
            residual[axle.vehicle][wheelset_dof(axle.wheelset)] - carried * (convected.w_tt + rough)
        } else {
            state.p[axle.index]
        };
        s.spread(sys.train.axle_load + wheel_load, &mut load);
        add_point_mass(&mut mass, &s, carried);
    }
    for (s, f) in sys.moving_loads(state.motion.x_front, contacts.origin) {
        s.spread(f, &mut load);
    }
    SymBand::mul_add_pair(
        -1.0,
        &sys.matrices.damping,
        &state.qd,
        &sys.matrices.stiffness,
        &state.q,
        &mut load,
    );
    for (i, free) in sys.track.free.iter().enumerate() {
        if !free {
            mass.make_identity_row(i);
            load[i] = 0.0;
        }
    }
    let Ok(factor) = BandLdlt::factor(&mass) else { return };
    factor.solve_in_place(&mut load);
    state.qdd = load;
    for (iv, res) in residual.iter().enumerate() {
        let range = vehicle_dofs(iv);
        let mut forced = *res;
        for w in 0..WHEELSETS {
            // Rigid: the wheelset rows are the constraint's, solved below; springs: -P on them.
            forced[wheelset_dof(w)] = if rigid {
                0.0
            } else {
                forced[wheelset_dof(w)] - state.p[Axle::of(iv, w).index]
            };
        }
        let mut xdd = mass_inv * forced;
        if rigid {
            for w in 0..WHEELSETS {
                let contact = &contacts.axles[Axle::of(iv, w).index];
                let track = contact.shape.map_or(0.0, |s| {
                    let at = |u: &[f64]| AtWheel::sample(&s, u);
                    RailMotion::of(at(&state.q), at(&state.qd), at(&state.qdd), &state.motion).w_tt
                });
                xdd[wheelset_dof(w)] = track + contact.irregularity.w_tt;
            }
            let x = VehicleVector::from_column_slice(&state.x[range.clone()]);
            let xd = VehicleVector::from_column_slice(&state.xd[range.clone()]);
            let p = constraint_force(mats, &x, &xd, &xdd);
            state.p[vehicle_axles(iv)].copy_from_slice(p.as_slice());
        }
        state.xdd[range].copy_from_slice(xdd.as_slice());
    }
}

/// mass += m N Nᵀ for a point mass riding at the point of shape N.
fn add_point_mass(mass: &mut SymBand, s: &Shape, m: f64) {
    if m == 0.0 {
        return;
    }
    for a in 0..4 {
        for b in a..4 {
            mass.add(s.dof(a), s.dof(b), m * s.n[a] * s.n[b]);
        }
    }
}
