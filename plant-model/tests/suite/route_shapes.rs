//! Routes sample by sample: ramps on both channels, segment boundaries, the iterator
//! against random access, and what seeded dynamic routes are made of.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::indexing_slicing,
    clippy::panic
)]

use plant_model::{DynamicRouteConfig, Route, Segment, Shape};

fn close(a: f32, b: f32) -> bool {
    (a - b).abs() < 1e-6
}

#[test]
fn a_ramp_moves_both_channels_linearly_from_the_previous_values() {
    // 2 samples at (0.2, −0.4), then a 4-sample ramp to (1.0, 0.4): steps of (0.2, 0.2).
    let r = Route::new(&[
        Segment::step(0.04, 0.2, -0.4),
        Segment::ramp(0.08, 1.0, 0.4),
    ])
    .unwrap();
    assert_eq!(r.len(), 6);
    let want = [
        (0.2, -0.4),
        (0.2, -0.4),
        (0.4, -0.2),
        (0.6, 0.0),
        (0.8, 0.2),
        (1.0, 0.4),
    ];
    let walked: Vec<_> = r.setpoints().collect();
    assert_eq!(walked.len(), want.len());
    for (k, &(lin, ang)) in want.iter().enumerate() {
        let sp = r.setpoint(k);
        assert!(
            close(sp.linear, lin) && close(sp.angular, ang),
            "k {k}: {sp:?}"
        );
        assert_eq!(walked[k], (usize::from(k >= 2), sp), "k {k}");
    }
    assert_eq!(r.setpoint(6), r.setpoint(5), "the last setpoint is held");
}

#[test]
fn a_first_segment_that_ramps_starts_from_zero() {
    let r = Route::new(&[Segment::ramp(0.1, -1.0, 2.0)]).unwrap();
    for k in 0..5 {
        let f = (k + 1) as f32 / 5.0;
        let sp = r.setpoint(k);
        assert!(close(sp.linear, -f) && close(sp.angular, 2.0 * f), "k {k}");
    }
}

#[test]
fn the_iterator_gives_len_samples_with_their_segment() {
    let r = Route::new(&[
        Segment::step(0.06, 1.0, 0.0),
        Segment::ramp(0.1, 0.0, 1.0),
        Segment::step(0.02, -1.0, -1.0),
    ])
    .unwrap();
    let segments: Vec<usize> = r.setpoints().map(|(s, _)| s).collect();
    assert_eq!(segments, [0, 0, 0, 1, 1, 1, 1, 1, 2]);
    assert_eq!(r.len(), 9);
    assert!(!r.is_empty());
    assert!(close(r.duration_s(), 0.18));
    assert!(close(Route::train().duration_s(), 6.0));
    assert_eq!(r.segment_samples(1), 5);
    assert_eq!(r.segment_samples(3), 0, "past the end");
    for (k, (_, sp)) in r.setpoints().enumerate() {
        assert_eq!(sp, r.setpoint(k), "k {k}");
    }
}

#[test]
fn non_finite_paper_values_are_read_as_zero() {
    let r = Route::paper(f32::NAN, f32::INFINITY);
    assert_eq!(r.len(), 300);
    assert!((0..300).all(|k| r.setpoint(k).linear == 0.0 && r.setpoint(k).angular == 0.0));
    let r = Route::paper(0.25, f32::NEG_INFINITY);
    assert_eq!(r.setpoint(0).angular, 0.25);
    assert_eq!(r.setpoint(299).linear, 0.0);
}

#[test]
fn dynamic_routes_mix_signs_holds_and_ramps_as_configured() {
    let config = DynamicRouteConfig::default();
    let (mut positive, mut negative, mut ramps, mut segments) = (0, 0, 0, 0);
    let (mut held, mut changes) = (0, 0);
    for seed in 0..100 {
        let r = Route::dynamic(seed, &config);
        let mut previous: Option<Segment> = None;
        for s in r.segments() {
            segments += 1;
            for v in [s.linear, s.angular] {
                if v > 0.0 {
                    positive += 1;
                } else if v < 0.0 {
                    negative += 1;
                }
            }
            ramps += usize::from(s.shape == Shape::Ramp);
            if let Some(p) = previous {
                held += usize::from(p.linear == s.linear) + usize::from(p.angular == s.angular);
                changes += 2;
            }
            previous = Some(*s);
        }
    }
    // 800 segments: values on both sides of 0, about 30 % ramps and 25 % of the channels
    // holding their value (binomial, so these bounds are many standard deviations wide).
    assert_eq!(segments, 800);
    assert!(positive > 600 && negative > 600, "{positive} {negative}");
    let ramp_share = ramps as f32 / segments as f32;
    assert!((0.22..0.38).contains(&ramp_share), "{ramp_share}");
    let held_share = held as f32 / changes as f32;
    assert!((0.18..0.32).contains(&held_share), "{held_share}");

    // Probability 0 and 1 mean never and always.
    let never = DynamicRouteConfig {
        ramp_probability: 0.0,
        hold_probability: 0.0,
        ..config
    };
    let always = DynamicRouteConfig {
        ramp_probability: 1.0,
        hold_probability: 1.0,
        ..config
    };
    for seed in 0..20 {
        assert!(Route::dynamic(seed, &never)
            .segments()
            .iter()
            .all(|s| s.shape == Shape::Step));
        let r = Route::dynamic(seed, &always);
        assert!(r
            .segments()
            .iter()
            .all(|s| s.shape == Shape::Ramp && s.linear == 0.0 && s.angular == 0.0));
    }
}

#[test]
fn a_ramp_probability_of_zero_gives_no_ramp_even_on_a_draw_of_exactly_zero() {
    // With no holds, each segment draws duration, hold?, linear, hold?, angular, ramp?: the
    // ramp draw is SplitMix64's 6th output. This seed makes that output's top 24 bits 0
    // (the finaliser inverted by hand), so the draw is exactly 0.0 — not below 0.
    let seed = 0xC35B_5ED3_8470_449D;
    let config = DynamicRouteConfig {
        segments: 1,
        hold_probability: 0.0,
        ramp_probability: 0.0,
        ..DynamicRouteConfig::default()
    };
    let route = Route::dynamic(seed, &config);
    assert_eq!(
        route.segments()[0].shape,
        Shape::Step,
        "{:?}",
        route.segments()
    );
    // And with any other seed: never a ramp.
    for seed in 0..200 {
        let route = Route::dynamic(seed, &config);
        assert!(
            route.segments().iter().all(|s| s.shape == Shape::Step),
            "seed {seed}"
        );
    }
}
