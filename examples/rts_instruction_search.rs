//! The search that chose the instruction experts (`rts::expert::Instructions::anti_simple` and
//! `anti_hit_n_run`): flag-set scripts that, like the built-in AIs, set several of the 9 actions
//! every 20 ticks. Every combination of the grid below plays `N` games (default 200, match seed
//! 23, a seed no test, demonstration or table uses) against SIMPLE and HIT_N_RUN; the best ten
//! per target are printed with both win rates, and then the best pair: the anti-SIMPLE and
//! anti-HIT_N_RUN scripts that maximise the sum of their matched win rates subject to the matched
//! expert beating the mismatched one by 10 points in SIMPLE's column and 25 in HIT_N_RUN's.
//!
//! `cargo run --release --example rts_instruction_search -- 200` (a few minutes on two cores).

use triple_gail::rts::arena::run_match;
use triple_gail::rts::{BuiltIn, Kind, Player, Script};

fn main() {
    let games: usize = std::env::args()
        .nth(1)
        .map(|s| s.parse().expect("games: a number"))
        .unwrap_or(200);
    let mut grid = vec![];
    for troop in [Kind::Melee, Kind::Range] {
        for workers in [2usize, 3, 4, 5] {
            for barracks in [1usize, 2] {
                for attack_at in [2usize, 3, 4, 5, 6, 8] {
                    let harass: &[usize] = if troop == Kind::Range {
                        &[0, 1, 2, 3]
                    } else {
                        &[0]
                    };
                    for &harass_at in harass {
                        for defend in [false, true] {
                            for attack_in_range in [false, true] {
                                grid.push(Script {
                                    workers,
                                    barracks,
                                    troop,
                                    attack_at,
                                    harass_at,
                                    defend,
                                    attack_in_range,
                                    frame_skip: 20,
                                });
                            }
                        }
                    }
                }
            }
        }
    }
    eprintln!("{} scripts x 2 AIs x {games} games", grid.len());
    let rate = |s: Script| {
        let mut r = [0.0; 2];
        for (i, b) in [BuiltIn::Simple, BuiltIn::HitNRun].into_iter().enumerate() {
            r[i] = run_match(
                &mut || Box::new(s) as Box<dyn Player>,
                &mut || Box::new(b) as Box<dyn Player>,
                games,
                23,
            )
            .expect("games >= 1")
            .win_rate;
        }
        (s, r)
    };
    // every core takes a share of the grid (std threads: the example builds for wasm32 too)
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let share = grid.len().div_ceil(cores);
    let rows: Vec<(Script, [f64; 2])> = std::thread::scope(|scope| {
        let parts: Vec<_> = grid
            .chunks(share)
            .map(|part| scope.spawn(move || part.iter().map(|&s| rate(s)).collect::<Vec<_>>()))
            .collect();
        parts
            .into_iter()
            .flat_map(|h| h.join().expect("a search thread"))
            .collect()
    });
    for (col, name) in [(0usize, "SIMPLE"), (1, "HIT_N_RUN")] {
        let mut sorted = rows.clone();
        sorted.sort_by(|a, b| b.1[col].total_cmp(&a.1[col]));
        println!("best vs {name} (win rate vs SIMPLE, vs HIT_N_RUN)");
        for (s, r) in sorted.iter().take(10) {
            println!("{:.3} {:.3} {:?}", r[0], r[1], s);
        }
    }
    // The best pair: (anti-SIMPLE a, anti-HIT_N_RUN h) with a_S - h_S >= 0.10 and
    // h_H - a_H >= 0.25, maximising a_S + h_H.
    let mut best: Option<(f64, usize, usize)> = None;
    for (i, (_, a)) in rows.iter().enumerate() {
        for (j, (_, h)) in rows.iter().enumerate() {
            if a[0] - h[0] >= 0.10 && h[1] - a[1] >= 0.25 {
                let score = a[0] + h[1];
                if best.is_none_or(|(b, _, _)| score > b) {
                    best = Some((score, i, j));
                }
            }
        }
    }
    match best {
        Some((_, i, j)) => {
            println!("best pair with the gaps");
            println!(
                "anti-SIMPLE    {:.3} {:.3} {:?}",
                rows[i].1[0], rows[i].1[1], rows[i].0
            );
            println!(
                "anti-HIT_N_RUN {:.3} {:.3} {:?}",
                rows[j].1[0], rows[j].1[1], rows[j].0
            );
        }
        None => println!("no pair has both gaps"),
    }
}
