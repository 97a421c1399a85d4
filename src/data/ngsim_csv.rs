//! Writing a scene as an NGSIM trajectory file (the CSV form, in feet), which `ngsim` reads back:
//! how the synthetic scenes are exported for other tools and for the tests of the reader.

use std::fmt::Write as _;

use super::ngsim::FT;
use crate::sim::scene::{Scene, Track};

/// Header of the CSV form written by `write_csv`.
pub const CSV_HEADER: &str = "Vehicle_ID,Frame_ID,Total_Frames,Global_Time,Local_X,Local_Y,Global_X,Global_Y,v_length,v_Width,v_Class,v_Vel,v_Acc,Lane_ID,Preceding,Following,Space_Headway,Time_Headway,Location";

/// Write a scene in the NGSIM CSV form (feet, front-centre positions), one row per vehicle and
/// frame, ordered by vehicle then frame.
pub fn write_csv(scene: &Scene, location: &str) -> String {
    let mut out = String::with_capacity(scene.rows() * 120);
    out.push_str(CSV_HEADER);
    out.push('\n');
    let mut tracks: Vec<&Track> = scene.tracks.iter().collect();
    tracks.sort_by_key(|t| t.id);
    for t in tracks {
        let total = t.points.len();
        for (k, p) in t.points.iter().enumerate() {
            let frame = t.first_frame + k as u32;
            let _ = writeln!(
                out,
                "{},{},{},{},{:.4},{:.4},0,0,{:.3},{:.3},{},{:.4},{:.4},{},0,0,0,0,{}",
                t.id,
                frame,
                total,
                frame as u64 * 100,
                p.y / FT,
                (p.x + 0.5 * t.length) / FT,
                t.length / FT,
                t.width / FT,
                t.class.code(),
                p.speed / FT,
                p.accel / FT,
                p.lane,
                location
            );
        }
    }
    out
}
