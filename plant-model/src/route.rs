//! Setpoint routes: the paper's Algorithm 1, its train and test routes, and seeded random
//! "dynamic" routes, as segments in a fixed-capacity container.

use crate::error::{finite, PlantError};
use crate::noise::SplitMix64;
use crate::SAMPLE_TIME_S;
use pid_nostd::Twist;

/// Most segments a [`Route`] holds.
pub const MAX_SEGMENTS: usize = 32;

/// How a segment reaches its setpoint.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum Shape {
    /// The setpoint jumps to the segment's value at its first sample and stays there.
    #[default]
    Step,
    /// The setpoint moves linearly from the previous segment's value (0 before the first)
    /// and reaches the segment's value at its last sample.
    Ramp,
}

/// One piece of a route: a duration and the setpoints of both channels.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct Segment {
    /// Duration, s. Converted to `round(duration_s / 0.02)` samples (half away from zero),
    /// which must be at least 1.
    pub duration_s: f32,
    /// Linear setpoint, m/s.
    pub linear: f32,
    /// Angular setpoint, rad/s.
    pub angular: f32,
    /// Step or ramp.
    #[cfg_attr(feature = "serde", serde(default))]
    pub shape: Shape,
}

impl Segment {
    /// A step segment.
    pub const fn step(duration_s: f32, linear: f32, angular: f32) -> Self {
        Self {
            duration_s,
            linear,
            angular,
            shape: Shape::Step,
        }
    }

    /// A ramp segment.
    pub const fn ramp(duration_s: f32, linear: f32, angular: f32) -> Self {
        Self {
            duration_s,
            linear,
            angular,
            shape: Shape::Ramp,
        }
    }

    /// Its length in 50 Hz samples.
    ///
    /// # Errors
    /// [`PlantError::Invalid`] naming `duration_s` (non-finite or under half a sample),
    /// `linear` or `angular` (non-finite).
    pub fn samples(&self) -> Result<usize, PlantError> {
        let d = finite(self.duration_s, "duration_s")?;
        finite(self.linear, "linear")?;
        finite(self.angular, "angular")?;
        let n = libm::roundf(d / SAMPLE_TIME_S);
        if !(1.0..=1.0e7).contains(&n) {
            return Err(PlantError::Invalid {
                name: "duration_s",
                reason: "must round to between 1 and 10^7 samples of 0.02 s",
            });
        }
        // A whole number in 1..=1e7: exact.
        Ok(n as usize)
    }

    /// The setpoint as a twist.
    pub const fn setpoint(&self) -> Twist<f32> {
        Twist::new(self.linear, self.angular)
    }
}

/// A route: up to [`MAX_SEGMENTS`] segments played one after the other at 50 Hz.
#[derive(Clone, Debug, PartialEq)]
pub struct Route {
    segments: heapless::Vec<Segment, MAX_SEGMENTS>,
    /// Length of each segment, samples.
    lengths: heapless::Vec<usize, MAX_SEGMENTS>,
    len: usize,
}

impl Route {
    /// A route of the given segments.
    ///
    /// # Errors
    /// [`PlantError::Invalid`] naming `segments` (none, or more than [`MAX_SEGMENTS`]) or
    /// the bad field of a segment (see [`Segment::samples`]).
    pub fn new(segments: &[Segment]) -> Result<Self, PlantError> {
        if segments.is_empty() || segments.len() > MAX_SEGMENTS {
            return Err(PlantError::Invalid {
                name: "segments",
                reason: "a route needs 1 to 32 segments",
            });
        }
        let mut route = Self {
            segments: heapless::Vec::new(),
            lengths: heapless::Vec::new(),
            len: 0,
        };
        for segment in segments {
            let n = segment.samples()?;
            // Capacity was checked above, so neither push can fail.
            let _ = route.segments.push(*segment);
            let _ = route.lengths.push(n);
            route.len = route.len.saturating_add(n);
        }
        Ok(route)
    }

    /// The paper's Algorithm 1: both channels at `start` for 3 s, then both at `end` for
    /// 3 s (300 samples). A non-finite value is read as 0.
    pub fn paper(start: f32, end: f32) -> Self {
        let clean = |x: f32| if x.is_finite() { x } else { 0.0 };
        let (start, end) = (clean(start), clean(end));
        let segments = [
            Segment::step(3.0, start, start),
            Segment::step(3.0, end, end),
        ];
        Self::new(&segments).unwrap_or_else(|_| Self::hold())
    }

    /// The paper's training route: −0.3 then 0.3.
    pub fn train() -> Self {
        Self::paper(-0.3, 0.3)
    }

    /// The paper's test route: 0.1 then 0.7.
    pub fn test() -> Self {
        Self::paper(0.1, 0.7)
    }

    /// One sample at rest: the fallback no valid input reaches.
    fn hold() -> Self {
        let mut segments = heapless::Vec::new();
        let mut lengths = heapless::Vec::new();
        let _ = segments.push(Segment::step(SAMPLE_TIME_S, 0.0, 0.0));
        let _ = lengths.push(1);
        Self {
            segments,
            lengths,
            len: 1,
        }
    }

