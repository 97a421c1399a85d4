//! Skill labels: lane-change events and the 13 s labelled windows cut around them.
//!
//! Rules (after the paper: 130-frame windows, three skills, lower lane id = left):
//! * **Event.** A lane change is a change of lane id after which the vehicle stays in the new lane
//!   for at least `min_dwell` frames (1 s). Shorter visits of another lane id (flicker at a lane
//!   boundary) are noise: they neither count as events nor reset the current lane.
//! * **Lane-change window.** Holds exactly one event, placed at offset `event_offset` frames from
//!   the window start (3 s: the window holds the whole manoeuvre, from the first lateral motion
//!   about 1.5 s before the crossing, and 10 s of driving in the new lane after it), shifted within
//!   `event_offset_range` (2-4 s) where the track or a neighbouring event forces it; a change
//!   whose window cannot place it there is not used. At least `min_dwell`
//!   frames follow the event inside the window. An early event makes the label identifiable from
//!   the situation and the recent lateral motion at most steps of the window; with the event 10 s
//!   in, most of a lane-change window is indistinguishable from lane keeping.
//! * **Keeping window.** Holds no event, starts at least `keep_after` frames after the previous
//!   event and ends at least `keep_before` frames before the next one, so neither the end of a
//!   manoeuvre nor the run-up to the next one is labelled as keeping. Keeping windows tile a
//!   vehicle's event-free stretches without overlap.
//! * **Moving.** A window in which the vehicle is ever slower than `min_speed_mps` (5 m/s) is
//!   dropped: a car waiting in a queue has no driving to imitate.
//! * **Finished.** A window must end in the lane its label names (its start lane, one lane left
//!   or one lane right): a second change begun in its last second, too short to count as an
//!   event, would otherwise leave a "left" window ending back in its start lane.

use serde::{Deserialize, Serialize};

use crate::sim::scene::Track;

/// The three driving skills, in the paper's one-hot order.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
#[serde(rename_all = "lowercase")]
pub enum Skill {
    /// Lane change to the left (towards lane 1): label 0, one-hot [1, 0, 0].
    Left = 0,
    /// Lane keeping: label 1, one-hot [0, 1, 0].
    Keep = 1,
    /// Lane change to the right: label 2, one-hot [0, 0, 1].
    Right = 2,
}

/// Number of skills.
pub const SKILLS: usize = 3;

impl Skill {
    /// All skills in label order.
    pub const ALL: [Skill; 3] = [Skill::Left, Skill::Keep, Skill::Right];

    /// Label index (0 left, 1 keep, 2 right).
    pub fn index(self) -> usize {
        self as usize
    }

    /// Skill from a label index.
    pub fn from_index(i: usize) -> Option<Skill> {
        Skill::ALL.get(i).copied()
    }

    /// Lower-case name.
    pub fn name(self) -> &'static str {
        match self {
            Skill::Left => "left",
            Skill::Keep => "keep",
            Skill::Right => "right",
        }
    }
}

/// A lane-change event.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct LaneChange {
    /// First frame in the new lane (absolute).
    pub frame: u32,
    /// Lane before.
    pub from: u8,
    /// Lane after.
    pub to: u8,
}

impl LaneChange {
    /// Left or right.
    pub fn skill(&self) -> Skill {
        if self.to < self.from {
            Skill::Left
        } else {
            Skill::Right
        }
    }
}

/// Parameters of the labelling rules (frames at 10 Hz).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
#[serde(rename_all = "camelCase", deny_unknown_fields, default)]
pub struct LabelRules {
    /// Window length (130 = 13 s).
    pub window: u32,
    /// Frames a new lane must hold to count as a change (10 = 1 s).
    pub min_dwell: u32,
    /// Preferred offset of the event from the window start.
    pub event_offset: u32,
    /// Allowed offsets of the event `[min, max]`.
    pub event_offset_range: [u32; 2],
    /// Gap after an event before a keeping window may start.
    pub keep_after: u32,
    /// Gap between a keeping window's end and the next event.
    pub keep_before: u32,
    /// Windows in which the vehicle is ever slower than this (m/s) are dropped: a car waiting in
    /// a queue has no driving to imitate.
    pub min_speed_mps: f64,
    /// When true (the default), a vehicle's one window ends at the frame its front first reaches
    /// the end of the road, so that the ego drives from the window's start to a fixed destination,
    /// the end of the segment, as in the paper's simulator; false tiles windows anywhere.
    pub to_road_end: bool,
}

impl Default for LabelRules {
    fn default() -> Self {
        LabelRules {
            window: 130,
            min_dwell: 10,
            event_offset: 30,
            event_offset_range: [20, 40],
            keep_after: 30,
            keep_before: 50,
            min_speed_mps: 5.0,
            to_road_end: true,
        }
    }
}

