//! The engine's rules, each on a hand-built scenario, and whole games.

use super::ai::{play, BuiltIn, Player, Script};
use super::arena::run_match;
use super::combat::damage;
use super::fog::Fog;
use super::game::{Game, Outcome};
use super::map::{barracks_site, starting_layout, MAP};
use super::rules::{apply, Action, ActionSet};
use super::units::{GatherPhase, Kind, Order};
use rand::SeedableRng;

/// A game with a base for each player far apart, so it does not end by itself, and a resource
/// patch each in the far corners.
fn arena() -> Game {
    let mut g = Game::empty();
    g.add_unit(0, Kind::Base, 2.0, 2.0);
    g.add_unit(1, Kind::Base, 17.0, 17.0);
    g.add_unit(0, Kind::Resource, 0.0, 19.0);
    g.add_unit(1, Kind::Resource, 19.0, 0.0);
    g
}

fn run(g: &mut Game, ticks: u32) {
    for _ in 0..ticks {
        g.step();
    }
}

#[test]
fn damage_is_attack_minus_defence() {
    assert_eq!(damage(15, 2), 13); // melee on a base
    assert_eq!(damage(2, 2), 0); // a worker cannot hurt a base
    assert_eq!(damage(10, 0), 10);
    let mut g = arena();
    let m = g.add_unit(0, Kind::Melee, 10.0, 10.0);
    let t = g.add_unit(1, Kind::Melee, 11.0, 10.0);
    let i = g.index_of(m).unwrap();
    g.units[i].order = Order::Attack { target: t };
    g.step();
    assert_eq!(
        g.unit(t).unwrap().hp,
        100 - 14,
        "15 - def 1, at once in range 1"
    );
}

#[test]
fn attacks_wait_for_the_cooldown() {
    let mut g = arena();
    let m = g.add_unit(0, Kind::Melee, 10.0, 10.0);
    // a barracks does not fight back, so only m's cooldown matters
    let t = g.add_unit(1, Kind::Barracks, 11.0, 10.0);
    let i = g.index_of(m).unwrap();
    g.units[i].order = Order::Attack { target: t };
    let mut hits = Vec::new();
    let mut hp = 200;
    for k in 0..46 {
        g.step();
        let now = g.unit(t).unwrap().hp;
        if now < hp {
            hits.push(k);
            hp = now;
        }
    }
    assert_eq!(hits, vec![0, 15, 30, 45], "melee cooldown 15");
}

#[test]
fn range_units_fire_bullets_that_fly() {
    let mut g = arena();
    let r = g.add_unit(0, Kind::Range, 5.0, 10.0);
    let t = g.add_unit(1, Kind::Barracks, 9.0, 10.0);
    let i = g.index_of(r).unwrap();
    g.units[i].order = Order::Attack { target: t };
    g.step();
    assert_eq!(g.bullets.len(), 1, "fired from 4 cells: in range 5");
    assert_eq!(g.unit(t).unwrap().hp, 200);
    let mut ticks = 1;
    while g.unit(t).unwrap().hp == 200 {
        g.step();
        ticks += 1;
        assert!(ticks < 40, "the bullet arrives");
    }
    // fired on tick 1; 19 steps of 0.2 bring it within 0.3, and the hit is checked before the
    // next step (ELF `Bullet::Forward`)
    assert_eq!(ticks, 21);
    assert_eq!(g.unit(t).unwrap().hp, 200 - 9);
}

#[test]
fn a_hit_idle_unit_fights_back() {
    let mut g = arena();
    let a = g.add_unit(0, Kind::Melee, 10.0, 10.0);
    let b = g.add_unit(1, Kind::Worker, 11.0, 10.0);
    let i = g.index_of(a).unwrap();
    g.units[i].order = Order::Attack { target: b };
    g.step();
    assert_eq!(g.unit(b).unwrap().order, Order::Attack { target: a });
    assert_eq!(g.economy_attackers(1), vec![a], "a worker is the economy");
}

#[test]
fn a_gathering_trip_brings_five() {
    let mut g = arena();
    let res = g.add_unit(0, Kind::Resource, 5.0, 2.0);
    g.units.retain(|u| !(u.kind == Kind::Resource && u.id == 3));
    let w = g.add_unit(0, Kind::Worker, 3.0, 2.0);
    let i = g.index_of(w).unwrap();
    g.units[i].order = Order::Gather {
        resource: res,
        phase: GatherPhase::ToResource,
    };
    let start = g.resource[0];
    let mut first = None;
    for k in 0..400 {
        g.step();
        if first.is_none() && g.resource[0] > start {
            first = Some(k);
        }
    }
    let first = first.expect("a trip completes");
    // walk ~1 cell, harvest 40 ticks, walk back ~2 cells: at least the harvest time
    assert!((40..100).contains(&first), "{first}");
    assert_eq!((g.resource[0] - start) % 5, 0);
    assert!(g.resource[0] - start >= 15, "several trips in 400 ticks");
    assert_eq!(
        g.unit(res).unwrap().hp,
        1000 - (g.resource[0] - start) - carried(&g, w)
    );
}