    /// A seeded random route of steps and ramps within `config`'s limits (see
    /// [`DynamicRouteConfig`]); the same seed and config give the same route everywhere.
    /// Out-of-range config values are brought into range rather than refused: the segment
    /// count to `1..=MAX_SEGMENTS`, durations to at least one sample, limits to >= 0.
    pub fn dynamic(seed: u64, config: &DynamicRouteConfig) -> Self {
        let mut rng = SplitMix64::new(seed);
        let sane = |x: f32, lo: f32| if x.is_finite() { x.max(lo) } else { lo };
        let min_d = sane(config.min_duration_s, SAMPLE_TIME_S);
        let max_d = sane(config.max_duration_s, min_d).max(min_d);
        let max_lin = sane(config.max_linear_m_s, 0.0);
        let max_ang = sane(config.max_angular_rad_s, 0.0);
        let ramp_p = sane(config.ramp_probability, 0.0);
        let hold_p = sane(config.hold_probability, 0.0);
        let count = usize::from(config.segments).clamp(1, MAX_SEGMENTS);
        let mut segments: heapless::Vec<Segment, MAX_SEGMENTS> = heapless::Vec::new();
        let (mut lin, mut ang) = (0.0_f32, 0.0_f32);
        for _ in 0..count {
            let duration = rng.uniform(min_d, max_d);
            if rng.next_f32() >= hold_p {
                lin = rng.uniform(-max_lin, max_lin);
            }
            if rng.next_f32() >= hold_p {
                ang = rng.uniform(-max_ang, max_ang);
            }
            let segment = if rng.next_f32() < ramp_p {
                Segment::ramp(duration, lin, ang)
            } else {
                Segment::step(duration, lin, ang)
            };
            let _ = segments.push(segment);
        }
        Self::new(&segments).unwrap_or_else(|_| Self::hold())
    }

    /// Number of 50 Hz samples (300 for the paper's routes).
    pub fn len(&self) -> usize {
        self.len
    }

    /// Always `false`: a route has at least one sample.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Duration, s.
    pub fn duration_s(&self) -> f32 {
        self.len as f32 * SAMPLE_TIME_S
    }

    /// The segments, in order.
    pub fn segments(&self) -> &[Segment] {
        &self.segments
    }

    /// Length of segment `index`, samples (0 past the end).
    #[inline]
    pub fn segment_samples(&self, index: usize) -> usize {
        self.lengths.get(index).copied().unwrap_or(0)
    }

    /// The setpoint at sample `k`; past the end, the last setpoint is held.
    pub fn setpoint(&self, k: usize) -> Twist<f32> {
        let mut start = 0_usize;
        let mut previous = Twist::new(0.0, 0.0);
        for (segment, &n) in self.segments.iter().zip(self.lengths.iter()) {
            if k < start + n {
                return segment_setpoint(segment, previous, k - start, n);
            }
            start += n;
            previous = segment.setpoint();
        }
        previous
    }

    /// Every sample's setpoint in order, with the index of its segment: what an episode
    /// walks through, O(1) per sample.
    pub fn setpoints(&self) -> Setpoints<'_> {
        Setpoints {
            route: self,
            segment: 0,
            within: 0,
            previous: Twist::new(0.0, 0.0),
        }
    }
}

/// Words per segment in [`routes_to_words`]: duration (s), linear and angular setpoint
/// (`f32` bits), shape (0 step, 1 ramp).
pub const SEGMENT_WORDS: usize = 4;

/// Most words [`routes_to_words`] writes: the train route's segment count, then
/// [`SEGMENT_WORDS`] for each of up to [`MAX_SEGMENTS`] segments of both routes (257).
pub const MAX_ROUTES_WORDS: usize = 1 + 2 * MAX_SEGMENTS * SEGMENT_WORDS;

/// A train and a test route as words, see [`routes_to_words`].
pub type RoutesWords = heapless::Vec<u32, MAX_ROUTES_WORDS>;

/// A train and a test route as the words a gains file carries (`ROUTES`, C
/// `GAINS_ROUTES`): the train route's segment count, then per segment (the train
/// route's, then the test route's) its duration, linear and angular setpoint as `f32`
/// bits and its shape (0 step, 1 ramp). [`routes_from_words`] reads them back.
pub fn routes_to_words(train: &Route, test: &Route) -> RoutesWords {
    let mut words = RoutesWords::new();
    // At most 1 + 2 × 32 × 4 words: every push fits.
    let _ = words.push(train.segments().len() as u32);
    for s in train.segments().iter().chain(test.segments()) {
        for word in [
            s.duration_s.to_bits(),
            s.linear.to_bits(),
            s.angular.to_bits(),
            u32::from(s.shape == Shape::Ramp),
        ] {
            let _ = words.push(word);
        }
    }
    words
}

