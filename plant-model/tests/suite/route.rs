//! Routes: the paper's, hand-built ones, and seeded dynamic ones.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::indexing_slicing,
    clippy::panic
)]

use plant_model::{DynamicRouteConfig, Route, Segment, MAX_SEGMENTS};

#[test]
fn paper_routes_are_algorithm_1() {
    let train = Route::train();
    assert_eq!(train.len(), 300);
    assert_eq!(train.segments().len(), 2);
    assert_eq!(train.setpoint(0).linear, -0.3);
    assert_eq!(train.setpoint(149).angular, -0.3);
    assert_eq!(train.setpoint(150).linear, 0.3);
    assert_eq!(train.setpoint(299).angular, 0.3);
    assert_eq!(train.setpoint(10_000).linear, 0.3, "held past the end");
    let test = Route::test();
    assert_eq!(test.len(), 300);
    assert_eq!(test.setpoint(0).linear, 0.1);
    assert_eq!(test.setpoint(299).linear, 0.7);
}

#[test]
fn durations_round_to_whole_samples() {
    let r = Route::new(&[
        Segment::step(0.031, 1.0, 0.0),
        Segment::step(0.029, 2.0, 0.0),
    ])
    .unwrap();
    // 1.55 → 2 samples (half away from zero), 1.45 → 1.
    assert_eq!(r.segment_samples(0), 2);
    assert_eq!(r.segment_samples(1), 1);
    assert_eq!(r.len(), 3);
    assert!(Route::new(&[Segment::step(0.009, 1.0, 0.0)]).is_err());
    assert_eq!(
        Route::new(&[Segment::step(f32::NAN, 1.0, 0.0)])
            .unwrap_err()
            .name(),
        "duration_s"
    );
    assert_eq!(Route::new(&[]).unwrap_err().name(), "segments");
    let too_many = [Segment::step(1.0, 0.0, 0.0); MAX_SEGMENTS + 1];
    assert!(Route::new(&too_many).is_err());
}

#[test]
fn ramps_reach_their_value_at_their_last_sample() {
    let r = Route::new(&[Segment::step(0.1, 0.5, 0.0), Segment::ramp(0.1, 1.0, -1.0)]).unwrap();
    let lin: Vec<f32> = (5..10).map(|k| r.setpoint(k).linear).collect();
    for (got, want) in lin.iter().zip([0.6, 0.7, 0.8, 0.9, 1.0]) {
        assert!((got - want).abs() < 1e-6, "{lin:?}");
    }
    assert_eq!(lin[4], 1.0, "exactly the target at the last sample");
    assert_eq!(r.setpoint(9).angular, -1.0);
    // The iterator and random access agree.
    for (k, (_, sp)) in r.setpoints().enumerate() {
        assert_eq!(sp, r.setpoint(k));
    }
}

#[test]
fn dynamic_routes_are_seeded_and_within_limits() {
    let config = DynamicRouteConfig::default();
    let a = Route::dynamic(42, &config);
    assert_eq!(a, Route::dynamic(42, &config));
    assert_ne!(a, Route::dynamic(43, &config));
    assert_eq!(a.segments().len(), 8);
    for seed in 0..50 {
        let r = Route::dynamic(seed, &config);
        for (k, (_, sp)) in r.setpoints().enumerate() {
            assert!(
                sp.linear.abs() <= 0.8 && sp.angular.abs() <= 1.6,
                "seed {seed} k {k}"
            );
        }
        for (i, _) in r.segments().iter().enumerate() {
            let n = r.segment_samples(i);
            assert!((50..=150).contains(&n), "{n}");
        }
    }
}

/// The words of a gains file's `ROUTES` give back both routes, segment for segment and
/// sample for sample; what `routes_to_words` never writes is refused, named.
#[test]
fn routes_words_round_trip_and_refuse_what_to_words_never_writes() {
    use plant_model::{routes_from_words, routes_to_words, MAX_ROUTES_WORDS};
    let train =
        Route::new(&[Segment::step(2.0, 0.8, 0.5), Segment::step(1.5, -0.8, -0.5)]).unwrap();
    let test = Route::new(&[Segment::ramp(3.0, 1.2, 0.9), Segment::step(2.0, 1.2, 0.9)]).unwrap();
    let words = routes_to_words(&train, &test);
    assert_eq!(words.len(), 1 + 4 * 4);
    assert_eq!(words[0], 2);
    assert_eq!(words[3 * 4], 1, "the test route's first segment is a ramp");
    let (t, s) = routes_from_words(&words).unwrap();
    assert_eq!((&t, &s), (&train, &test));
    assert_eq!(s.setpoint(74), test.setpoint(74));
    // The paper's routes too, and the largest pair (32 + 32 segments, 257 words).
    let (t, s) = routes_from_words(&routes_to_words(&Route::train(), &Route::test())).unwrap();
    assert_eq!((t, s), (Route::train(), Route::test()));
    let full = [Segment::step(0.1, 0.2, 0.3); MAX_SEGMENTS];
    let full = Route::new(&full).unwrap();
    let words_full = routes_to_words(&full, &full);
    assert_eq!(words_full.len(), MAX_ROUTES_WORDS);
    assert_eq!(
        routes_from_words(&words_full).unwrap(),
        (full.clone(), full)
    );

    let name = |w: &[u32]| routes_from_words(w).unwrap_err().name();
    assert_eq!(name(&[]), "ROUTES");
    assert_eq!(name(&words[..6]), "ROUTES");
    let mut bad = words.clone();
    bad[0] = 9; // more train segments than there are
    assert_eq!(name(&bad), "ROUTES");
    let mut bad = words.clone();
    bad[4] = 7;
    assert_eq!(name(&bad), "shape");
    let mut bad = words.clone();
    bad[0] = 4; // every segment is the train route's: the test route has none
    assert_eq!(name(&bad), "segments");
    let mut bad = words.clone();
    bad[1] = f32::NAN.to_bits();
    assert_eq!(name(&bad), "duration_s");
    let mut long = words_full.to_vec();
    long.extend([0; 4]);
    assert_eq!(name(&long), "ROUTES");
    // 33 train segments: more than a route holds.
    let mut many = vec![33];
    for _ in 0..34 {
        many.extend([0.1f32.to_bits(), 0, 0, 0]);
    }
    assert_eq!(name(&many), "segments");
}
