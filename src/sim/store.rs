//! The replay store: a scene kept only as replay needs it, compactly. Replayed cars do not react,
//! so replay reads each kept vehicle's position, speed and heading at each frame and nothing
//! else. A [`ReplayScene`] keeps those four, quantised per scene (`value = origin + q * quantum`,
//! 16 bits for position and speed, 8 for heading: 7 bytes a row instead of a [`TrackPoint`]'s 56),
//! and only the rows a caller keeps (a demonstration set keeps the traffic its windows can see,
//! see `data::cut`). The acceleration of a replayed car is its speed's change to the next frame
//! (it drives only the brake-light flag); its steering is 0.

use serde::{Deserialize, Serialize};

use super::road::Road;
use super::scene::{Scene, Track, TrackPoint};
use super::vehicle::{Vehicle, VehicleClass};

/// One quantised quantity of a scene: `value = origin + q * quantum`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Axis {
    /// The value of `q = 0`.
    pub origin: f64,
    /// The step between levels; a value is off by at most half of it.
    pub quantum: f64,
}

impl Axis {
    /// The axis spanning `lo..=hi` in `levels` steps.
    fn fit(lo: f64, hi: f64, levels: u32) -> Axis {
        let (lo, hi) = if lo <= hi { (lo, hi) } else { (0.0, 0.0) };
        Axis {
            origin: lo,
            quantum: ((hi - lo) / levels as f64).max(1e-9),
        }
    }
    fn encode(&self, v: f64, levels: u32) -> u32 {
        (((v - self.origin) / self.quantum).round().max(0.0) as u32).min(levels)
    }
    fn decode(&self, q: u32) -> f64 {
        self.origin + q as f64 * self.quantum
    }
}

/// x, y and speed take 16 bits, heading 8.
const WIDE: u32 = u16::MAX as u32;
const NARROW: u32 = u8::MAX as u32;

/// One vehicle's kept rows over consecutive frames, each `[x, y, speed]` as little-endian `u16`
/// and heading as `u8`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Segment {
    /// Vehicle id.
    pub id: u32,
    /// Vehicle class.
    pub class: VehicleClass,
    /// Length (m).
    pub length: f64,
    /// Width (m).
    pub width: f64,
    /// Frame of the first row.
    pub first_frame: u32,
    rows: Vec<[u8; 7]>,
}

impl Segment {
    /// Last frame covered (inclusive).
    pub fn last_frame(&self) -> u32 {
        self.first_frame + self.rows.len() as u32 - 1
    }
    /// Number of rows.
    pub fn len(&self) -> usize {
        self.rows.len()
    }
    /// Whether it has no rows (never, in a built scene).
    pub fn is_empty(&self) -> bool {
        self.rows.is_empty()
    }
}

/// A scene for replay: the kept rows of its vehicles, quantised; see the module documentation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ReplayScene {
    /// The source scene's name.
    pub name: String,
    /// Seconds per frame.
    pub dt: f64,
    /// The road it was recorded on.
    pub road: Road,
    /// The source scene's first frame (kept rows or not).
    pub first_frame: u32,
    /// The source scene's last frame: replay may run until here.
    pub last_frame: u32,
    /// x, y, speed and heading.
    pub axes: [Axis; 4],
    /// Sorted by (first frame, id); a vehicle with gaps in its kept rows has several.
    segments: Vec<Segment>,
}

impl ReplayScene {
    /// Every finite row of `scene`.
    pub fn whole(scene: &Scene) -> ReplayScene {
        Self::keeping(scene, &mut |_, _, _| true)
    }

