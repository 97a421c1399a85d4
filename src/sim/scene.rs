//! Scenes: trajectory tables of every vehicle over frames (metres, seconds, radians, 10 Hz).
//!
//! A scene is what the replay traffic model plays back and what demonstrations are cut from.
//! Positions are vehicle centres; `x` runs along the road and `y` across it (see `sim::road`).
//! Rows of a track are consecutive frames, with no gaps.

use serde::{Deserialize, Serialize};

use super::road::Road;
use super::vehicle::{Vehicle, VehicleClass};

/// One vehicle at one frame.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrackPoint {
    /// Centre along the road (m).
    pub x: f64,
    /// Centre across the road (m).
    pub y: f64,
    /// Speed (m/s).
    pub speed: f64,
    /// Longitudinal acceleration applied from this frame to the next (m/s^2).
    pub accel: f64,
    /// Heading relative to the road (rad).
    pub heading: f64,
    /// Steering angle applied from this frame to the next (rad); recorded or inferred.
    pub steering: f64,
    /// Lane (1 leftmost .. 7 on-ramp).
    pub lane: u8,
}

/// One vehicle's trajectory over consecutive frames.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Track {
    /// Vehicle id.
    pub id: u32,
    /// Vehicle class.
    pub class: VehicleClass,
    /// Length (m).
    pub length: f64,
    /// Width (m).
    pub width: f64,
    /// Frame of `points[0]`.
    pub first_frame: u32,
    /// One point per frame from `first_frame`.
    pub points: Vec<TrackPoint>,
}

impl Track {
    /// Last frame covered (inclusive).
    pub fn last_frame(&self) -> u32 {
        self.first_frame + self.points.len() as u32 - 1
    }

    /// The point at absolute `frame`, if covered.
    pub fn at(&self, frame: u32) -> Option<&TrackPoint> {
        frame
            .checked_sub(self.first_frame)
            .and_then(|k| self.points.get(k as usize))
    }

    /// The vehicle state at `frame`, if covered.
    pub fn vehicle_at(&self, frame: u32) -> Option<Vehicle> {
        self.at(frame).map(|p| Vehicle {
            id: self.id,
            x: p.x,
            y: p.y,
            heading: p.heading,
            speed: p.speed,
            accel: p.accel,
            steering: p.steering,
            length: self.length,
            width: self.width,
            class: self.class,
        })
    }
}

/// A trajectory table: all vehicles over a range of frames.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Scene {
    /// Human-readable name (file name or generator description).
    pub name: String,
    /// Seconds per frame (0.1 for NGSIM).
    pub dt: f64,
    /// Geometry of the road the scene was recorded on.
    pub road: Road,
    /// Whether `accel` / `steering` are the exact actions that produced the tracks (synthetic
    /// scenes) rather than inferred from positions.
    pub actions_recorded: bool,
    /// Tracks sorted by (first_frame, id).
    pub tracks: Vec<Track>,
}

impl Scene {
    /// A scene from tracks (sorted here).
    pub fn new(
        name: impl Into<String>,
        dt: f64,
        road: Road,
        actions_recorded: bool,
        mut tracks: Vec<Track>,
    ) -> Self {
        tracks.sort_by_key(|t| (t.first_frame, t.id));
        // Recording grows the point vectors by doubling; a kept scene holds no spare capacity.
        for t in &mut tracks {
            t.points.shrink_to_fit();
        }
        tracks.shrink_to_fit();
        Scene {
            name: name.into(),
            dt,
            road,
            actions_recorded,
            tracks,
        }
    }

    /// First frame of any track.
    pub fn first_frame(&self) -> u32 {
        self.tracks.iter().map(|t| t.first_frame).min().unwrap_or(0)
    }

    /// Last frame of any track.
    pub fn last_frame(&self) -> u32 {
        self.tracks
            .iter()
            .map(|t| t.last_frame())
            .max()
            .unwrap_or(0)
    }

    /// Total number of rows.
    pub fn rows(&self) -> usize {
        self.tracks.iter().map(|t| t.points.len()).sum()
    }

    /// Track of vehicle `id`.
    pub fn track(&self, id: u32) -> Option<&Track> {
        self.tracks.iter().find(|t| t.id == id)
    }

    /// The scene cut to frames `lo..=hi`: tracks outside dropped, the others shortened; frame
    /// numbers stay as they were.
    pub fn trimmed(&self, lo: u32, hi: u32) -> Scene {
        let tracks = self
            .tracks
            .iter()
            .filter(|t| t.first_frame <= hi && t.last_frame() >= lo)
            .map(|t| {
                let a = lo.saturating_sub(t.first_frame) as usize;
                let b = (hi.min(t.last_frame()) - t.first_frame) as usize;
                Track {
                    id: t.id,
                    class: t.class,
                    length: t.length,
                    width: t.width,
                    first_frame: t.first_frame.max(lo),
                    points: t.points[a..=b].to_vec(),
                }
            })
            .collect();
        Scene::new(
            self.name.clone(),
            self.dt,
            self.road.clone(),
            self.actions_recorded,
            tracks,
        )
    }

    /// Indices of the tracks present at `frame`.
    pub fn active_at(&self, frame: u32) -> impl Iterator<Item = usize> + '_ {
        // Tracks are sorted by first frame: stop at the first one that starts later.
        self.tracks
            .iter()
            .enumerate()
            .take_while(move |(_, t)| t.first_frame <= frame)
            .filter(move |(_, t)| t.last_frame() >= frame)
            .map(|(k, _)| k)
    }
}
