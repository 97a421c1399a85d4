//! How a driver with an intent drives (`sim::intent`'s law in the driver logic): the draw at the
//! commit point, and the gap acceptance of a change for its route.

use super::driver::{DriverModel, LaneOption};
use super::intent::{Intent, IntentLaw};
use super::road::THROUGH_LANES;
use super::world::World;

/// Gap acceptance of a driver changing lanes for its route: the shortest time gap it accepts
/// ahead (s, at its own speed) and behind (at its new follower's), beyond the jam gap, and the
/// shortest time in which either gap may close.
const ROUTE_LEAD_GAP_S: f64 = 0.3;
/// See [`ROUTE_LEAD_GAP_S`].
const ROUTE_LAG_GAP_S: f64 = 0.5;
/// See [`ROUTE_LEAD_GAP_S`].
const ROUTE_CLOSING_S: f64 = 2.0;

impl DriverModel {
    /// The incentive (m/s^2) of a driver with the unreached lateral intent `it` to change into
    /// its target lane `o` now, or `None` where the gaps are not accepted. Gap acceptance, as
    /// drivers who must change lanes do it (rather than MOBIL's comfort test, which IDM's strong
    /// response to a short gap makes refuse nearly every gap in dense traffic): the gap ahead
    /// spans [`ROUTE_LEAD_GAP_S`] of the driver's speed, the gap behind [`ROUTE_LAG_GAP_S`] of the
    /// new follower's, each plus the jam gap, and neither closes within [`ROUTE_CLOSING_S`]. The
    /// incentive is the route incentive plus MOBIL's, whose own term is bounded below by half the
    /// full route incentive.
    pub(super) fn route_incentive(
        &self,
        law: &IntentLaw,
        it: &Intent,
        o: &LaneOption,
        w: &World,
        i: usize,
        politeness: f64,
    ) -> Option<f64> {
        let v = &w.vehicles[i];
        let jam = self.idm.jam_gap;
        let lead_ok = o.lead.is_none_or(|(j, gap)| {
            let closing = v.speed - w.vehicles[j].speed;
            gap >= jam + ROUTE_LEAD_GAP_S * v.speed && gap >= closing * ROUTE_CLOSING_S
        });
        let foll_ok = o.foll.is_none_or(|(f, gap)| {
            let vf = w.vehicles[f].speed;
            gap >= jam + ROUTE_LAG_GAP_S * vf && gap >= (vf - v.speed) * ROUTE_CLOSING_S
        });
        if !(lead_ok && foll_ok) {
            return None;
        }
        let a = &o.accels;
        let route = law.route_incentive(it, v.x + 0.5 * v.length);
        let own = (a.own_after - a.own_now).max(-0.5 * law.route_bias);
        let others = (a.new_follower_after - a.new_follower_now)
            + (a.old_follower_after - a.old_follower_now);
        Some(route + own + politeness * others)
    }

    /// Draw vehicle `i`'s intent when its front passes the commit point in a through lane (not
    /// for the ego, whose intent is its controller's: see [`DriverModel::command_intent`]), and
    /// mark it reached once the driver is centred in its target lane.
    pub(super) fn update_intent(&self, law: &IntentLaw, w: &mut World, i: usize) {
        if w.drivers[i].replayed {
            return;
        }
        if w.drivers[i].intent.is_none() && !(w.has_ego && i == 0) {
            let u = law.uniform(w.vehicles[i].id);
            self.commit(law, w, i, |p| IntentLaw::direction(p, u));
        }
        let (v, d) = (&w.vehicles[i], &w.drivers[i]);
        if let Some(it) = d.intent {
            if !it.reached
                && d.target_lane == it.lane
                && (v.y - w.road.lane_center(it.lane)).abs() < 0.3
            {
                w.drivers[i].intent = Some(Intent {
                    reached: true,
                    ..it
                });
            }
        }
    }

    /// Give vehicle `i` (the ego of an intent autopilot) the intent `direction` (-1 left, 0 keep,
    /// +1 right) when its front passes the commit point, as a drawn intent would be; a direction
    /// toward no lane becomes keep. It is kept from then on.
    pub fn command_intent(&self, law: &IntentLaw, w: &mut World, i: usize, direction: i8) {
        if w.drivers[i].intent.is_none() {
            self.commit(law, w, i, |p| {
                let k = (direction.clamp(-1, 1) + 1) as usize;
                if p[k] > 0.0 {
                    direction.clamp(-1, 1)
                } else {
                    0
                }
            });
        }
        self.update_intent(law, w, i);
    }

    /// Commit vehicle `i` to the direction `choose` picks from p(c | s), once its front is past
    /// the commit point, centred in a through lane.
    fn commit(
        &self,
        law: &IntentLaw,
        w: &mut World,
        i: usize,
        choose: impl FnOnce([f64; 3]) -> i8,
    ) {
        let (v, d) = (&w.vehicles[i], &w.drivers[i]);
        let front = v.x + 0.5 * v.length;
        let lane = d.target_lane;
        if front >= law.commit_x_m
            && lane <= THROUGH_LANES
            && (v.y - w.road.lane_center(lane)).abs() < 0.3
        {
            let [left, right] = self.incentives(w, i);
            let p = law.probabilities(left, right);
            w.drivers[i].intent = Some(Intent::new(choose(p), p, lane, front));
        }
    }
}
