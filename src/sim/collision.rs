//! Overlap of oriented rectangles by the separating-axis theorem.

use super::vehicle::Vehicle;

/// Whether the footprints of `a` and `b` overlap (touching counts as no overlap).
pub fn overlap(a: &Vehicle, b: &Vehicle) -> bool {
    // Cheap reject on bounding circles first: most pairs are far apart.
    let (dx, dy) = (b.x - a.x, b.y - a.y);
    let ra = 0.5 * a.length.hypot(a.width);
    let rb = 0.5 * b.length.hypot(b.width);
    if dx * dx + dy * dy >= (ra + rb) * (ra + rb) {
        return false;
    }
    let ca = a.corners();
    let cb = b.corners();
    for &h in &[a.heading, b.heading] {
        let (s, c) = h.sin_cos();
        for axis in [(c, s), (-s, c)] {
            let (amin, amax) = project(&ca, axis);
            let (bmin, bmax) = project(&cb, axis);
            if amax <= bmin || bmax <= amin {
                return false;
            }
        }
    }
    true
}

fn project(c: &[(f64, f64); 4], (ax, ay): (f64, f64)) -> (f64, f64) {
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for &(x, y) in c {
        let p = x * ax + y * ay;
        lo = lo.min(p);
        hi = hi.max(p);
    }
    (lo, hi)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn car(x: f64, y: f64, heading: f64) -> Vehicle {
        let mut v = Vehicle::new(0, x, y, 0.0);
        v.length = 4.0;
        v.width = 2.0;
        v.heading = heading;
        v
    }

    #[test]
    fn box_overlap_cases() {
        let a = car(0.0, 0.0, 0.0);
        assert!(overlap(&a, &car(3.9, 0.0, 0.0)), "bumpers overlap");
        assert!(!overlap(&a, &car(4.1, 0.0, 0.0)), "gap of 0.1 m");
        assert!(
            overlap(&a, &car(0.0, 1.9, 0.0)),
            "side by side, overlapping"
        );
        assert!(!overlap(&a, &car(0.0, 2.1, 0.0)), "side by side, apart");
        // rotated 45 deg: the bounding circles overlap, but its leftmost corner stays at x = 2.08
        assert!(!overlap(&a, &car(4.2, 1.5, std::f64::consts::FRAC_PI_4)));
        assert!(overlap(&a, &car(3.2, 1.2, std::f64::consts::FRAC_PI_4)));
        // crossing at right angles through the centre
        assert!(overlap(&a, &car(0.0, 0.0, std::f64::consts::FRAC_PI_2)));
    }
}