    /// The rows of `scene` for which `keep(track, frame, point)` holds (rows with a non-finite
    /// position, speed or heading are never kept: they cannot be replayed). The quanta span every
    /// finite row of the scene, kept or not, so a kept row decodes as it would in
    /// [`whole`](Self::whole).
    pub fn keeping(
        scene: &Scene,
        keep: &mut dyn FnMut(&Track, u32, &TrackPoint) -> bool,
    ) -> ReplayScene {
        let finite = |p: &TrackPoint| {
            p.x.is_finite() && p.y.is_finite() && p.speed.is_finite() && p.heading.is_finite()
        };
        let mut kept: Vec<(usize, u32, usize)> = Vec::new(); // (track, first frame, rows)
        let mut lo = [f64::INFINITY; 4];
        let mut hi = [f64::NEG_INFINITY; 4];
        for (ti, t) in scene.tracks.iter().enumerate() {
            let mut open: Option<(u32, usize)> = None;
            for (k, p) in t.points.iter().enumerate() {
                let f = t.first_frame + k as u32;
                if finite(p) {
                    for (a, v) in [p.x, p.y, p.speed, p.heading].into_iter().enumerate() {
                        lo[a] = lo[a].min(v);
                        hi[a] = hi[a].max(v);
                    }
                }
                if finite(p) && keep(t, f, p) {
                    open = Some(open.map_or((f, 1), |(s, n)| (s, n + 1)));
                } else if let Some((s, n)) = open.take() {
                    kept.push((ti, s, n));
                }
            }
            if let Some((s, n)) = open {
                kept.push((ti, s, n));
            }
        }
        let levels = [WIDE, WIDE, WIDE, NARROW];
        let axes: [Axis; 4] = std::array::from_fn(|a| Axis::fit(lo[a], hi[a], levels[a]));
        let mut segments: Vec<Segment> = kept
            .into_iter()
            .map(|(ti, s, n)| {
                let t = &scene.tracks[ti];
                let k0 = (s - t.first_frame) as usize;
                let rows = t.points[k0..k0 + n]
                    .iter()
                    .map(|p| {
                        let q = |a: usize, v: f64| axes[a].encode(v, levels[a]);
                        let (x, y, v) = (q(0, p.x) as u16, q(1, p.y) as u16, q(2, p.speed) as u16);
                        let [x0, x1] = x.to_le_bytes();
                        let [y0, y1] = y.to_le_bytes();
                        let [v0, v1] = v.to_le_bytes();
                        [x0, x1, y0, y1, v0, v1, q(3, p.heading) as u8]
                    })
                    .collect();
                Segment {
                    id: t.id,
                    class: t.class,
                    length: t.length,
                    width: t.width,
                    first_frame: s,
                    rows,
                }
            })
            .collect();
        segments.sort_by_key(|s| (s.first_frame, s.id));
        ReplayScene {
            name: scene.name.clone(),
            dt: scene.dt,
            road: scene.road.clone(),
            first_frame: scene.first_frame(),
            last_frame: scene.last_frame(),
            axes,
            segments,
        }
    }

    /// Whether the store is one [`keeping`](Self::keeping) can build (finite axes, segments in
    /// order and inside the frames), or what is wrong: for stores read from bytes.
    pub fn check(&self) -> crate::Result<()> {
        self.road.validate().map_err(|e| {
            crate::Error::data(crate::error::DataFault::Malformed, format!("road: {e}"))
        })?;
        if !(self.dt.is_finite() && self.dt > 0.0) || self.first_frame > self.last_frame {
            return Err(crate::Error::data(
                crate::error::DataFault::Malformed,
                format!(
                    "dt {} or frames {}..={} are invalid",
                    self.dt, self.first_frame, self.last_frame
                ),
            ));
        }
        if let Some(a) = self
            .axes
            .iter()
            .position(|a| !(a.origin.is_finite() && a.quantum.is_finite() && a.quantum > 0.0))
        {
            return Err(crate::Error::data(
                crate::error::DataFault::Malformed,
                format!("axis {a} is not finite and positive"),
            ));
        }
        for (k, s) in self.segments.iter().enumerate() {
            let sorted = k == 0 || {
                let p = &self.segments[k - 1];
                (p.first_frame, p.id) <= (s.first_frame, s.id)
            };
            let sized = [s.length, s.width]
                .iter()
                .all(|v| v.is_finite() && *v > 0.0);
            if s.rows.is_empty() || !sorted || !sized {
                return Err(crate::Error::data(
                    crate::error::DataFault::Malformed,
                    format!("segment {k} is empty, out of order or of invalid size"),
                ));
            }
            let last = u64::from(s.first_frame) + s.rows.len() as u64 - 1;
            if s.first_frame < self.first_frame || last > u64::from(self.last_frame) {
                return Err(crate::Error::data(
                    crate::error::DataFault::Malformed,
                    format!("segment {k} lies outside the frames"),
                ));
            }
        }
        Ok(())
    }

    /// The kept segments.
    pub fn segments(&self) -> &[Segment] {
        &self.segments
    }

    /// Kept rows.
    pub fn rows(&self) -> usize {
        self.segments.iter().map(Segment::len).sum()
    }

    /// Bytes on the heap (a lower bound, without allocator overhead).
    pub fn heap_bytes(&self) -> usize {
        use std::mem::size_of;
        size_of::<Self>()
            + self.name.len()
            + self
                .segments
                .iter()
                .map(|s| size_of::<Segment>() + 7 * s.rows.len())
                .sum::<usize>()
    }

    /// The worst-case error of the kept x, y, speed and heading (half a quantum each).
    pub fn max_error(&self) -> [f64; 4] {
        self.axes.map(|a| 0.5 * a.quantum)
    }

    /// Axis `a` (x, y or speed) of row `r`, whose 16 bits start at byte `2a`.
    fn wide(&self, r: &[u8; 7], a: usize) -> f64 {
        self.axes[a].decode(u16::from_le_bytes([r[2 * a], r[2 * a + 1]]).into())
    }

