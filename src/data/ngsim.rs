//! NGSIM trajectory files: reading both public forms and writing the CSV form.
//!
//! * The original `.txt`: whitespace-separated, 18 columns, no header: Vehicle ID, Frame ID,
//!   Total Frames, Global Time, Local X, Local Y, Global X, Global Y, Length, Width, Class,
//!   Velocity, Acceleration, Lane, Preceding, Following, Spacing, Headway.
//! * The CSV with a header (`Vehicle_ID, Frame_ID, ..., Local_X, Local_Y, ..., v_length,
//!   v_Width, v_Class, v_Vel, v_Acc, Lane_ID, ..., Location`): header names match
//!   case-insensitively, extra columns are ignored.
//!
//! NGSIM units are feet, ft/s and ft/s^2, with positions at the vehicle's front centre; Local_Y
//! runs along the road and Local_X across it. Loading converts to metres and vehicle centres
//! (x = Local_Y - length / 2, y = Local_X), smooths positions with a forward rolling mean (15 frames
//! by default, as the I-80 replay simulator did), drops vehicles with too few rows, and derives
//! speed, heading and the actions `[acceleration, steering]` by inverse dynamics of the bicycle
//! model (`data::inverse`).

use std::collections::{BTreeMap, BTreeSet};

use serde::{Deserialize, Serialize};

use super::cut::{from_scene_or_reason, Cut};
use super::demo::DemoSet;
use super::inverse::{forward_mean, infer_track};
use super::label::LabelRules;
use crate::error::{DataFault, Error, Result};
use crate::sim::road::Road;
use crate::sim::scene::{Scene, Track};
use crate::sim::vehicle::VehicleClass;

/// Metres per foot.
pub const FT: f64 = 0.3048;

/// How demonstrations are cut from NGSIM text: the loader's options (location, smoothing, the
/// shortest track kept, the road), the share of each file's time held out for validation and
/// testing, and the labelling rules. `DemoSet.fromNgsim` takes it in JS; a benchmark folder
/// built from NGSIM files (`data::benchmark`) records it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
#[serde(
    rename = "NgsimRecipe",
    rename_all = "camelCase",
    deny_unknown_fields,
    default
)]
pub struct NgsimRecipe {
    /// The `Location` to keep when a CSV holds several (case-insensitive, e.g. "i-80").
    pub location: Option<String>,
    /// Width of the forward rolling mean over positions (frames); 1 disables smoothing.
    pub smoothing_frames: usize,
    /// Vehicles with fewer rows are dropped.
    pub min_rows: usize,
    /// Road geometry of the scene (I-80: about 500 m with the on-ramp ending near 210 m).
    pub road: Road,
    /// Share of each file's time (before the test share) held out for validation.
    pub validation_share: f64,
    /// Share of each file's time (at its end) held out for testing.
    pub test_share: f64,
    /// Labelling rules.
    pub rules: LabelRules,
    /// Name of the set.
    pub name: String,
}

impl Default for NgsimRecipe {
    fn default() -> Self {
        NgsimRecipe {
            location: None,
            smoothing_frames: 15,
            min_rows: 30,
            road: i80_road(),
            validation_share: 1.0 / 6.0,
            test_share: 1.0 / 3.0,
            rules: LabelRules::default(),
            name: "ngsim".into(),
        }
    }
}

impl NgsimRecipe {
    /// The labelled demonstrations of one file's `text` (one scene called `scene`), its time
    /// split into train, validation and test.
    ///
    /// # Errors
    /// [`Error::Config`] for an invalid recipe, [`Error::Data`] for text that does not parse or
    /// gives no demonstration (saying why).
    pub fn demos(&self, text: &str, scene: &str) -> Result<DemoSet> {
        self.demos_or_reason(text, scene)?
            .map_err(|why| Error::data(DataFault::Empty, why))
    }

