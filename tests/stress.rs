//! The simulator under stress: many reactive episodes across densities 5-80 vehicles/km/lane, and
//! replayed and reactive resets from every demonstration of the benchmark. Each reset and step
//! must leave every vehicle finite, no two vehicles overlapping at a reset, and no vehicle but
//! the ego off the pavement. `STRESS_EPISODES` sets the number of reactive episodes (`make test`:
//! 300; `make stress`: 10,000, with its figures printed).
//!
//! What `make stress` found and what fixed it (README, "Robustness"): at reset, a ramp car placed
//! near the ramp's end with too high a speed could not stop short of it, overran the end and drove
//! on the verge (3 of 10,000 episodes, first at episode 339, density 8). Ramp cars now spawn no
//! faster than they can stop from at 3 m/s^2.

use triple_gail::data::synthetic::{generate, SyntheticConfig};
use triple_gail::sim::collision::overlap;
use triple_gail::sim::{Env, SimConfig};

/// Every vehicle finite; none but the ego off the pavement; with `spawn`, no overlaps. The first
/// violation, if any.
fn check(env: &Env, spawn: bool, what: &str) -> Result<(), String> {
    let w = env.world();
    for (i, v) in w.vehicles.iter().enumerate() {
        let vals = [v.x, v.y, v.heading, v.speed, v.length, v.width];
        if !vals.iter().all(|x| x.is_finite()) {
            return Err(format!("{what}: vehicle {i} not finite: {v:?}"));
        }
        let ego = w.has_ego && i == 0;
        if !ego && v.x >= 0.0 && v.x <= w.road.length_m && !w.road.on_road(v.x, v.y) {
            return Err(format!("{what}: vehicle {i} off the road: {v:?}"));
        }
    }
    if spawn {
        for i in 0..w.vehicles.len() {
            for j in i + 1..w.vehicles.len() {
                if overlap(&w.vehicles[i], &w.vehicles[j]) {
                    return Err(format!("{what}: vehicles {i} and {j} overlap at the reset"));
                }
            }
        }
    }
    Ok(())
}

#[test]
fn reactive_episodes_across_densities_stay_sane() {
    let n: usize = std::env::var("STRESS_EPISODES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(300);
    let t0 = std::time::Instant::now();
    let (mut steps, mut vehicles, mut collisions) = (0u64, 0u64, 0usize);
    let mut bad: Vec<String> = Vec::new();
    for k in 0..n {
        let density = 5.0 + (k * 37 % 76) as f64;
        let mut env = Env::new(SimConfig {
            seed: k as u64,
            density,
            ..Default::default()
        })
        .unwrap();
        let what = format!("episode {k} (density {density})");
        let mut verdict = check(&env, true, &what);
        // a capped episode: the ego on the autopilot, the traffic reacting
        for _ in 0..300 {
            let a = env.autopilot_action();
            let info = env.step(a);
            steps += 1;
            vehicles += env.world().vehicles.len() as u64;
            verdict = verdict.and_then(|_| check(&env, false, &what));
            if info.done {
                collisions += usize::from(info.collided);
                break;
            }
        }
        bad.extend(verdict.err());
    }
    let secs = t0.elapsed().as_secs_f64();
    println!(
        "stress: {n} reactive episodes, {steps} steps, {vehicles} vehicle-steps in {secs:.1} s; \
         the ego's autopilot collided in {collisions}; {} episodes broke a rule",
        bad.len()
    );
    assert!(
        bad.is_empty(),
        "{} of {n} episodes broke a rule, first: {:?}",
        bad.len(),
        &bad[..bad.len().min(3)]
    );
}

#[test]
fn resets_from_every_demonstration_stay_sane() {
    let set = generate(&SyntheticConfig::default(), &mut |_, _| {}).unwrap();
    let mut env = Env::new(SimConfig::default()).unwrap();
    for i in 0..set.demos.len() {
        let start = set.start(i).unwrap();
        for reactive in [false, true] {
            if reactive {
                env.reset_reactive(&start);
            } else {
                env.reset_replay(&start);
            }
            let what = format!("demo {i} (reactive {reactive})");
            check(&env, true, &what).unwrap();
            for _ in 0..20 {
                let a = env.lane_keeper_action();
                if env.step(a).done {
                    break;
                }
                check(&env, false, &what).unwrap();
            }
        }
    }
}
