//! A control step allocates nothing on the heap: a counting global allocator
//! watches thousands of steps of a whole crossing of condition 1.

use controller::{Controller, Measurement, Params, Terrain};
use generated::Paper;
use snakecross::sim::run::{RunOptions, run};
use snakecross::sim::scenario::Scenario;
use std::alloc::{GlobalAlloc, Layout, System};
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

struct Counting;

static COUNTING: AtomicBool = AtomicBool::new(false);
static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if COUNTING.load(Ordering::Relaxed) {
            ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        }
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        if COUNTING.load(Ordering::Relaxed) {
            ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        }
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// The counter is global: the tests take turns.
static TURN: std::sync::Mutex<()> = std::sync::Mutex::new(());

#[test]
fn a_whole_crossing_of_control_steps_allocates_nothing() {
    let _turn = TURN.lock().unwrap_or_else(|e| e.into_inner());
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let mut sc = Scenario::from_file(&root.join("scenarios/condition1.toml"), &root).unwrap();
    // every counter-measure to noise on, so that their code runs too
    sc.setup.params = Params {
        // a shorter warm-up, so that the approach below runs its law too
        observer_warm_up: 1.0,
        ..sc.setup.params.with_noise_counter_measures()
    };
    // the measurements of a whole run (every phase and switch), recorded first
    let rows = run(&sc, RunOptions::default()).unwrap().rows;
    let measurements: Vec<Measurement<17>> = rows.iter().map(|r| r.as_measurement()).collect();
    let terrain = Terrain {
        p_front: sc.setup.terrain.p_front,
        theta_front: sc.setup.terrain.theta_front,
    };
    let mut ctl = Controller::<_, 9, 17, 7>::new(Paper::new(), sc.setup.params, terrain).unwrap();
    // condition 1 starts the head adaptive motion at once: a second
    // controller approaches from 0.2 m further away
    let mut approaching = ctl.clone();
    let far: Vec<Measurement<17>> = measurements[..10]
        .iter()
        .map(|m| {
            let mut far = *m;
            far.head_position[0] -= 0.2;
            far
        })
        .collect();
    let mut phases = std::collections::BTreeSet::new();
    let mut commands = Vec::with_capacity(measurements.len() + far.len());
    COUNTING.store(true, Ordering::SeqCst);
    for m in &far {
        commands.push(approaching.step(m));
    }
    for m in &measurements {
        commands.push(ctl.step(m));
    }
    COUNTING.store(false, Ordering::SeqCst);
    let allocations = ALLOCATIONS.load(Ordering::SeqCst);
    for c in &commands {
        phases.insert(c.as_ref().unwrap().status.phase.name());
    }
    assert_eq!(
        allocations,
        0,
        "{allocations} heap allocations in {} control steps",
        measurements.len()
    );
    assert!(measurements.len() >= 900);
    assert_eq!(phases.len(), 4, "not every phase was exercised: {phases:?}");
}

#[test]
fn the_terrain_estimator_allocates_nothing_after_construction() {
    let _turn = TURN.lock().unwrap_or_else(|e| e.into_inner());
    use estimator::{Config, Ray, TerrainEstimator};
    use kinematics::frames::{FrontPlane, rot_z};
    use nalgebra::Vector3;
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let sc = Scenario::from_file(&root.join("scenarios/condition1_sensed.toml"), &root).unwrap();
    let sensor = sc.setup.sensor.clone().unwrap();
    let truth = FrontPlane::new(sc.setup.terrain.p_front, sc.setup.terrain.theta_front);
    // the scans of a head moving from 1 m to 2 cm before the edge, then
    // rising over it (the front plane in sight), read first
    let mut reader = snakecross::sim::range_sensor::RangeSensor::new(sensor.clone());
    let r1 = rot_z(std::f64::consts::PI);
    let scans: Vec<Vec<Vec<Ray>>> = (0..400)
        .map(|k| {
            let s = k as f64 / 399.0;
            let rise = (s - 0.8).max(0.0) * 0.6;
            let head = Vector3::new(
                -0.405 + 0.98 * s.min(0.8) / 0.8,
                0.146 + 0.1 * (9.0 * s).sin(),
                0.029 + rise,
            );
            let (origin, fans) = snakecross::sensor::rays(&sensor, &head, &r1);
            let ranges = reader.read(&truth, &head, &r1);
            fans.iter()
                .zip(&ranges)
                .map(|(dirs, rs)| {
                    dirs.iter()
                        .zip(rs)
                        .map(|(d, &range)| Ray {
                            origin: origin.into(),
                            direction: (*d).into(),
                            range,
                        })
                        .collect()
                })
                .collect()
        })
        .collect();
    let config = Config {
        range_max: sensor.range_max,
        ..Config::default()
    };
    let mut est = TerrainEstimator::new(config, sensor.fan.len(), sensor.max_rays());
    let mut estimates = Vec::with_capacity(scans.len());
    COUNTING.store(true, Ordering::SeqCst);
    let before = ALLOCATIONS.load(Ordering::SeqCst);
    for (k, scan) in scans.iter().enumerate() {
        for (f, rays) in scan.iter().enumerate() {
            est.add_scan(f, rays);
        }
        est.add_contact([0.7, 0.146 + 0.001 * k as f64, 0.097]);
        estimates.push(est.estimate([0.5, 0.146]).is_some());
    }
    let allocations = ALLOCATIONS.load(Ordering::SeqCst) - before;
    COUNTING.store(false, Ordering::SeqCst);
    assert_eq!(
        allocations,
        0,
        "{allocations} heap allocations in {} estimates",
        scans.len()
    );
    assert!(
        estimates.iter().filter(|&&e| e).count() > 100,
        "the scans gave estimates"
    );
}