    /// [`NgsimRecipe::demos`], a file without demonstrations being `Ok(Err(why))` (the other
    /// errors as there).
    pub fn demos_or_reason(&self, text: &str, scene: &str) -> Result<Cut> {
        let scene = read_ngsim(text, scene, self)?;
        from_scene_or_reason(scene, &self.rules, self.validation_share, self.test_share)
    }
}

/// The I-80 study area: six lanes plus the Powell Street on-ramp, about 503 m long.
pub fn i80_road() -> Road {
    Road {
        lane_width_m: 3.7,
        length_m: 503.0,
        ramp_end_m: 213.0,
    }
}

/// One parsed row, in NGSIM units, with its line number in the file.
#[derive(Clone, Debug, PartialEq)]
struct Row {
    line: u64,
    vehicle: u32,
    frame: u32,
    local_x: f64,
    local_y: f64,
    length: f64,
    width: f64,
    class: i64,
    lane: u8,
    location: Option<String>,
}

fn data_err(line: u64, msg: impl std::fmt::Display) -> Error {
    Error::data(DataFault::Malformed, format!("line {line}: {msg}"))
}

fn num(field: &str, line: u64, col: usize, name: &str) -> Result<f64> {
    let v: f64 = field.trim().parse().map_err(|_| {
        data_err(
            line,
            format!("column {col} ({name}): `{field}` is not a number"),
        )
    })?;
    if !v.is_finite() {
        return Err(data_err(
            line,
            format!("column {col} ({name}): `{field}` is not finite"),
        ));
    }
    Ok(v)
}

fn int(field: &str, line: u64, col: usize, name: &str, max: f64) -> Result<f64> {
    let v = num(field, line, col, name)?;
    if v.fract() != 0.0 || v < 0.0 || v > max {
        return Err(data_err(
            line,
            format!("column {col} ({name}): `{field}` is not an integer in 0..={max}"),
        ));
    }
    Ok(v)
}

/// Column indices (0-based) of the fields the loader needs.
struct Columns {
    vehicle: usize,
    frame: usize,
    local_x: usize,
    local_y: usize,
    length: usize,
    width: usize,
    class: usize,
    lane: usize,
    location: Option<usize>,
}

const TXT_COLUMNS: usize = 18;

impl Columns {
    fn txt() -> Self {
        Columns {
            vehicle: 0,
            frame: 1,
            local_x: 4,
            local_y: 5,
            length: 8,
            width: 9,
            class: 10,
            lane: 13,
            location: None,
        }
    }

    fn from_header(header: &csv::StringRecord) -> Result<Self> {
        let find = |names: &[&str]| {
            header
                .iter()
                .position(|h| names.iter().any(|n| h.trim().eq_ignore_ascii_case(n)))
        };
        let need = |names: &[&str]| {
            find(names).ok_or_else(|| {
                Error::data(
                    DataFault::Missing,
                    format!("line 1: missing column `{}` in the header", names[0]),
                )
            })
        };
        Ok(Columns {
            vehicle: need(&["Vehicle_ID"])?,
            frame: need(&["Frame_ID"])?,
            local_x: need(&["Local_X"])?,
            local_y: need(&["Local_Y"])?,
            length: need(&["v_length", "v_Length"])?,
            width: need(&["v_Width"])?,
            class: need(&["v_Class"])?,
            lane: need(&["Lane_ID"])?,
            location: find(&["Location"]),
        })
    }