    /// Segment `s`'s row `k` as a vehicle.
    fn vehicle(&self, s: &Segment, k: usize) -> Vehicle {
        let r = &s.rows[k];
        let speed = self.wide(r, 2);
        let accel = s
            .rows
            .get(k + 1)
            .map_or(0.0, |n| (self.wide(n, 2) - speed) / self.dt);
        Vehicle {
            id: s.id,
            x: self.wide(r, 0),
            y: self.wide(r, 1),
            heading: self.axes[3].decode(r[6].into()),
            speed,
            accel,
            steering: 0.0,
            length: s.length,
            width: s.width,
            class: s.class,
        }
    }

    /// The kept vehicles at `frame`, in segment order.
    pub fn vehicles_at(&self, frame: u32) -> impl Iterator<Item = Vehicle> + '_ {
        // Segments are sorted by first frame: stop at the first one that starts later.
        self.segments
            .iter()
            .take_while(move |s| s.first_frame <= frame)
            .filter(move |s| s.last_frame() >= frame)
            .map(move |s| self.vehicle(s, (frame - s.first_frame) as usize))
    }

    /// Back to a scene (the kept rows, decoded; one track per segment), e.g. to write it as an
    /// NGSIM file.
    pub fn to_scene(&self) -> Scene {
        let tracks = self
            .segments
            .iter()
            .map(|s| Track {
                id: s.id,
                class: s.class,
                length: s.length,
                width: s.width,
                first_frame: s.first_frame,
                points: (0..s.len())
                    .map(|k| {
                        let v = self.vehicle(s, k);
                        TrackPoint {
                            x: v.x,
                            y: v.y,
                            speed: v.speed,
                            accel: v.accel,
                            heading: v.heading,
                            steering: 0.0,
                            lane: self.road.lane_at(v.y),
                        }
                    })
                    .collect(),
            })
            .collect();
        Scene::new(self.name.clone(), self.dt, self.road.clone(), false, tracks)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::record::record_reactive;
    use crate::sim::{SimConfig, SimRng};
    use rand::SeedableRng;

    fn scene() -> Scene {
        let config = SimConfig {
            density: 40.0,
            ..SimConfig::default()
        };
        record_reactive(&config, 150, &mut SimRng::seed_from_u64(4))
    }

    #[test]
    fn every_kept_row_comes_back_within_half_a_quantum() {
        let s = scene();
        let r = ReplayScene::whole(&s);
        assert_eq!(r.rows(), s.rows());
        assert_eq!(
            (r.first_frame, r.last_frame),
            (s.first_frame(), s.last_frame())
        );
        let err = r.max_error();
        assert!(
            err[0] < 0.01 && err[1] < 0.001 && err[2] < 0.001 && err[3] < 0.01,
            "{err:?}"
        );
        for f in [s.first_frame(), 70, s.last_frame()] {
            let mut n = 0;
            for v in r.vehicles_at(f) {
                let p = s.track(v.id).unwrap().at(f).unwrap();
                for (a, (got, want)) in [
                    (v.x, p.x),
                    (v.y, p.y),
                    (v.speed, p.speed),
                    (v.heading, p.heading),
                ]
                .into_iter()
                .enumerate()
                {
                    assert!(
                        (got - want).abs() <= err[a] * (1.0 + 1e-9),
                        "axis {a}: {got} vs {want}"
                    );
                }
                n += 1;
            }
            assert_eq!(n, s.active_at(f).count(), "frame {f}");
        }
        // 7 bytes a row against a track point's 56
        assert!(r.heap_bytes() * 6 < s.rows() * std::mem::size_of::<TrackPoint>());
    }

    #[test]
    fn dropped_rows_split_a_track_and_frames_stay_the_scenes() {
        let s = scene();
        // keep frames outside 40..60 of every second vehicle, all of the others
        let r = ReplayScene::keeping(&s, &mut |t, f, _| t.id % 2 == 0 || !(40..60).contains(&f));
        for f in [39, 45, 60] {
            let ids: Vec<u32> = r.vehicles_at(f).map(|v| v.id).collect();
            let want: Vec<u32> = s
                .active_at(f)
                .map(|k| s.tracks[k].id)
                .filter(|id| id % 2 == 0 || !(40..60).contains(&f))
                .collect();
            let (mut a, mut b) = (ids.clone(), want);
            a.sort();
            b.sort();
            assert_eq!(a, b, "frame {f}");
        }
        assert!(r.segments().len() > s.tracks.len());
        assert_eq!(r.last_frame, s.last_frame());
        // and back to a scene with the same rows
        let back = r.to_scene();
        assert_eq!(back.rows(), r.rows());
    }

    #[test]
    fn non_finite_rows_are_not_kept() {
        let mut s = scene();
        s.tracks[0].points[3].x = f64::NAN;
        s.tracks[1].points[0].heading = f64::INFINITY;
        let r = ReplayScene::whole(&s);
        assert_eq!(r.rows(), s.rows() - 2);
        assert!(r
            .axes
            .iter()
            .all(|a| a.origin.is_finite() && a.quantum.is_finite()));
    }
}