fn carried(g: &Game, w: u32) -> i32 {
    match g.unit(w).unwrap().order {
        Order::Gather {
            phase: GatherPhase::ToBase(c),
            ..
        } => c,
        _ => 0,
    }
}

#[test]
fn training_costs_and_takes_fifty_ticks() {
    let mut g = arena();
    g.resource[0] = 120;
    let base = g.units[0].id;
    apply(&mut g, 0, ActionSet::one(Action::BuildWorker));
    assert_eq!(g.resource[0], 70, "the cost is paid when training starts");
    let busy = g.unit(base).unwrap().order;
    assert!(
        matches!(
            busy,
            Order::Train {
                kind: Kind::Worker,
                ..
            }
        ),
        "{busy:?}"
    );
    // a busy base takes no second order
    apply(&mut g, 0, ActionSet::one(Action::BuildWorker));
    assert_eq!(g.resource[0], 70);
    run(&mut g, 50);
    assert_eq!(g.count(0, Kind::Worker), 0, "not before 50 ticks");
    g.step();
    assert_eq!(g.count(0, Kind::Worker), 1);
    // too poor: nothing happens
    g.resource[0] = 40;
    apply(&mut g, 0, ActionSet::one(Action::BuildWorker));
    assert_eq!(g.resource[0], 40);
    assert_eq!(g.unit(base).unwrap().order, Order::Idle);
}

#[test]
fn a_worker_builds_barracks_near_the_base() {
    let mut g = arena();
    g.units.retain(|u| !(u.kind == Kind::Resource && u.id == 3));
    let res = g.add_unit(0, Kind::Resource, 2.0, 6.0);
    let w = g.add_unit(0, Kind::Worker, 3.0, 4.0);
    g.resource[0] = 250;
    apply(&mut g, 0, ActionSet::default()); // idle workers gather
    apply(&mut g, 0, ActionSet::one(Action::BuildBarrack));
    let order = g.unit(w).unwrap().order;
    assert!(
        matches!(order, Order::Build { done_at: None, .. }),
        "{order:?}"
    );
    let mut paid_at = None;
    for k in 0..300 {
        g.step();
        if paid_at.is_none() && g.resource[0] < 250 {
            paid_at = Some(k);
        }
        if g.count(0, Kind::Barracks) == 1 {
            let paid = paid_at.expect("paid before done");
            assert!(k - paid >= 40, "built over 40 ticks: {paid} .. {k}");
            assert_eq!(g.resource[0], 50);
            let b = g.units.iter().find(|u| u.kind == Kind::Barracks).unwrap();
            let (x, y) = b.cell();
            assert!((x - 2).abs() <= 3 && (y - 2).abs() <= 3 && x >= 2 && y >= 2);
            assert!(g.unit(res).is_some());
            return;
        }
    }
    panic!("no barracks in 300 ticks");
}

#[test]
fn the_barracks_site_is_scanned_in_elf_order_toward_the_centre() {
    // ELF `FindEmptyPlaceNearby`: x outer, y inner, each from the side of the centre inward,
    // so a free square puts the barracks at the base's corner facing the map's centre.
    let g = arena();
    assert_eq!(barracks_site(&g.units, 4, 4), Some((7, 7)));
    assert_eq!(barracks_site(&g.units, 15, 4), Some((12, 7)));
    assert_eq!(barracks_site(&g.units, 15, 16), Some((12, 13)));
    // A taken cell moves the site along y first (the inner loop), then along x.
    let mut g = arena();
    g.add_unit(0, Kind::Worker, 7.0, 7.0);
    assert_eq!(barracks_site(&g.units, 4, 4), Some((7, 6)));
    // Cells within 2 of the edge are skipped: a base in the corner builds inside the margin.
    let g = arena();
    assert_eq!(barracks_site(&g.units, 1, 1), Some((4, 4)));
    assert_eq!(barracks_site(&g.units, 18, 0), Some((15, 3)));
}