impl LabelRules {
    /// Check the rules are consistent.
    pub fn validate(&self) -> crate::Result<()> {
        let [lo, hi] = self.event_offset_range;
        if self.window < 20
            || self.min_dwell == 0
            || lo > hi
            || hi + self.min_dwell > self.window
            || !(lo..=hi).contains(&self.event_offset)
            || !(self.min_speed_mps.is_finite() && self.min_speed_mps >= 0.0)
        {
            return Err(crate::Error::config(
                "rules",
                format!("are inconsistent: {self:?}"),
            ));
        }
        Ok(())
    }
}

/// Lane-change events of a lane-id sequence starting at `first_frame`.
pub fn lane_changes(lanes: &[u8], first_frame: u32, min_dwell: u32) -> Vec<LaneChange> {
    let mut out = Vec::new();
    let Some(&first) = lanes.first() else {
        return out;
    };
    let mut current = first;
    let dwell = min_dwell.max(1) as usize;
    let mut k = 1;
    while k < lanes.len() {
        if lanes[k] != current {
            let l = lanes[k];
            let holds = k + dwell <= lanes.len() && lanes[k..k + dwell].iter().all(|&x| x == l);
            if holds {
                out.push(LaneChange {
                    frame: first_frame + k as u32,
                    from: current,
                    to: l,
                });
                current = l;
                k += dwell;
                continue;
            }
        }
        k += 1;
    }
    out
}

/// Events of a track from its per-frame lane ids.
pub fn track_changes(track: &Track, rules: &LabelRules) -> Vec<LaneChange> {
    let lanes: Vec<u8> = track.points.iter().map(|p| p.lane).collect();
    lane_changes(&lanes, track.first_frame, rules.min_dwell)
}

/// A labelled window of one vehicle.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct Window {
    /// Vehicle id.
    pub vehicle: u32,
    /// First frame (absolute).
    pub start_frame: u32,
    /// Number of frames.
    pub frames: u32,
    /// The skill shown.
    pub skill: Skill,
    /// The event's frame, for lane-change windows.
    pub event_frame: Option<u32>,
}

/// All labelled windows of a track under `rules`, on a road `road_length_m` long.
pub fn windows(track: &Track, rules: &LabelRules, road_length_m: f64) -> Vec<Window> {
    if rules.to_road_end {
        return destination_window(track, rules, road_length_m)
            .into_iter()
            .collect();
    }
    let events = track_changes(track, rules);
    let (first, last) = (track.first_frame as i64, track.last_frame() as i64);
    let w = rules.window as i64;
    let mut out = Vec::new();
    for (k, e) in events.iter().enumerate() {
        let ef = e.frame as i64;
        // Start must keep the window inside the track and away from the other events.
        let prev = if k > 0 {
            events[k - 1].frame as i64
        } else {
            i64::MIN / 4
        };
        let next = events.get(k + 1).map_or(i64::MAX / 4, |n| n.frame as i64);
        let lo_start = first
            .max(prev + 1)
            .max(ef - rules.event_offset_range[1] as i64);
        let hi_start = (last - w + 1)
            .min(next - w)
            .min(ef - rules.event_offset_range[0] as i64);
        if lo_start > hi_start {
            continue;
        }
        let start = (ef - rules.event_offset as i64).clamp(lo_start, hi_start);
        out.push(Window {
            vehicle: track.id,
            start_frame: start as u32,
            frames: rules.window,
            skill: e.skill(),
            event_frame: Some(e.frame),
        });
    }
    // Keeping windows tile the event-free stretches (a dropped slow window leaves a gap).
    let mut bounds: Vec<(i64, i64)> = Vec::new();
    let mut lo = first;
    for e in &events {
        bounds.push((lo, e.frame as i64 - rules.keep_before as i64));
        lo = e.frame as i64 + rules.keep_after as i64;
    }
    bounds.push((lo, last + 1));
    for (a, b) in bounds {
        let mut s = a;
        while s + w <= b {
            out.push(Window {
                vehicle: track.id,
                start_frame: s as u32,
                frames: rules.window,
                skill: Skill::Keep,
                event_frame: None,
            });
            s += w;
        }
    }
    out.retain(|win| {
        let a = (win.start_frame - track.first_frame) as usize;
        track.points[a..a + win.frames as usize]
            .iter()
            .all(|p| p.speed >= rules.min_speed_mps)
            && ends_in_its_lane(track, win)
    });
    out
}

