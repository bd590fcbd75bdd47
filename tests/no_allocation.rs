//! A step of the fast solver touches no heap: every buffer is sized when the simulation is built.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use traintrack::model::{Config, ContactModel, Simulation};

/// Counts allocations made by the current thread (tests run in parallel threads).
struct CountingAllocator;

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

unsafe impl GlobalAlloc for CountingAllocator {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let _ = ALLOCATIONS.try_with(|a| a.set(a.get() + 1));
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

fn allocations_during(f: impl FnOnce()) -> usize {
    let before = ALLOCATIONS.with(|a| a.get());
    f();
    ALLOCATIONS.with(|a| a.get()) - before
}

fn assert_steps_do_not_allocate(contact: ContactModel) {
    let mut sim = Simulation::new(&Config {
        contact,
        ..Config::default()
    })
    .unwrap();
    // The first steps build the stepper for dt; then the train enters and fills the track.
    sim.step(1e-4).unwrap();
    let n = allocations_during(|| {
        for _ in 0..30_000 {
            sim.step(1e-4).unwrap();
        }
    });
    assert_eq!(
        n, 0,
        "{contact:?}: {n} heap allocations in 30000 steps (train entering and on the track)"
    );
    assert!(
        sim.vehicle(0).wheelsets[0].position > 50.0,
        "the train must have entered the track"
    );
}

#[test]
fn two_way_hertz_steps_do_not_allocate() {
    assert_steps_do_not_allocate(ContactModel::TwoWayHertz);
}

#[test]
fn rigid_steps_do_not_allocate() {
    assert_steps_do_not_allocate(ContactModel::Rigid);
}

/// The endless track's window shifts by whole periods between steps (an element of the
/// continuous track, a sleeper bay of the discrete ones): no heap either.
#[test]
fn window_steps_and_shifts_do_not_allocate() {
    use traintrack::model::track::{Support, TrackExtent};
    for support in [Support::Continuous, Support::TwoLayer, Support::ThreeLayer] {
        let mut c = Config {
            speed: 90.0,
            ..Config::default()
        };
        c.track.extent = TrackExtent::Endless;
        c.track.support = support;
        let mut sim = Simulation::new(&c).unwrap();
        sim.step(1e-4).unwrap();
        let x0 = sim.window_x0();
        let n = allocations_during(|| {
            for _ in 0..4_000 {
                sim.step(1e-4).unwrap();
            }
        });
        assert!(sim.window_x0() > x0 + 30.0, "{support:?}: the window must have shifted");
        assert_eq!(
            n, 0,
            "{support:?}: {n} heap allocations in 4000 window steps with shifts"
        );
    }
}

/// Over a route whose pad stiffness changes at every sleeper, each shift reassembles the window
/// and rebuilds its stepper (a set-up: it may allocate), whose band of A⁻¹ is then computed on
/// demand: the steps between two shifts, which compute the band's rows under the axles as they
/// reach them, touch no heap.
#[test]
fn steps_between_shifts_over_a_changing_route_do_not_allocate() {
    use traintrack::model::track::{Support, TrackExtent};
    let mut c = Config {
        speed: 5.0,
        ..Config::default()
    };
    c.track.extent = TrackExtent::Endless;
    c.track.support = Support::TwoLayer;
    let (spacing, k) = (c.track.sleepers.spacing, c.track.sleepers.pad_k);
    let mut text = String::from("x,pad.k\n");
    for i in -400..400 {
        text += &format!(
            "{},{:e}\n",
            i as f64 * spacing,
            k * (1.0 + 0.2 * (0.7 * i as f64).sin())
        );
    }
    let path = std::env::temp_dir().join(format!("traintrack-no-allocation-{}.csv", std::process::id()));
    std::fs::write(&path, text).unwrap();
    c.track.route = path.to_string_lossy().into_owned();
    let mut sim = Simulation::new(&c).unwrap();
    let x0 = sim.window_x0();
    while sim.window_x0() == x0 {
        sim.step(1e-4).unwrap();
    }
    // A shift every 0.625 m, 1250 steps at 5 m/s: the next 1000 steps shift nothing.
    let after_shift = sim.window_x0();
    let n = allocations_during(|| {
        for _ in 0..1_000 {
            sim.step(1e-4).unwrap();
        }
    });
    assert_eq!(sim.window_x0(), after_shift, "no shift in the steps counted");
    assert_eq!(n, 0, "{n} heap allocations in 1000 steps between shifts");
    std::fs::remove_file(path).unwrap();
}

/// Masters compute h = (k+1) H - k H, whose last bits change from step to step: one stepper for
/// the shortened last step serves them all (no factorization, no inverse band, no allocation).
#[test]
fn fmpy_style_communication_steps_reuse_one_stepper() {
    for big_h in [1.5e-4, 2.5e-4] {
        let mut sim = Simulation::new(&Config::default()).unwrap();
        sim.step(big_h).unwrap();
        let n = allocations_during(|| {
            for k in 1..5000 {
                sim.step((k + 1) as f64 * big_h - k as f64 * big_h).unwrap();
            }
        });
        assert_eq!(n, 0, "H = {big_h}: {n} heap allocations in 5000 communication steps");
    }
}

/// The one-way and nonlinear laws iterate inside the step (relinking vehicles, refactoring the axle
/// system) over a dip that lifts a wheel off: still no heap.
#[test]
fn one_way_and_nonlinear_steps_over_a_dip_do_not_allocate() {
    for contact in [ContactModel::OneWayHertz, ContactModel::NonlinearHertz] {
        let mut c = Config {
            contact,
            speed: 90.0,
            vehicles: 2,
            ..Config::default()
        };
        c.rail.dip_depth = 2e-3;
        c.rail.dip_length = 0.5;
        c.rail.dip_x = 40.0;
        let mut sim = Simulation::new(&c).unwrap();
        sim.step(1e-4).unwrap();
        let mut lifted = 0;
        let n = allocations_during(|| {
            for _ in 0..8_000 {
                sim.step(1e-4).unwrap();
                lifted += sim.wheels_off();
            }
        });
        assert!(lifted > 0, "{contact:?}: a wheel must lift off the dip");
        assert_eq!(n, 0, "{contact:?}: {n} heap allocations in 8000 steps with lift-off");
    }
}

/// The discrete supports (pads, sleepers, ballast: a wider band, DOFs between the rail's) step
/// without the heap too, with every law, over a dip and with a wheel flat, while the train enters.
#[test]
fn discrete_support_steps_do_not_allocate() {
    use traintrack::model::Support;
    for support in [Support::TwoLayer, Support::ThreeLayer] {
        for contact in ContactModel::ALL {
            let mut c = Config {
                contact,
                speed: 60.0,
                vehicles: 2,
                ..Config::default()
            };
            c.track.support = support;
            c.rail.dip_depth = 2e-3;
            c.rail.dip_length = 0.5;
            c.rail.dip_x = 20.0;
            c.rail.flat_length = 0.1; // v dt <= l / 10 (the shortest irregularity)
            c.rail.flat_axle = 1;
            let mut sim = Simulation::new(&c).unwrap();
            sim.step(1e-4).unwrap();
            let n = allocations_during(|| {
                for _ in 0..6_000 {
                    sim.step(1e-4).unwrap();
                }
            });
            let probe = sim.probe_sleeper(0);
            assert!(sim.vehicle(0).wheelsets[0].position > 30.0, "the train entered");
            assert!(probe.railseat_force != 0.0 || sim.x_front() < 25.0);
            assert_eq!(n, 0, "{support:?} {contact:?}: {n} heap allocations in 6000 steps");
        }
    }
}