    fn parse(&self, fields: &[&str], line: u64) -> Result<Row> {
        let f = |i: usize| fields.get(i).copied().unwrap_or("");
        let c = |i: usize| i + 1;
        let lane = int(f(self.lane), line, c(self.lane), "lane", 255.0)? as u8;
        if !(1..=7).contains(&lane) {
            return Err(data_err(
                line,
                format!("column {} (lane): lane {lane} is not 1..=7", c(self.lane)),
            ));
        }
        let length = num(f(self.length), line, c(self.length), "length")?;
        let width = num(f(self.width), line, c(self.width), "width")?;
        if length <= 0.0 || width <= 0.0 {
            return Err(data_err(line, "vehicle length and width must be positive"));
        }
        Ok(Row {
            line,
            vehicle: int(
                f(self.vehicle),
                line,
                c(self.vehicle),
                "vehicle id",
                u32::MAX as f64,
            )? as u32,
            frame: int(
                f(self.frame),
                line,
                c(self.frame),
                "frame id",
                u32::MAX as f64,
            )? as u32,
            local_x: num(f(self.local_x), line, c(self.local_x), "Local_X")?,
            local_y: num(f(self.local_y), line, c(self.local_y), "Local_Y")?,
            length,
            width,
            class: num(f(self.class), line, c(self.class), "class")? as i64,
            lane,
            location: self.location.map(|i| f(i).trim().to_string()),
        })
    }
}

/// Parse the rows of a file in either form.
fn parse_rows(text: &str) -> Result<Vec<Row>> {
    let first = text
        .lines()
        .find(|l| !l.trim().is_empty())
        .ok_or_else(|| Error::data(DataFault::Empty, "the file is empty"))?;
    let mut rows = Vec::new();
    if first.to_ascii_lowercase().contains("vehicle_id") {
        let mut rdr = csv::ReaderBuilder::new()
            .has_headers(true)
            .trim(csv::Trim::All)
            .from_reader(text.as_bytes());
        let header = rdr
            .headers()
            .map_err(|e| Error::data(DataFault::Malformed, format!("line 1: {e}")))?
            .clone();
        let cols = Columns::from_header(&header)?;
        for rec in rdr.records() {
            let rec = rec.map_err(|e| {
                let line = e.position().map_or(0, |p| p.line());
                data_err(line, format!("malformed row: {e}"))
            })?;
            let line = rec.position().map_or(0, |p| p.line());
            if rec.len() != header.len() {
                return Err(data_err(
                    line,
                    format!("expected {} fields, found {}", header.len(), rec.len()),
                ));
            }
            let fields: Vec<&str> = rec.iter().collect();
            rows.push(cols.parse(&fields, line)?);
        }
    } else {
        let cols = Columns::txt();
        for (k, l) in text.lines().enumerate() {
            let line = k as u64 + 1;
            if l.trim().is_empty() {
                continue;
            }
            let fields: Vec<&str> = l.split_whitespace().collect();
            if fields.len() != TXT_COLUMNS {
                return Err(data_err(
                    line,
                    format!(
                        "expected {TXT_COLUMNS} whitespace-separated columns, found {}",
                        fields.len()
                    ),
                ));
            }
            rows.push(cols.parse(&fields, line)?);
        }
    }
    if rows.is_empty() {
        return Err(Error::data(DataFault::Empty, "the file has no data rows"));
    }
    Ok(rows)
}

/// Distinct `Location` values of a CSV, in file order of first appearance sorted.
fn locations(rows: &[Row]) -> BTreeSet<String> {
    rows.iter().filter_map(|r| r.location.clone()).collect()
}