/// Whether `win` ends in the lane its skill names, counted from the lane it starts in.
fn ends_in_its_lane(track: &Track, win: &Window) -> bool {
    let a = (win.start_frame - track.first_frame) as usize;
    let lane = |k: usize| track.points[k].lane as i32;
    // labels 0, 1, 2 are one lane left, the same lane, one lane right
    lane(a + win.frames as usize - 1) - lane(a) == win.skill.index() as i32 - 1
}

/// The window of `track` that ends at the frame its front first reaches `dest` (m), if the
/// track gets there and the window follows the rules: no event (keeping, with `keep_after`
/// frames since the last event before it), or exactly one, `event_offset_range` frames in and
/// followed by at least `min_dwell` frames inside the window; never slower than `min_speed_mps`.
fn destination_window(track: &Track, rules: &LabelRules, dest: f64) -> Option<Window> {
    let arrive = track
        .points
        .iter()
        .position(|p| p.x + 0.5 * track.length >= dest)?;
    let w = rules.window as usize;
    let a = (arrive + 1).checked_sub(w)?;
    let start = track.first_frame + a as u32;
    let end = start + rules.window; // exclusive
    if track.points[a..a + w]
        .iter()
        .any(|p| p.speed < rules.min_speed_mps)
    {
        return None;
    }
    let events = track_changes(track, rules);
    let inside: Vec<&LaneChange> = events
        .iter()
        .filter(|e| e.frame >= start && e.frame < end)
        .collect();
    let window = |skill, event_frame| Window {
        vehicle: track.id,
        start_frame: start,
        frames: rules.window,
        skill,
        event_frame,
    };
    let found = match inside.as_slice() {
        [] => {
            let recent = events
                .iter()
                .any(|e| e.frame < start && e.frame + rules.keep_after > start);
            (!recent).then(|| window(Skill::Keep, None))
        }
        [e] => {
            let offset = e.frame - start;
            let [lo, hi] = rules.event_offset_range;
            let fits = (lo..=hi).contains(&offset) && offset + rules.min_dwell <= rules.window;
            fits.then(|| window(e.skill(), Some(e.frame)))
        }
        _ => None,
    };
    found.filter(|win| ends_in_its_lane(track, win))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::scene::TrackPoint;
    use crate::sim::vehicle::VehicleClass;

    fn track(lanes: &[u8]) -> Track {
        let points = lanes
            .iter()
            .enumerate()
            .map(|(k, &lane)| TrackPoint {
                x: k as f64,
                y: 0.0,
                speed: 10.0,
                accel: 0.0,
                heading: 0.0,
                steering: 0.0,
                lane,
            })
            .collect();
        Track {
            id: 7,
            class: VehicleClass::Car,
            length: 4.5,
            width: 1.8,
            first_frame: 1000,
            points,
        }
    }

    fn free() -> LabelRules {
        LabelRules {
            to_road_end: false,
            ..Default::default()
        }
    }

    fn seq(parts: &[(u8, usize)]) -> Vec<u8> {
        parts
            .iter()
            .flat_map(|&(l, n)| std::iter::repeat_n(l, n))
            .collect()
    }

    #[test]
    fn flicker_is_not_an_event() {
        // 3 -> 2 for 5 frames -> back to 3: noise; then a real change to 4
        let lanes = seq(&[(3, 50), (2, 5), (3, 40), (4, 30)]);
        let ev = lane_changes(&lanes, 0, 10);
        assert_eq!(
            ev,
            vec![LaneChange {
                frame: 95,
                from: 3,
                to: 4
            }]
        );
        assert_eq!(ev[0].skill(), Skill::Right);
        // a change at the very end that does not hold for 1 s is not an event
        assert!(lane_changes(&seq(&[(3, 50), (2, 9)]), 0, 10).is_empty());
        // boundary flicker during a real change: 3 2 3 2 2 2 ... counts once, at its first frame
        let ev = lane_changes(&seq(&[(3, 20), (2, 1), (3, 1), (2, 30)]), 0, 10);
        assert_eq!(
            ev,
            vec![LaneChange {
                frame: 22,
                from: 3,
                to: 2
            }]
        );
    }

    #[test]
    fn a_window_ends_in_the_lane_its_label_names() {
        // the destination window: a left change 3.4 s in, then a change back begun 0.6 s before
        // the end, too short to be an event; without the rule this was a "left" window
        let rules = LabelRules::default();
        assert!(rules.to_road_end);
        let dest = 129.0 + 2.25;
        let back = track(&seq(&[(6, 34), (5, 90), (6, 6)]));
        assert!(windows(&back, &rules, dest).is_empty());
        let held = track(&seq(&[(6, 34), (5, 96)]));
        let ws = windows(&held, &rules, dest);
        assert_eq!(ws.len(), 1);
        assert_eq!(ws[0].skill, Skill::Left);
        // tiled keeping windows too: one ending mid-flicker is dropped
        let flicker = track(&seq(&[(3, 129), (2, 1), (3, 130)]));
        let ws = windows(&flicker, &free(), 1e9);
        assert!(ws.iter().all(|w| w.start_frame != 1000), "{ws:?}");
        assert!(ws.iter().any(|w| w.start_frame == 1130), "{ws:?}");
    }

    #[test]
    fn windows_follow_the_rules() {
        // 400 frames: a left change at frame 1000+200, nothing else
        let t = track(&seq(&[(3, 200), (2, 200)]));
        let ws = windows(&t, &free(), 1e9);
        let lc: Vec<_> = ws.iter().filter(|w| w.skill != Skill::Keep).collect();
        assert_eq!(lc.len(), 1);
        assert_eq!(lc[0].skill, Skill::Left);
        assert_eq!(lc[0].start_frame, 1170, "event placed 30 frames in");
        let keeps: Vec<_> = ws.iter().filter(|w| w.skill == Skill::Keep).collect();
        // before: frames 1000..1150 leaves room for one window; after: 1230..1400 for one
        assert_eq!(keeps.len(), 2, "{keeps:?}");
        for k in &keeps {
            let (s, e) = (k.start_frame, k.start_frame + k.frames);
            assert!(e <= 1150 || s >= 1230, "{k:?}");
        }
    }

    #[test]
    fn event_near_the_track_start_shifts_the_window() {
        // change after 25 frames: the window must start at the track start (offset 25)
        let t = track(&seq(&[(5, 25), (6, 150)]));
        let ws = windows(&t, &free(), 1e9);
        let lc: Vec<_> = ws.iter().filter(|w| w.skill == Skill::Right).collect();
        assert_eq!(lc.len(), 1);
        assert_eq!(lc[0].start_frame, 1000);
        // change after only 15 frames: no lane-change window fits the offset range
        let t = track(&seq(&[(5, 15), (6, 150)]));
        assert!(windows(&t, &free(), 1e9)
            .iter()
            .all(|w| w.skill == Skill::Keep));
    }

    #[test]
    fn two_close_events_share_no_window() {
        // changes at 150 (3->2) and 230 (2->1): each window must exclude the other event
        let t = track(&seq(&[(3, 150), (2, 80), (1, 200)]));
        let ws: Vec<_> = windows(&t, &free(), 1e9)
            .into_iter()
            .filter(|w| w.skill == Skill::Left)
            .collect();
        for w in &ws {
            let inside = [1150u32, 1230]
                .iter()
                .filter(|&&f| f >= w.start_frame && f < w.start_frame + w.frames)
                .count();
            assert_eq!(inside, 1, "{w:?}");
        }
        assert!(!ws.is_empty());
    }

    #[test]
    fn destination_windows_end_where_the_vehicle_arrives() {
        // the test track moves 1 m per frame from x = 0 at frame 1000 (see `track`)
        let t = track(&seq(&[(3, 200), (2, 200)]));
        let rules = LabelRules::default();
        let front = |k: usize| t.points[k].x + 0.5 * t.length;
        // arrival 30 frames after the change: a left-change window ending at arrival
        let k = 299;
        let ws = windows(&t, &rules, front(k));
        assert_eq!(ws.len(), 1, "{ws:?}");
        assert_eq!(ws[0].skill, Skill::Left);
        assert_eq!(ws[0].start_frame + ws[0].frames - 1, 1000 + k as u32);
        assert_eq!(ws[0].event_frame, Some(1200));
        // arrival long after the change: keeping
        let late = windows(&t, &rules, front(390));
        assert_eq!(late.len(), 1);
        assert_eq!(late[0].skill, Skill::Keep);
        // the change 10 s in: outside the offset range, no window
        assert!(windows(&t, &rules, front(229)).is_empty());
        // never reached
        assert!(windows(&t, &rules, 1e6).is_empty());
    }

    #[test]
    fn windows_with_a_stopped_vehicle_are_dropped() {
        let mut t = track(&seq(&[(3, 200), (2, 200)]));
        assert!(windows(&t, &free(), 1e9)
            .iter()
            .any(|w| w.skill == Skill::Left));
        // the car stands still for a moment during the lane change
        t.points[180].speed = 0.5;
        let ws = windows(&t, &free(), 1e9);
        assert!(ws.iter().all(|w| w.skill == Skill::Keep), "{ws:?}");
        assert!(!ws.is_empty(), "keeping windows elsewhere survive");
    }
}