/// The train and the test route back from [`routes_to_words`]'s words: what a firmware
/// replays from its gains file.
///
/// # Errors
/// [`PlantError::Invalid`] naming `ROUTES` (no words, more than [`MAX_ROUTES_WORDS`], a
/// count that is not 1 + 4 per segment, a train count beyond the segments), `shape` (a
/// word other than 0 or 1), `segments` (a route of none or more than [`MAX_SEGMENTS`])
/// or a segment's bad field (see [`Segment::samples`]).
pub fn routes_from_words(words: &[u32]) -> Result<(Route, Route), PlantError> {
    let invalid = |name, reason| PlantError::Invalid { name, reason };
    let (&train_count, rest) = words.split_first().ok_or(invalid(
        "ROUTES",
        "is empty: it starts with the train route's segment count",
    ))?;
    if words.len() > MAX_ROUTES_WORDS {
        return Err(invalid(
            "ROUTES",
            "has more words than two routes of 32 segments take (257)",
        ));
    }
    if rest.len() % SEGMENT_WORDS != 0 {
        return Err(invalid(
            "ROUTES",
            "must be the train segment count, then 4 words per segment",
        ));
    }
    let segments = rest.len() / SEGMENT_WORDS;
    let train_count = usize::try_from(train_count).unwrap_or(usize::MAX);
    if train_count > segments {
        return Err(invalid(
            "ROUTES",
            "its train segment count exceeds the segments that follow",
        ));
    }
    let mut train: heapless::Vec<Segment, MAX_SEGMENTS> = heapless::Vec::new();
    let mut test: heapless::Vec<Segment, MAX_SEGMENTS> = heapless::Vec::new();
    let too_many = invalid("segments", "a route needs 1 to 32 segments");
    for (i, chunk) in rest.chunks_exact(SEGMENT_WORDS).enumerate() {
        let &[d, l, a, shape] = chunk else {
            continue;
        };
        let f = f32::from_bits;
        let segment = match shape {
            0 => Segment::step(f(d), f(l), f(a)),
            1 => Segment::ramp(f(d), f(l), f(a)),
            _ => return Err(invalid("shape", "must be 0 (step) or 1 (ramp)")),
        };
        let route = if i < train_count {
            &mut train
        } else {
            &mut test
        };
        route.push(segment).map_err(|_| too_many)?;
    }
    Ok((Route::new(&train)?, Route::new(&test)?))
}

/// The setpoint at sample `j` (0-based) of a segment of `n` samples following `previous`.
#[inline]
fn segment_setpoint(segment: &Segment, previous: Twist<f32>, j: usize, n: usize) -> Twist<f32> {
    match segment.shape {
        Shape::Step => segment.setpoint(),
        Shape::Ramp => {
            let f = (j + 1) as f32 / n as f32;
            Twist::new(
                previous.linear + (segment.linear - previous.linear) * f,
                previous.angular + (segment.angular - previous.angular) * f,
            )
        }
    }
}

/// Iterator over a route's samples: `(segment index, setpoint)`. See [`Route::setpoints`].
#[derive(Clone, Debug)]
pub struct Setpoints<'a> {
    route: &'a Route,
    segment: usize,
    within: usize,
    previous: Twist<f32>,
}

impl Iterator for Setpoints<'_> {
    type Item = (usize, Twist<f32>);

    // Once per sample of every episode: inlinable into the tuner's runner.
    #[inline]
    fn next(&mut self) -> Option<Self::Item> {
        loop {
            let segment = self.route.segments.get(self.segment)?;
            let n = self.route.segment_samples(self.segment);
            if self.within < n {
                let r = segment_setpoint(segment, self.previous, self.within, n);
                self.within += 1;
                return Some((self.segment, r));
            }
            self.previous = segment.setpoint();
            self.segment += 1;
            self.within = 0;
        }
    }
}

/// Settings of [`Route::dynamic`]. Defaults: 8 segments of 1–3 s, setpoints within
/// ±0.8 m/s and ±1.6 rad/s (80 % of the Husky's 1.0 m/s and 2.0 rad/s, so the limits
/// stay reachable), a channel keeps its value with probability 0.25 (so steps on one
/// channel alone occur), and a segment is a ramp with probability 0.3. With these values
/// a ramp never asks for more than 1.6 m/s² or 3.2 rad/s², inside the Husky's 3.0 and 6.0.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields, default))]
pub struct DynamicRouteConfig {
    /// Number of segments (1..=32).
    pub segments: u8,
    /// Shortest segment, s.
    pub min_duration_s: f32,
    /// Longest segment, s.
    pub max_duration_s: f32,
    /// Largest |linear setpoint|, m/s.
    pub max_linear_m_s: f32,
    /// Largest |angular setpoint|, rad/s.
    pub max_angular_rad_s: f32,
    /// Probability that a segment is a ramp rather than a step.
    pub ramp_probability: f32,
    /// Probability that a channel keeps the previous segment's value.
    pub hold_probability: f32,
}

impl Default for DynamicRouteConfig {
    fn default() -> Self {
        Self {
            segments: 8,
            min_duration_s: 1.0,
            max_duration_s: 3.0,
            max_linear_m_s: 0.8,
            max_angular_rad_s: 1.6,
            ramp_probability: 0.3,
            hold_probability: 0.25,
        }
    }
}