#[test]
fn fog_is_manhattan_vision_of_own_units() {
    let mut g = Game::empty();
    g.add_unit(0, Kind::Worker, 10.0, 10.0); // vision 3
    let f = Fog::of(&g, 0);
    assert!(f.sees(10, 10) && f.sees(13, 10) && f.sees(11, 12) && f.sees(10, 7));
    assert!(!f.sees(14, 10) && !f.sees(12, 12) && !f.sees(0, 0));
    assert!(
        !Fog::of(&g, 1).sees(10, 10),
        "the other player sees nothing"
    );
}

#[test]
fn losing_the_base_loses_and_both_at_once_ties() {
    let mut g = arena();
    let b1 = g.units[1].id;
    g.units[1].hp = 5;
    let m = g.add_unit(0, Kind::Melee, 16.0, 17.0);
    let i = g.index_of(m).unwrap();
    g.units[i].order = Order::Attack { target: b1 };
    g.step();
    assert_eq!(g.outcome(), Some(Outcome::Win(0)));
    let mut g = arena();
    g.units[0].hp = 0;
    g.units[1].hp = 0;
    g.step();
    assert_eq!(g.outcome(), Some(Outcome::Tie));
    let mut g = arena();
    g.max_tick = 10;
    run(&mut g, 9);
    assert!(!g.done());
    g.step();
    assert_eq!(g.outcome(), Some(Outcome::Tie), "the tick limit ties");
}

#[test]
fn starting_layouts_are_mirrored_and_in_range() {
    let mut flips = std::collections::HashSet::new();
    for seed in 0..200 {
        let mut rng = super::game::RtsRng::seed_from_u64(seed);
        let l = starting_layout(&mut rng);
        let base = |o| {
            l.iter()
                .find(|p| p.owner == o && p.kind == Kind::Base)
                .unwrap()
        };
        let (b0, b1) = (base(0), base(1));
        // before mirroring player 0 is in [0,6]^2 and player 1 in [13,19]^2
        let side = |v: i32| {
            if v <= 6 {
                0
            } else if v >= 13 {
                1
            } else {
                9
            }
        };
        assert_ne!(side(b0.x), 9);
        assert_eq!(side(b0.x) + side(b1.x), 1);
        assert_eq!(side(b0.y) + side(b1.y), 1);
        flips.insert((side(b0.x), side(b0.y)));
        for p in &l {
            assert!((0..MAP).contains(&p.x) && (0..MAP).contains(&p.y));
        }
        assert_eq!(l.iter().filter(|p| p.kind == Kind::Resource).count(), 2);
    }
    assert_eq!(flips.len(), 4, "all four mirrorings occur");
}

fn census_over(mut me: impl Player, seed: u64, ticks: u32) -> (usize, usize, usize, usize) {
    let mut g = Game::new(seed);
    // an economy and no army
    let mut idle = Script {
        workers: 3,
        barracks: 0,
        troop: Kind::Melee,
        attack_at: usize::MAX,
        harass_at: 0,
        defend: false,
        attack_in_range: false,
        frame_skip: 50,
    };
    let mut built = (0, 0, 0, 0);
    while g.tick < ticks && !g.done() {
        for (p, pl) in [&mut me as &mut dyn Player, &mut idle]
            .iter_mut()
            .enumerate()
        {
            if g.tick % pl.frame_skip() == 0 {
                let set = pl.decide(&g, p as u8);
                apply(&mut g, p as u8, set);
            }
        }
        g.step();
        built.0 = built.0.max(g.count(0, Kind::Worker));
        built.1 = built.1.max(g.count(0, Kind::Barracks));
        built.2 = built.2.max(g.count(0, Kind::Melee));
        built.3 = built.3.max(g.count(0, Kind::Range));
    }
    built
}

#[test]
fn each_ai_follows_its_build_order() {
    // against an opponent that gathers and never fights, over 4,000 ticks
    for seed in 1..=5 {
        let (w, b, m, r) = census_over(BuiltIn::Simple, seed, 4000);
        assert_eq!(
            (w, b),
            (3, 1),
            "SIMPLE keeps 3 workers and one barracks (seed {seed})"
        );
        assert!(
            m >= 2 && r <= 1,
            "SIMPLE trains melee (r only from the start): {m} {r}"
        );
        let (w, b, m, r) = census_over(BuiltIn::HitNRun, seed, 4000);
        assert_eq!((w, b), (3, 1), "HIT_N_RUN keeps 3 workers and one barracks");
        assert!(r >= 2 && m <= 1, "HIT_N_RUN trains range: {m} {r}");
        if seed == 5 {
            // the opponent starts without workers here, so the script's first troop attacks
            // at once (nothing else of the enemy is left) and wins before it builds anything
            continue;
        }
        let script = Script {
            workers: 5,
            barracks: 2,
            troop: Kind::Range,
            attack_at: usize::MAX,
            harass_at: 0,
            // never engages, so nothing it trains is lost to the opponent's starting units
            defend: false,
            attack_in_range: false,
            frame_skip: 50,
        };
        let (w, b, m, r) = census_over(script, seed, 4500);
        assert_eq!((w, b), (5, 2), "a script keeps its workers and barracks");
        assert!(r >= 2 && m <= 1, "and trains its troop: {m} {r}");
    }
}

