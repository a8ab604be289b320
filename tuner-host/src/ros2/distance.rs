//! `--max-distance M`: an episode that takes the robot further than `M` metres from where
//! it started (the odometry pose, `pose.pose.position` x and y, when the episode began
//! at rest) is stopped. A tuning run has a room, a field or a lab bench, not a road:
//! a wild candidate that drives off at full speed is stopped at the wall's distance.

use super::abort::Abort;

/// Watches the distance from the first position it is given.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DistanceWatch {
    max_m: f64,
    start: Option<(f64, f64)>,
}

impl DistanceWatch {
    /// A watch that fires beyond `max_m` metres.
    pub fn new(max_m: f64) -> Self {
        Self { max_m, start: None }
    }

    /// Takes the odometry position `(x, y)`, m; the first one is the start. Fires once the
    /// straight-line distance from the start exceeds the limit. A non-finite position
    /// fires too: the limit cannot be kept without a pose.
    pub fn push(&mut self, position: (f64, f64)) -> Option<Abort> {
        let (x0, y0) = *self.start.get_or_insert(position);
        let distance_m = (position.0 - x0).hypot(position.1 - y0);
        (distance_m.is_nan() || distance_m > self.max_m).then_some(Abort::Distance {
            distance_m,
            max_m: self.max_m,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_distance_counts_from_the_first_position_in_a_straight_line() {
        let mut watch = DistanceWatch::new(2.0);
        assert_eq!(watch.push((10.0, -3.0)), None);
        // 1.2 m east and 1.6 m north: 2.0 m, not over.
        assert_eq!(watch.push((11.2, -1.4)), None);
        let stop = watch.push((11.2, -1.3)).map(|a| a.to_string());
        assert_eq!(
            stop.as_deref(),
            Some("the robot went 2.08 m from where the episode started (over --max-distance 2)")
        );
        assert!(DistanceWatch::new(1.0).push((f64::NAN, 0.0)).is_some());
    }
}
