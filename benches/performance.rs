//! `make bench`: the performance table of the fast solver (a plain release binary, not a test).
//! Every figure is a ratio or a rate measured in this run on this machine.

use std::alloc::{GlobalAlloc, Layout, System as SystemAlloc};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;
use traintrack::model::irregularity::{Irregularity, RailConfig, Spectrum};
use traintrack::model::numerics::banded::SymBand;
use traintrack::model::numerics::newmark::Newmark;
use traintrack::model::track::{Rail, TrackExtent};
use traintrack::model::Probes;
use traintrack::model::{Config, ContactModel, Simulation, SolverKind, SolverSettings, Support, TrackConfig};
use traintrack::traintrack::variables::TrackSupportCode;

/// Counts live and peak heap bytes, for the memory line of the table.
struct PeakCounter;
static LIVE: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for PeakCounter {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let live = LIVE.fetch_add(layout.size(), Ordering::Relaxed) + layout.size();
        PEAK.fetch_max(live, Ordering::Relaxed);
        unsafe { SystemAlloc.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
        unsafe { SystemAlloc.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static ALLOCATOR: PeakCounter = PeakCounter;

fn paper(contact: ContactModel, solver: SolverKind) -> Config {
    Config {
        contact,
        solver: SolverSettings {
            method: solver,
            ..Default::default()
        },
        ..Config::default()
    }
}

/// Seconds per step of `steps` steps of dt, after the train has run `warmup` seconds
/// (so that the track is full of axles).
fn time_per_step(cfg: &Config, warmup: f64, steps: usize) -> f64 {
    let warm = Config {
        solver: SolverSettings {
            method: SolverKind::Fast,
            ..cfg.solver.clone()
        },
        ..cfg.clone()
    };
    let mut sim = Simulation::new(&warm).expect("valid configuration");
    sim.step(warmup).expect("warm-up");
    let state = sim.state().clone();
    let mut sim = Simulation::new(cfg).expect("valid configuration");
    sim.restore(&state).expect("same configuration");
    sim.step(cfg.solver.dt).expect("first step builds the solver");
    let start = Instant::now();
    for _ in 0..steps {
        sim.step(cfg.solver.dt).expect("step");
    }
    start.elapsed().as_secs_f64() / steps as f64
}

/// The floor: what any Newmark step of the track must do: predictors, one banded
/// matrix-vector product and the corrector, over the same number of track DOFs.
fn floor_per_step(elements: usize, steps: usize) -> f64 {
    let cfg = Config::default();
    let sys = Simulation::new(&Config {
        track: TrackConfig {
            elements,
            ..cfg.track.clone()
        },
        ..cfg
    })
    .unwrap();
    let n = sys.system().track.dofs();
    let a: SymBand = sys.system().track.mass.clone();
    let nm = Newmark::new(1e-4);
    let (mut q, mut qd, mut qdd) = (vec![1e-3; n], vec![1e-2; n], vec![1.0; n]);
    let (mut qp, mut vp, mut d) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let start = Instant::now();
    for _ in 0..steps {
        nm.predict_all(&q, &qd, &qdd, &mut qp, &mut vp);
        d.fill(0.0);
        a.mul_add(1e-12, &qp, &mut d);
        nm.correct_all(&qp, &vp, &d, &mut q, &mut qd, &mut qdd);
    }
    std::hint::black_box((&q, &qd, &qdd));
    start.elapsed().as_secs_f64() / steps as f64
}

/// Seconds of wall time per simulated second when stepped the way fmpy steps: step k goes from
/// k H to (k+1) H, so its size is the difference of the two (the last bits vary).
fn wall_per_simulated_second(big_h: f64, simulated: f64) -> f64 {
    let mut sim = Simulation::new(&Config::default()).expect("valid configuration");
    sim.step(3.0).expect("warm-up: the train on the track");
    let steps = (simulated / big_h).round() as usize;
    let start = Instant::now();
    for k in 0..steps {
        sim.step((k + 1) as f64 * big_h - k as f64 * big_h).expect("step");
    }
    start.elapsed().as_secs_f64() / simulated
}

/// Wall time per simulated second of the paper scenario stepped in communication steps of 1.5 ms
/// (whole internal steps) or `varying` uniformly in 1-2 ms (a deterministic generator: a shortened
/// last step of a new length every call), after a warm-up with the train on the track.
fn wall_per_simulated_second_of_steps(varying: bool, simulated: f64) -> f64 {
    let mut sim = Simulation::new(&Config::default()).expect("valid configuration");
    sim.step(3.0).expect("warm-up: the train on the track");
    let mut seed = 12345u64;
    let (mut t, start) = (0.0, Instant::now());
    while t < simulated {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        let u = (seed >> 11) as f64 / (1u64 << 53) as f64;
        let h = if varying { 1e-3 + 1e-3 * u } else { 1.5e-3 };
        sim.step(h).expect("step");
        t += h;
    }
    start.elapsed().as_secs_f64() / t
}

/// Varying against constant communication steps (issue 27): the best of three runs of each,
/// interleaved, so that a busy machine does not decide the ratio.
fn varying_steps() {
    let (mut constant, mut varying) = (f64::INFINITY, f64::INFINITY);
    for _ in 0..3 {
        constant = constant.min(wall_per_simulated_second_of_steps(false, 1.0));
        varying = varying.min(wall_per_simulated_second_of_steps(true, 1.0));
    }
    println!(
        "| varying against constant communication steps (uniform in 1-2 ms against 1.5 ms, paper scenario; goal <= 1.3x) | {:.2}x ({:.3} s vs {:.3} s per simulated second) |",
        varying / constant,
        varying,
        constant
    );
}

/// The corners that must not be slower than the common case, each against the paper scenario's
/// step (`paper`, seconds per step of dt) in this run.
fn no_cliff(paper: f64) {
    // (a) The tail after the train has left (60 m/s: gone at 5 s): free vibration decaying to zero.
    let cfg = Config {
        speed: 60.0,
        ..Config::default()
    };
    let tail = time_per_step(&cfg, 6.0, 20_000);
    println!("| no cliff: a step of the tail after the train has left (60 m/s, t > 6 s) vs a paper-scenario step | {:.2}x ({:.2} us vs {:.2} us) |", tail / paper, tail * 1e6, paper * 1e6);
    // (b) Communication steps that are not multiples of dt: 4/3 and 6/5 as many internal steps.
    let base = wall_per_simulated_second(1e-4, 1.0);
    for big_h in [1.5e-4, 2.5e-4] {
        let t = wall_per_simulated_second(big_h, 1.0);
        println!("| no cliff: wall time per simulated second, fmpy-style steps of {big_h:e} s vs 1e-4 s | {:.2}x ({:.3} s vs {:.3} s) |", t / base, t, base);
    }
    // (c) The first step after a state restore.
    let mut sim = Simulation::new(&Config::default()).expect("valid configuration");
    sim.step(3.0).expect("warm-up");
    let saved = sim.state().clone();
    let repeats = 5_000;
    let start = Instant::now();
    for _ in 0..repeats {
        sim.restore(&saved).expect("same configuration");
        sim.step(1e-4).expect("step");
    }
    let after_restore = start.elapsed().as_secs_f64() / repeats as f64;
    println!(
        "| no cliff: restore a state, then the first step, vs a paper-scenario step | {:.2}x ({:.2} us vs {:.2} us) |",
        after_restore / paper,
        after_restore * 1e6,
        paper * 1e6
    );
}

/// A step of the discrete tracks (model.md 2b: 100 m, 160 sleepers, 2 elements per bay = 320
/// elements) against the continuous 200-element step, with the goal: DOF ratio x half-band ratio.
fn discrete_supports(continuous: f64) {
    let base = Simulation::new(&Config::default()).unwrap();
    let (n0, hb0) = (base.system().track.dofs(), base.system().matrices.stiffness.half_band());
    for support in [Support::TwoLayer, Support::ThreeLayer] {
        let mut cfg = Config::default();
        cfg.track.support = support;
        let sim = Simulation::new(&cfg).unwrap();
        let (n, hb) = (sim.system().track.dofs(), sim.system().matrices.stiffness.half_band());
        let goal = (n as f64 / n0 as f64) * (hb as f64 / hb0 as f64);
        let t = time_per_step(&cfg, 3.0, 20_000);
        println!(
            "| track.support = {} ({} DOFs, half-band {hb}) vs the continuous 200-element step ({n0} DOFs, half-band {hb0}) | {:.2}x ({:.2} us vs {:.2} us; goal <= DOF ratio x band ratio = {goal:.2}x) |",
            TrackSupportCode::from(support).code(),
            n,
            t / continuous,
            t * 1e6,
            continuous * 1e6
        );
    }
}

/// A simulation of `cfg` with the train `warmup` seconds in, its first step taken (the solver built).
fn warmed(cfg: &Config, warmup: f64) -> Simulation {
    let mut sim = Simulation::new(cfg).expect("valid configuration");
    sim.step(warmup).expect("warm-up");
    sim.step(cfg.solver.dt).expect("first step builds the solver");
    sim
}

/// Seconds per step of two simulations, timed in alternating blocks so that a busy machine does
/// not decide their ratio.
fn interleaved_per_step(a: &mut Simulation, b: &mut Simulation, blocks: usize, steps: usize) -> (f64, f64) {
    let time = |sim: &mut Simulation| {
        let dt = sim.config().solver.dt;
        let start = Instant::now();
        for _ in 0..steps {
            sim.step(dt).expect("step");
        }
        start.elapsed().as_secs_f64()
    };
    let (mut ta, mut tb) = (0.0, 0.0);
    for _ in 0..blocks {
        ta += time(a);
        tb += time(b);
    }
    let n = (blocks * steps) as f64;
    (ta / n, tb / n)
}

/// A step with the Timoshenko rail (track.rail = 2, model.md 2f: each mesh element split into 4,
/// so about 4x the rail's DOFs) against the Euler-Bernoulli step of the same case, the default train
/// and mesh on each support, with the goal: DOF ratio x half-band ratio.
fn timoshenko_rail() {
    for support in Support::ALL {
        let mut eb = Config::default();
        eb.track.support = support;
        let timoshenko = Config {
            track: TrackConfig {
                rail: Rail::Timoshenko,
                ..eb.track.clone()
            },
            ..eb.clone()
        };
        let (mut e, mut t) = (warmed(&eb, 1.0), warmed(&timoshenko, 1.0));
        let size = |s: &Simulation| (s.system().track.dofs(), s.system().matrices.stiffness.half_band());
        let ((n0, hb0), (n, hb)) = (size(&e), size(&t));
        let goal = (n as f64 / n0 as f64) * (hb as f64 / hb0 as f64);
        let (te, tt) = interleaved_per_step(&mut e, &mut t, 10, 500);
        println!(
            "| track.rail = 2 vs 1 step, track.support = {}, the default train (Timoshenko {n} DOFs, half-band {hb}; Euler-Bernoulli {n0}, {hb0}) | {:.2}x ({:.2} us vs {:.2} us; goal <= DOF ratio x band ratio = {goal:.2}x) |",
            TrackSupportCode::from(support).code(),
            tt / te,
            tt * 1e6,
            te * 1e6
        );
    }
}

/// The endless track (extent 2): a train on its window.
fn endless(vehicles: usize, speed: f64) -> Config {
    let mut c = Config {
        vehicles,
        speed,
        ..Config::default()
    };
    c.track.extent = TrackExtent::Endless;
    c
}

/// Wall seconds per simulated second over `distance` metres of travel (shifts included).
fn wall_per_simulated_second_over(cfg: &Config, distance: f64) -> f64 {
    let mut sim = Simulation::new(cfg).expect("valid configuration");
    let simulated = distance / cfg.speed;
    let start = Instant::now();
    for _ in 0..(simulated / 1e-2).round() as usize {
        sim.step(1e-2).expect("step");
    }
    start.elapsed().as_secs_f64() / simulated
}

/// The minima of three runs of `a` and of `b`, taken in turn, so that a burst of load on the
/// machine moves both sides rather than one.
fn alternated_minima(a: impl Fn() -> f64, b: impl Fn() -> f64) -> (f64, f64) {
    (0..3).fold((f64::INFINITY, f64::INFINITY), |(ma, mb), _| (ma.min(a()), mb.min(b())))
}

/// Peak and held heap bytes of one instance of `cfg` from its set-up through `seconds` of calls
/// of `call` (a call that is not a whole number of steps ends on a shortened step, whose stepper
/// is cached beside dt's).
fn heap_of(cfg: &Config, seconds: f64, call: f64) -> (usize, usize) {
    let before = LIVE.load(Ordering::Relaxed);
    PEAK.store(before, Ordering::Relaxed);
    let mut sim = Simulation::new(cfg).unwrap();
    for _ in 0..(seconds / call).round() as usize {
        sim.step(call).unwrap();
    }
    let held = LIVE.load(Ordering::Relaxed) - before;
    drop(sim);
    (PEAK.load(Ordering::Relaxed) - before, held)
}

/// The memory rows: the paper's instance, and the 8-car window on the continuous support and on
/// three layers, stepped by dt and by calls of 1.5 dt (two steppers cached).
fn memory_rows() {
    println!(
        "| peak heap of one instance, paper scenario | {:.1} KiB |",
        heap_of(&Config::default(), 0.5, 1e-4).0 as f64 / 1024.0
    );
    for support in [Support::Continuous, Support::ThreeLayer] {
        let mut train = endless(8, 60.0);
        train.track.support = support;
        let kib = |(peak, held): (usize, usize)| {
            format!(
                "{:.0} KiB peak, {:.0} KiB held",
                peak as f64 / 1024.0,
                held as f64 / 1024.0
            )
        };
        println!(
            "| heap of one instance, the default 8-car train in its window, {}: calls of dt; of 1.5 dt | {}; {} |",
            support.describe(),
            kib(heap_of(&train, 0.05, 1e-4)),
            kib(heap_of(&train, 0.05, 1.5e-4))
        );
    }
}

/// The window's rows: the cost does not grow along the route, a window step costs what a fixed
/// section's step of the same size does, and the default train's speed against real time.
fn window_rows() {
    let one = endless(1, 100.0);
    let (near, far) = alternated_minima(
        || wall_per_simulated_second_over(&one, 1e3),
        || wall_per_simulated_second_over(&one, 1e4),
    );
    println!(
        "| endless track: wall time per simulated second, 10 km vs 1 km of travel (1 vehicle, 100 m/s) | {:.3}x ({:.3} s vs {:.3} s) |",
        far / near,
        far,
        near
    );
    let train = endless(8, 60.0);
    let elements = Simulation::new(&train).unwrap().system().track.elements;
    let window = time_per_step(&train, 1.0, 10_000);
    let length = elements as f64 * 0.5;
    let section = Config {
        speed: 60.0,
        x0: 0.5 * length + 98.75 - 30.0,
        track: TrackConfig {
            length,
            elements,
            ..TrackConfig::default()
        },
        probes: Probes::at(&[0.25 * length, 0.5 * length, 0.75 * length]),
        ..Config::default()
    };
    let fixed = time_per_step(&section, 0.25, 10_000);
    println!(
        "| endless track: a window step vs a fixed-section step, both {elements} elements, 8 vehicles on them | {:.2}x ({:.2} us vs {:.2} us) |",
        window / fixed,
        window * 1e6,
        fixed * 1e6
    );
    println!(
        "| endless track: simulated time / wall time, the default 8-car train in its {} m window, dt = 1e-4 | {:.1}x |",
        length,
        1e-4 / window
    );
    let mut layered = train.clone();
    layered.track.support = Support::ThreeLayer;
    let bays = Simulation::new(&layered).unwrap().system().track.sleepers();
    println!(
        "| endless track: simulated time / wall time, the default 8-car train on three layers in its window of {bays} bays, dt = 1e-4 | {:.1}x |",
        1e-4 / time_per_step(&layered, 1.0, 5_000)
    );
}

/// A route file in the temporary directory (removed by the caller).
fn route_file(name: &str, text: &str) -> std::path::PathBuf {
    let path = std::env::temp_dir().join(format!("traintrack-bench-{}-{name}.csv", std::process::id()));
    std::fs::write(&path, text).expect("a writable temporary directory");
    path
}

/// The 8-car train at 60 m/s in its window on two layers (the supports voids are defined on),
/// over the route `route` ("" for none).
fn layered_window(route: &str) -> Config {
    let mut c = endless(8, 60.0);
    c.track.support = Support::TwoLayer;
    c.track.route = route.to_string();
    c
}

/// The route's rows (model.md 2e, issue 24), each against the uniform 8-car window on two layers
/// in the same run: a route file equal to the parameters; 10 voided sleepers in the window at
/// every instant (a 0.5 mm gap every tenth of the window, which the wheels close); a 10 km route
/// whose pad stiffness changes at every sleeper (every shift brings new data: the window is
/// refactored once per shift), per simulated second over 30 m of travel (the minima of three
/// alternated runs each), and its memory per row.
fn route_rows() {
    let uniform = layered_window("");
    let spacing = uniform.track.sleepers.spacing;
    let window = Simulation::new(&uniform).unwrap().system().track.sleepers() as f64 * spacing;
    let equal = route_file("equal", &format!("x,pad.k\n0,{}\n", uniform.track.sleepers.pad_k));
    let (mut a, mut b) = (
        warmed(&uniform, 1.0),
        warmed(&layered_window(&equal.to_string_lossy()), 1.0),
    );
    let (tu, te) = interleaved_per_step(&mut a, &mut b, 10, 500);
    println!(
        "| route: a route file equal to the parameters vs the uniform 8-car window on two layers | {:.2}x ({:.2} us vs {:.2} us) |",
        te / tu,
        te * 1e6,
        tu * 1e6
    );
    // Sleeper i sits at (i + 1/2) spacing; one voided sleeper every window / 10 along 3 km.
    let every = (window / 10.0 / spacing).round() as usize;
    let mut text = String::from("x,gap\n");
    // From 1 km behind the route's origin: the window holds track behind the train's start.
    let behind = (1e3 / spacing) as i64;
    for i in (-behind..(3e3 / spacing) as i64).step_by(every) {
        let x = (i as f64 + 0.5) * spacing;
        text += &format!("{},5e-4\n{},0\n", x - 0.1, x + 0.1);
    }
    let voided = route_file("voids", &text);
    let mut v = warmed(&layered_window(&voided.to_string_lossy()), 1.0);
    let in_window = v.system().voids.as_ref().map_or(0, |(voids, _)| voids.voids.len());
    let (tu, tv) = interleaved_per_step(&mut a, &mut v, 10, 500);
    println!(
        "| route: {in_window} voided sleepers in the window (gap 0.5 mm, closed under the wheels) vs the uniform 8-car window on two layers | {:.2}x ({:.2} us vs {:.2} us) |",
        tv / tu,
        tv * 1e6,
        tu * 1e6
    );
    let rows = (1e4 / spacing) as usize;
    let mut text = String::from("x,pad.k\n");
    for i in 0..rows {
        let k = uniform.track.sleepers.pad_k * (1.0 + 0.2 * (0.7 * i as f64).sin());
        text += &format!("{},{k}\n", (i as f64 - behind as f64) * spacing);
    }
    let changing = route_file("changing", &text);
    let changing_cfg = layered_window(&changing.to_string_lossy());
    let (uniform_s, changing_s) = alternated_minima(
        || wall_per_simulated_second_over(&uniform, 30.0),
        || wall_per_simulated_second_over(&changing_cfg, 30.0),
    );
    println!(
        "| route: 10 km whose pad stiffness changes at every sleeper vs the uniform 8-car window on two layers, wall time per simulated second over 30 m | {:.2}x ({:.3} s vs {:.3} s) |",
        changing_s / uniform_s,
        changing_s,
        uniform_s
    );
    let before = LIVE.load(Ordering::Relaxed);
    let sim = Simulation::new(&changing_cfg).unwrap();
    let with_route = LIVE.load(Ordering::Relaxed) - before;
    let table = sim.route_table().map_or(0, |t| t.bytes());
    drop(sim);
    let before = LIVE.load(Ordering::Relaxed);
    let sim = Simulation::new(&uniform).unwrap();
    let without = LIVE.load(Ordering::Relaxed) - before;
    drop(sim);
    println!(
        "| route: memory of the 10 km route ({rows} rows) | {:.1} bytes per row in the state, {:.1} bytes per row of the instance's heap |",
        table as f64 / rows as f64,
        with_route.saturating_sub(without) as f64 / rows as f64
    );
    for path in [equal, voided, changing] {
        std::fs::remove_file(path).expect("the bench's own file");
    }
}

/// The random profile's construction (best of 3, s) and evaluation (s per call) for `cfg`.
fn random_profile_costs(cfg: &RailConfig) -> (f64, f64) {
    let build = || Irregularity::new(cfg).expect("a valid rail");
    let construction = (0..3)
        .map(|_| {
            let t = Instant::now();
            std::hint::black_box(build());
            t.elapsed().as_secs_f64()
        })
        .fold(f64::INFINITY, f64::min);
    let irr = build();
    let n = 2_000_000;
    let t = Instant::now();
    let mut acc = 0.0;
    for i in 0..n {
        let x = std::hint::black_box(10.0 + 0.0087 * i as f64);
        acc += irr.under_axle(0, x).r_xx;
    }
    std::hint::black_box(acc);
    (construction, t.elapsed().as_secs_f64() / n as f64)
}

/// The one-way and nonlinear laws' step against the two-way law's; returns the two-way step.
fn contact_rows() -> f64 {
    let step = |contact| time_per_step(&paper(contact, SolverKind::Fast), 3.0, 20_000);
    let mut fastest = f64::INFINITY;
    for contact in [ContactModel::OneWayHertz, ContactModel::NonlinearHertz] {
        // Each law against two-way Hertz in alternation, so that a burst of load moves both.
        let (fast, t) = alternated_minima(|| step(ContactModel::TwoWayHertz), || step(contact));
        fastest = fastest.min(fast);
        println!("| {} vs two-way Hertz step, paper scenario (no lift-off: one iteration; nonlinear: Newton + chord) | {:.2}x ({:.2} us vs {:.2} us) |", contact.name(), t / fast, t * 1e6, fast * 1e6);
    }
    fastest
}

/// Least-squares slope of log(time) against log(size).
fn exponent(points: &[(f64, f64)]) -> f64 {
    let n = points.len() as f64;
    let (lx, ly): (Vec<f64>, Vec<f64>) = points.iter().map(|(x, y)| (x.ln(), y.ln())).unzip();
    let (mx, my) = (lx.iter().sum::<f64>() / n, ly.iter().sum::<f64>() / n);
    let sxy: f64 = lx.iter().zip(&ly).map(|(x, y)| (x - mx) * (y - my)).sum();
    let sxx: f64 = lx.iter().map(|x| (x - mx) * (x - mx)).sum();
    sxy / sxx
}

fn main() {
    println!("| measurement | value |");
    println!("| --- | --- |");
    // `cargo bench --bench performance -- <group>`: one group's rows alone (the whole table
    // takes minutes), e.g. to compare two builds back to back: the endless track's (window), the
    // route's, the Timoshenko rail's, the memory rows, the varying communication steps' row, the
    // contact laws' rows.
    let groups: [(&str, fn()); 6] = [
        ("window", window_rows),
        ("route", route_rows),
        ("timoshenko", timoshenko_rail),
        ("memory", memory_rows),
        ("varying", varying_steps),
        ("contact", || {
            contact_rows();
        }),
    ];
    if let Some((_, rows)) = groups
        .iter()
        .find(|(name, _)| std::env::args().skip(1).any(|a| a == *name))
    {
        rows();
        return;
    }
    for contact in [ContactModel::TwoWayHertz, ContactModel::Rigid] {
        let fast = time_per_step(&paper(contact, SolverKind::Fast), 3.0, 20_000);
        let reference = time_per_step(&paper(contact, SolverKind::Reference), 3.0, 200);
        println!(
            "| fast vs reference solver, paper scenario, {} | {:.1}x ({:.2} us vs {:.0} us per step) |",
            contact.name(),
            reference / fast,
            fast * 1e6,
            reference * 1e6
        );
    }
    let fast = contact_rows();
    let floor = floor_per_step(200, 200_000);
    println!("| full step vs floor (predictors + one banded product + corrector over 402 track DOFs) | {:.2}x ({:.2} us vs {:.2} us) |", fast / floor, fast * 1e6, floor * 1e6);
    let bare = time_per_step(
        &Config {
            vehicles: 0,
            ..Config::default()
        },
        0.1,
        50_000,
    );
    println!(
        "| full step vs a bare-track step (Newmark load, one banded solve, no axles) | {:.2}x ({:.2} us vs {:.2} us) |",
        fast / bare,
        fast * 1e6,
        bare * 1e6
    );
    println!(
        "| simulated time / wall time, paper scenario, Rust API, dt = 1e-4 | {:.0}x |",
        1e-4 / fast
    );

    let mut by_elements = vec![];
    for elements in [200, 800, 3200] {
        let cfg = Config {
            track: TrackConfig {
                elements,
                ..TrackConfig::default()
            },
            ..Config::default()
        };
        let t = time_per_step(&cfg, 3.0, 4_000);
        println!("| time per step, {elements} elements, 8 vehicles | {:.2} us |", t * 1e6);
        by_elements.push((elements as f64, t));
    }
    println!("| fitted exponent in elements | {:.2} |", exponent(&by_elements));
    let mut by_vehicles = vec![];
    for vehicles in [1, 4, 16] {
        // A track as long as the train, so that every vehicle is on it while timed.
        let length = 25.0 * vehicles as f64 + 50.0;
        let elements = (2.0 * length) as usize;
        let cfg = Config {
            vehicles,
            x0: 25.0 * vehicles as f64 + 10.0,
            track: TrackConfig {
                length,
                elements,
                ..TrackConfig::default()
            },
            probes: Probes::at(&[length / 4.0, length / 2.0, 0.75 * length]),
            ..Config::default()
        };
        let t = time_per_step(&cfg, 0.5, 10_000);
        println!(
            "| time per step, {vehicles} vehicles on a {length} m track ({elements} elements) | {:.2} us |",
            t * 1e6
        );
        by_vehicles.push((vehicles as f64, t));
    }
    println!(
        "| fitted exponent in vehicles (track grows with the train) | {:.2} |",
        exponent(&by_vehicles)
    );

    discrete_supports(fast);
    timoshenko_rail();

    no_cliff(fast);
    window_rows();
    route_rows();
    varying_steps();

    memory_rows();

    let random = RailConfig {
        psd: Spectrum::from_code(1).expect("German low"),
        ..RailConfig::default()
    };
    for (name, cfg) in [
        ("band 1-50 m (65 536 points)", random.clone()),
        (
            "band 0.1-100 m (2^20 points)",
            RailConfig {
                psd_lambda_min: 0.1,
                psd_lambda_max: 100.0,
                ..random.clone()
            },
        ),
        (
            "band 1-50 m + dip + joint + flat",
            RailConfig {
                dip_depth: 1e-3,
                joint_angle: 0.01,
                flat_length: 0.05,
                ..random.clone()
            },
        ),
    ] {
        let (construction, evaluation) = random_profile_costs(&cfg);
        println!(
            "| random profile, {name}: construction, evaluation under an axle | {:.1} ms, {:.0} ns per call |",
            construction * 1e3,
            evaluation * 1e9
        );
    }
}