#[test]
fn games_are_deterministic_and_end() {
    let play_one = |seed| {
        let mut g = Game::new(seed);
        let (mut a, mut b) = (BuiltIn::Simple, BuiltIn::HitNRun);
        let o = play(&mut g, [&mut a, &mut b]);
        (o, g.tick, g.resource)
    };
    assert_eq!(play_one(7), play_one(7));
    let many: std::collections::HashSet<_> = (0..20).map(|s| play_one(s).1).collect();
    assert!(many.len() > 10, "different seeds, different games");
    let r = run_match(
        &mut || Box::new(BuiltIn::Simple),
        &mut || Box::new(BuiltIn::Simple),
        100,
        1,
    )
    .unwrap();
    assert_eq!(r.wins + r.losses + r.ties, 100);
    // the same AI on both sides, each side in turn: about even
    assert!((0.35..=0.65).contains(&r.win_rate), "{r:?}");
    assert!(r.mean_ticks > 500.0 && r.mean_ticks < 30_000.0, "{r:?}");
}

#[test]
fn a_later_action_of_one_decision_overrides_an_earlier_one() {
    // ELF fills one command slot per unit in action order: DEFEND, last, turns the idle melee on
    // the intruder at the base, although ATTACK (earlier) sent it to the enemy base
    let mut g = arena();
    let m = g.add_unit(0, Kind::Melee, 6.0, 6.0);
    let intruder = g.add_unit(1, Kind::Melee, 3.0, 3.0);
    let mut set = ActionSet::one(Action::Attack);
    set.add(Action::Defend);
    apply(&mut g, 0, set);
    assert_eq!(g.unit(m).unwrap().order, Order::Attack { target: intruder });
    // ATTACK alone sends it to the base
    let mut g2 = arena();
    let m2 = g2.add_unit(0, Kind::Melee, 6.0, 6.0);
    g2.add_unit(1, Kind::Melee, 3.0, 3.0);
    apply(&mut g2, 0, ActionSet::one(Action::Attack));
    let enemy_base = g2.units[g2.base_of(1).unwrap()].id;
    assert_eq!(
        g2.unit(m2).unwrap().order,
        Order::Attack { target: enemy_base }
    );
}

#[test]
fn a_decision_reads_the_orders_from_before_it() {
    // the only worker is idle: this decision sends it to gather, but BUILD_BARRACK looks for a
    // worker that was gathering before the decision, so nothing is built yet
    let mut g = arena();
    let w = g.add_unit(0, Kind::Worker, 3.0, 3.0);
    g.resource[0] = 200;
    apply(&mut g, 0, ActionSet::one(Action::BuildBarrack));
    assert!(matches!(g.unit(w).unwrap().order, Order::Gather { .. }));
    apply(&mut g, 0, ActionSet::one(Action::BuildBarrack));
    assert!(matches!(g.unit(w).unwrap().order, Order::Build { .. }));
    // DEFEND leaves a troop that was attacking before the decision alone
    let mut g = arena();
    let m = g.add_unit(0, Kind::Melee, 6.0, 6.0);
    let far = g.add_unit(1, Kind::Worker, 12.0, 12.0);
    g.add_unit(1, Kind::Melee, 3.0, 3.0);
    let i = g.index_of(m).unwrap();
    g.units[i].order = Order::Attack { target: far };
    apply(&mut g, 0, ActionSet::one(Action::Defend));
    assert_eq!(g.unit(m).unwrap().order, Order::Attack { target: far });
}