/// Read an NGSIM file (either form) into a cleaned scene named `name`.
///
/// # Errors
/// [`Error::Data`] naming the line: `Malformed` for a row or header that does not parse,
/// `Missing` for a column or location the file lacks, `Empty` for a file without data rows,
/// `Unsupported` for several locations and none chosen; [`Error::Config`] for a bad recipe.
pub fn read_ngsim(text: &str, name: &str, opts: &NgsimRecipe) -> Result<Scene> {
    if opts.smoothing_frames == 0 || opts.smoothing_frames > 1000 {
        return Err(Error::config(
            "smoothingFrames",
            format!("must be in 1..=1000, got {}", opts.smoothing_frames),
        ));
    }
    opts.road.validate()?;
    let mut rows = parse_rows(text)?;
    let locs = locations(&rows);
    match &opts.location {
        Some(want) => {
            rows.retain(|r| {
                r.location
                    .as_deref()
                    .is_none_or(|l| l.eq_ignore_ascii_case(want))
            });
            if rows.is_empty() {
                let list: Vec<_> = locs.into_iter().collect();
                return Err(Error::data(
                    DataFault::Missing,
                    format!(
                        "location `{want}` is not in the file; it holds: {}",
                        list.join(", ")
                    ),
                ));
            }
        }
        None if locs.len() > 1 => {
            let list: Vec<_> = locs.into_iter().collect();
            return Err(Error::data(
                DataFault::Unsupported,
                format!(
                    "the file holds several locations ({}); choose one with --location",
                    list.join(", ")
                ),
            ));
        }
        None => {}
    }
    let mut by_vehicle: BTreeMap<u32, Vec<Row>> = BTreeMap::new();
    for r in rows {
        by_vehicle.entry(r.vehicle).or_default().push(r);
    }
    let mut tracks = Vec::new();
    for (id, mut rs) in by_vehicle {
        rs.sort_by_key(|r| (r.frame, r.line));
        for pair in rs.windows(2) {
            let (a, b) = (&pair[0], &pair[1]);
            if b.frame == a.frame {
                return Err(data_err(
                    b.line,
                    format!(
                        "duplicate row for vehicle {id} at frame {} (first on line {})",
                        b.frame, a.line
                    ),
                ));
            }
            if b.frame != a.frame + 1 {
                return Err(data_err(
                    b.line,
                    format!(
                        "frame gap for vehicle {id}: frame {} follows frame {} (line {})",
                        b.frame, a.frame, a.line
                    ),
                ));
            }
        }
        if rs.len() < opts.min_rows {
            continue;
        }
        let length = rs[0].length * FT;
        let width = rs[0].width * FT;
        let xs: Vec<f64> = rs.iter().map(|r| r.local_y * FT - 0.5 * length).collect();
        let ys: Vec<f64> = rs.iter().map(|r| r.local_x * FT).collect();
        let xs = forward_mean(&xs, opts.smoothing_frames);
        let ys = forward_mean(&ys, opts.smoothing_frames);
        let lanes: Vec<u8> = rs.iter().map(|r| r.lane).collect();
        let points = infer_track(&xs, &ys, &lanes, length, crate::sim::DT);
        tracks.push(Track {
            id,
            class: VehicleClass::from_code(rs[0].class),
            length,
            width,
            first_frame: rs[0].frame,
            points,
        });
    }
    if tracks.is_empty() {
        return Err(Error::data(
            DataFault::Empty,
            format!("no vehicle has at least {} rows", opts.min_rows),
        ));
    }
    Ok(Scene::new(
        name,
        crate::sim::DT,
        opts.road.clone(),
        false,
        tracks,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::data::ngsim_csv::write_csv;

    /// Rows of vehicle `id` in NGSIM units: `n` frames from `frame0`, 40 ft/s along the road.
    fn rows(id: u32, frame0: u32, n: u32, lane_of: impl Fn(u32) -> u8) -> Vec<[String; 18]> {
        (0..n)
            .map(|k| {
                let f = frame0 + k;
                let lane = lane_of(k);
                let local_x = (lane as f64 - 0.5) * 12.139; // 3.7 m lanes in feet
                let local_y = 100.0 + 4.0 * k as f64;
                [
                    id.to_string(),
                    f.to_string(),
                    n.to_string(),
                    (f as u64 * 100).to_string(),
                    format!("{local_x:.3}"),
                    format!("{local_y:.3}"),
                    "0".into(),
                    "0".into(),
                    "15.0".into(),
                    "6.0".into(),
                    "2".into(),
                    "40.0".into(),
                    "0.0".into(),
                    lane.to_string(),
                    "0".into(),
                    "0".into(),
                    "0".into(),
                    "0".into(),
                ]
            })
            .collect()
    }

    fn txt(rs: &[[String; 18]]) -> String {
        rs.iter()
            .map(|r| r.join("  "))
            .collect::<Vec<_>>()
            .join("\n")
    }

    const HEADER: &str = "Vehicle_ID,Frame_ID,Total_Frames,Global_Time,Local_X,Local_Y,Global_X,Global_Y,v_Length,v_Width,v_Class,v_Vel,v_Acc,Lane_ID,Preceding,Following,Space_Headway,Time_Headway";

    fn csv(rs: &[[String; 18]], location: Option<&dyn Fn(usize) -> String>) -> String {
        let mut s = String::from(HEADER);
        if location.is_some() {
            s.push_str(",Location");
        }
        s.push('\n');
        for (k, r) in rs.iter().enumerate() {
            s.push_str(&r.join(","));
            if let Some(l) = location {
                s.push(',');
                s.push_str(&l(k));
            }
            s.push('\n');
        }
        s
    }

    fn raw() -> NgsimRecipe {
        NgsimRecipe {
            smoothing_frames: 1,
            min_rows: 5,
            ..Default::default()
        }
    }

    #[test]
    fn both_forms_convert_units_and_axes() {
        let rs = rows(3, 10, 40, |_| 2);
        let a = read_ngsim(&txt(&rs), "t", &raw()).unwrap();
        let b = read_ngsim(&csv(&rs, None), "c", &raw()).unwrap();
        assert_eq!(a.tracks, b.tracks);
        let t = &a.tracks[0];
        assert_eq!((t.id, t.first_frame, t.points.len()), (3, 10, 40));
        assert!((t.length - 15.0 * FT).abs() < 1e-12 && (t.width - 6.0 * FT).abs() < 1e-12);
        let p = t.points[0];
        // front centre at Local_Y = 100 ft -> centre 100 ft - 7.5 ft along the road
        assert!((p.x - (100.0 - 7.5) * FT).abs() < 1e-9, "x {}", p.x);
        assert!((p.y - 1.5 * 12.139 * FT).abs() < 1e-3, "y {}", p.y);
        assert!((p.speed - 40.0 * FT).abs() < 1e-6, "speed {}", p.speed);
        assert!(p.heading.abs() < 1e-9 && p.steering.abs() < 1e-9);
        assert_eq!(p.lane, 2);
    }

    #[test]
    fn csv_header_is_case_insensitive_and_extra_columns_ignored() {
        let rs = rows(3, 10, 20, |_| 2);
        let text = csv(&rs, Some(&|_| "i-80".to_string()))
            .replace("Vehicle_ID", "VEHICLE_id")
            .replace("v_Length", "v_length");
        let s = read_ngsim(&text, "c", &raw()).unwrap();
        assert_eq!(s.tracks.len(), 1);
    }

    #[test]
    fn several_locations_need_a_choice() {
        let mut rs = rows(1, 0, 20, |_| 2);
        rs.extend(rows(2, 0, 20, |_| 3));
        let text = csv(
            &rs,
            Some(&|k| {
                if k < 20 {
                    "us-101".into()
                } else {
                    "i-80".into()
                }
            }),
        );
        let e = read_ngsim(&text, "c", &raw()).unwrap_err().to_string();
        assert!(
            e.contains("several locations") && e.contains("i-80") && e.contains("us-101"),
            "{e}"
        );
        let s = read_ngsim(
            &text,
            "c",
            &NgsimRecipe {
                location: Some("I-80".into()),
                ..raw()
            },
        )
        .unwrap();
        assert_eq!(s.tracks.iter().map(|t| t.id).collect::<Vec<_>>(), vec![2]);
        let e = read_ngsim(
            &text,
            "c",
            &NgsimRecipe {
                location: Some("lankershim".into()),
                ..raw()
            },
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("`lankershim` is not in the file") && e.contains("us-101"),
            "{e}"
        );
    }

    #[test]
    fn errors_name_line_and_column() {
        let rs = rows(1, 0, 20, |_| 2);
        let mut bad = rs.clone();
        bad[4][4] = "abc".into();
        let e = read_ngsim(&txt(&bad), "t", &raw()).unwrap_err().to_string();
        assert_eq!(e, "line 5: column 5 (Local_X): `abc` is not a number");
        let e = read_ngsim(&csv(&bad, None), "c", &raw())
            .unwrap_err()
            .to_string();
        assert_eq!(
            e, "line 6: column 5 (Local_X): `abc` is not a number",
            "header is line 1"
        );
        // wrong number of columns
        let mut t = txt(&rs);
        t.push_str("\n1 2 3");
        let e = read_ngsim(&t, "t", &raw()).unwrap_err().to_string();
        assert!(e.starts_with("line 21: expected 18"), "{e}");
        let c = csv(&rs, None) + "1,2,3\n";
        let e = read_ngsim(&c, "c", &raw()).unwrap_err().to_string();
        assert!(e.starts_with("line 22:"), "{e}");
        // missing column
        let c = csv(&rs, None).replacen("Lane_ID", "Lane", 1);
        let e = read_ngsim(&c, "c", &raw()).unwrap_err().to_string();
        assert!(e.contains("missing column `Lane_ID`"), "{e}");
        // frame gap and duplicate
        let mut gap = rs.clone();
        gap.remove(7);
        let e = read_ngsim(&txt(&gap), "t", &raw()).unwrap_err().to_string();
        assert!(
            e.starts_with("line 8: frame gap for vehicle 1: frame 8 follows frame 6"),
            "{e}"
        );
        let mut dup = rs.clone();
        dup.insert(3, rs[3].clone());
        let e = read_ngsim(&txt(&dup), "t", &raw()).unwrap_err().to_string();
        assert!(
            e.starts_with("line 5: duplicate row for vehicle 1 at frame 3 (first on line 4)"),
            "{e}"
        );
        // infinite value, bad lane, empty
        let mut inf = rs.clone();
        inf[2][5] = "inf".into();
        assert!(read_ngsim(&txt(&inf), "t", &raw())
            .unwrap_err()
            .to_string()
            .starts_with("line 3: column 6"));
        let mut lane = rs.clone();
        lane[0][13] = "9".into();
        assert!(read_ngsim(&txt(&lane), "t", &raw())
            .unwrap_err()
            .to_string()
            .contains("lane 9 is not 1..=7"));
        assert!(read_ngsim("", "t", &raw()).is_err());
    }

    #[test]
    fn written_csv_reads_back() {
        let mut rs = rows(1, 0, 60, |k| if k < 30 { 2 } else { 3 });
        rs.extend(rows(5, 20, 40, |_| 4));
        let s = read_ngsim(&txt(&rs), "t", &raw()).unwrap();
        let text = write_csv(&s, "synthetic");
        let back = read_ngsim(&text, "back", &raw()).unwrap();
        assert_eq!(back.tracks.len(), 2);
        for (a, b) in s.tracks.iter().zip(&back.tracks) {
            assert_eq!(
                (a.id, a.first_frame, a.points.len()),
                (b.id, b.first_frame, b.points.len())
            );
            for (p, q) in a.points.iter().zip(&b.points) {
                assert!((p.x - q.x).abs() < 1e-3 && (p.y - q.y).abs() < 1e-3 && p.lane == q.lane);
            }
        }
    }

    #[test]
    fn short_tracks_are_dropped() {
        let short = rows(1, 0, 10, |_| 2);
        assert!(read_ngsim(&txt(&short), "t", &NgsimRecipe::default())
            .unwrap_err()
            .to_string()
            .contains("at least 30 rows"));
    }
}
