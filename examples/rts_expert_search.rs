//! The search that chose the targeted experts (`rts::expert::Expert::anti_simple` and
//! `anti_hit_n_run`): every combination of the grid below plays `N` games (default 100, seed 7,
//! distinct from the seeds of the tests, the demonstrations and Table III) against SIMPLE and
//! HIT_N_RUN, and the best eight per target are printed with both win rates.
//!
//! `cargo run --release --example rts_expert_search -- 100` (about a minute).

use triple_gail::rts::arena::run_match;
use triple_gail::rts::expert::Expert;
use triple_gail::rts::{Action, BuiltIn, Kind, Player};
fn main() {
    let games: usize = std::env::args()
        .nth(1)
        .map(|s| s.parse().expect("games: a number"))
        .unwrap_or(200);
    let mut rows = vec![];
    for troop in [Kind::Melee, Kind::Range] {
        for workers in [2usize, 3, 4] {
            for barracks in [1usize, 2] {
                for bf in [false, true] {
                    for attack_at in [1usize, 3, 5, 8] {
                        for harass_at in if troop == Kind::Range {
                            vec![0usize, 1, 2, 3]
                        } else {
                            vec![0]
                        } {
                            for alarm in [4.0] {
                                for respond in [Action::Defend, Action::AttackInRange] {
                                    let e = Expert {
                                        workers,
                                        barracks,
                                        troop,
                                        attack_at,
                                        harass_at,
                                        alarm,
                                        respond,
                                        barracks_first: bf,
                                        frame_skip: 50,
                                    };
                                    let mut r = [0.0; 2];
                                    for (i, b) in
                                        [BuiltIn::Simple, BuiltIn::HitNRun].into_iter().enumerate()
                                    {
                                        let rep = run_match(
                                            &mut || Box::new(e) as Box<dyn Player>,
                                            &mut || Box::new(b) as Box<dyn Player>,
                                            games,
                                            7,
                                        )
                                        .expect("games >= 1");
                                        r[i] = rep.win_rate;
                                    }
                                    rows.push((e, r));
                                }
                            }
                        }
                    }
                }
            }
        }
    }
    rows.sort_by(|a, b| b.1[0].total_cmp(&a.1[0]));
    println!("best vs SIMPLE");
    for (e, r) in rows.iter().take(8) {
        println!("{:.3} {:.3} {:?}", r[0], r[1], e);
    }
    rows.sort_by(|a, b| b.1[1].total_cmp(&a.1[1]));
    println!("best vs HNR");
    for (e, r) in rows.iter().take(8) {
        println!("{:.3} {:.3} {:?}", r[0], r[1], e);
    }
}