#[test]
fn the_built_in_ais_check_each_flag_on_the_resource_as_it_stands() {
    // SIMPLE with two workers and 120 resource wants a worker and a melee unit; its base is busy,
    // so the worker is not paid for and the melee unit is (ELF's flags do not pre-spend)
    let mut g = arena();
    g.add_unit(0, Kind::Worker, 3.0, 3.0);
    g.add_unit(0, Kind::Worker, 4.0, 3.0);
    let b = g.add_unit(0, Kind::Barracks, 5.0, 5.0);
    let base = g.base_of(0).unwrap();
    g.units[base].order = Order::Train {
        kind: Kind::Worker,
        done_at: 40,
    };
    g.resource[0] = 120;
    let set = BuiltIn::Simple.decide(&g, 0);
    assert!(set.has(Action::BuildWorker) && set.has(Action::BuildMelee));
    apply(&mut g, 0, set);
    assert!(matches!(
        g.unit(b).unwrap().order,
        Order::Train {
            kind: Kind::Melee,
            ..
        }
    ));
    assert_eq!(g.resource[0], 20);
}

#[test]
fn the_economy_is_attacked_while_a_hit_unit_and_its_attacker_live() {
    // ELF keeps the last damager per unit: it counts while both live
    let mut g = arena();
    let a = g.add_unit(0, Kind::Range, 10.0, 10.0);
    let w = g.add_unit(1, Kind::Worker, 13.0, 10.0);
    let i = g.index_of(a).unwrap();
    g.units[i].order = Order::Attack { target: w };
    while g.unit(w).is_some_and(|u| u.hp == 50) {
        g.step();
    }
    assert_eq!(g.economy_attackers(1), vec![a]);
    // the hit worker fights back; keep it from reaching the shooter, and let it die
    while g.unit(w).is_some() {
        let j = g.index_of(w).unwrap();
        g.units[j].order = Order::Move { x: 13.0, y: 10.0 };
        g.step();
    }
    assert!(g.economy_attackers(1).is_empty(), "the hit unit is gone");
}

#[test]
fn kinds_and_actions_are_named_once() {
    for k in Kind::ALL {
        assert_eq!(serde_json::to_value(k).unwrap(), k.name(), "{k:?}");
    }
    let names: std::collections::HashSet<_> = Action::ALL.iter().map(|a| a.name()).collect();
    assert_eq!(names.len(), super::rules::ACTIONS);
    assert_eq!(Action::HitAndRun.name(), "HIT_AND_RUN");
    assert_eq!(Action::ALL[0].name(), "START");
}

#[test]
fn players_by_name_take_a_frame_skip_suffix() {
    use super::arena::{builtin_player, PLAYER_NAMES};
    for name in PLAYER_NAMES {
        let p = builtin_player(name).unwrap();
        let want = if name.starts_with("expert") { 50 } else { 20 };
        assert_eq!(p.frame_skip(), want, "{name}");
        assert_eq!(
            builtin_player(&format!("{name}@50")).unwrap().frame_skip(),
            50
        );
    }
    for bad in ["simple@", "simple@0", "simple@x", "nobody@50", "nobody"] {
        let err = builtin_player(bad).err().expect(bad).to_string();
        assert!(err.contains(bad.split('@').next().unwrap()), "{bad}: {err}");
    }
}

/// Why START alone wins about 0.5% of games: only in games where the opponent never gets a
/// barracks (its builder holds a Build order it never completes), so it never trains a troop;
/// once the resources run out, the rule layer sends each side's units at the other's base, and
/// the idle player's starting melee and range units (the random extras) beat workers.
#[test]
fn start_alone_wins_only_against_an_opponent_that_never_got_a_barracks() {
    use crate::rts::arena::game_seed;
    use crate::rts::expert::Idle;
    let (mut wins, mut games) = (0, 0);
    for k in 0..1000usize {
        let mut g = Game::new(game_seed(1, k));
        let idle = (k % 2) as u8;
        let mut players: [Box<dyn Player>; 2] = if idle == 0 {
            [Box::new(Idle), Box::new(BuiltIn::Simple)]
        } else {
            [Box::new(BuiltIn::Simple), Box::new(Idle)]
        };
        let mut barracks = false;
        while !g.done() {
            for (me, p) in players.iter_mut().enumerate() {
                if g.tick % p.frame_skip() == 0 {
                    let set = p.decide(&g, me as u8);
                    apply(&mut g, me as u8, set);
                }
            }
            g.step();
            barracks |= g
                .units
                .iter()
                .any(|u| u.owner != idle && u.kind == Kind::Barracks);
        }
        games += 1;
        if g.outcome() == Some(Outcome::Win(idle)) {
            wins += 1;
            assert!(
                !barracks,
                "game {k}: START won against an opponent with a barracks"
            );
            assert!(
                g.units
                    .iter()
                    .any(|u| u.owner == idle && matches!(u.kind, Kind::Melee | Kind::Range)),
                "game {k}: won without troops"
            );
        }
    }
    assert!(wins > 0 && wins * 100 < games, "{wins} of {games}");
}
