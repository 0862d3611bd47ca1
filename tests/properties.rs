//! Property tests: statements that hold for every input the types accept, checked on
//! random inputs (256 cases each, proptest's default; shrunk to a minimal case on failure).
//!
//! * splines: the curve interpolates its end points, the pieces' arc bound is an upper
//!   bound, the exact maximum curvature is a maximum, and the GA's basis gives the curve's
//!   pieces bit for bit;
//! * geometry: the distance field's bounds are sound for points, and so is the clearance's
//!   lower bound for the robot's rectangle;
//! * decision: probabilities are probabilities, TTCs are non-negative, and a pair moving
//!   apart calls for no action;
//! * scenarios: a mutated valid scenario is refused with an error or accepted, never a
//!   panic, and an accepted one reads back as itself.

use bumpsurf::decision::{assess, Action, DecisionParams, Encounter, Mover};
use bumpsurf::geometry::{Bounds, Clearance, DistanceField, Footprint, ObstacleSet, Pose2};
use bumpsurf::na::{Point2, Vector2};
use bumpsurf::scenario::Scenario;
use bumpsurf::spline::{BSplineCurve, QuadraticBasis};
use proptest::prelude::*;
use serde_json::{json, Value};

// ---------------------------------------------------------------------------------------
// Splines
// ---------------------------------------------------------------------------------------

/// A control polygon of 3 to 11 points with coordinates in ±100.
fn control_polygon() -> impl Strategy<Value = Vec<Point2<f64>>> {
    prop::collection::vec((-100.0..100.0f64, -100.0..100.0f64), 3..12)
        .prop_map(|v| v.into_iter().map(|(x, y)| Point2::new(x, y)).collect())
}

fn quadratic(points: &[Point2<f64>]) -> BSplineCurve {
    BSplineCurve::new(points.to_vec(), 2).expect("3+ finite points make a quadratic curve")
}

proptest! {
    /// A clamped curve of any degree starts at its first control point and ends at its
    /// last: the path starts at the start and ends at the goal.
    #[test]
    fn curve_interpolates_its_end_points(
        points in control_polygon(),
        degree in 1usize..=bumpsurf::spline::MAX_DEGREE,
    ) {
        prop_assume!(points.len() > degree);
        let curve = BSplineCurve::new(points.clone(), degree).unwrap();
        let (first, last) = (points[0], points[points.len() - 1]);
        prop_assert!((curve.evaluate(0.0) - first).norm() <= 1e-12 * 100.0,
            "C(0) = {} != {}", curve.evaluate(0.0), first);
        prop_assert!((curve.evaluate(1.0) - last).norm() <= 1e-12 * 100.0,
            "C(1) = {} != {}", curve.evaluate(1.0), last);
    }

    /// `arc_bound(a, b)` is never below the arc length between `a` and `b`, measured from
    /// below by a fine polyline: the path evaluation's sample spacing is never too optimistic.
    #[test]
    fn arc_bound_is_never_below_a_fine_polyline(
        points in control_polygon(),
        piece in 0usize..16,
        (a, b) in (0.0..=1.0f64, 0.0..=1.0f64).prop_map(|(a, b)| (a.min(b), a.max(b))),
    ) {
        let curve = quadratic(&points);
        let k = piece % curve.span_count();
        let piece = curve.quadratic_piece(k);
        let n = 2000;
        let at = |i: usize| a + (b - a) * i as f64 / n as f64;
        let polyline: f64 = (0..n).map(|i| (piece.point(at(i + 1)) - piece.point(at(i))).norm()).sum();
        let bound = piece.arc_bound(a, b);
        // the polyline's own rounding: n terms, each of relative error ~1e-16
        prop_assert!(bound >= polyline * (1.0 - 1e-12), "span {k} [{a}, {b}]: {bound} < {polyline}");
    }

    /// The exact maximum curvature is never below the curvature sampled on a grid of
    /// parameters (and at the knots from both sides): the curvature constraint misses nothing.
    #[test]
    fn max_curvature_is_an_upper_bound(points in control_polygon()) {
        let curve = quadratic(&points);
        let (max, at) = curve.max_curvature();
        prop_assert!((0.0..=1.0).contains(&at));
        let m = curve.span_count() as f64;
        let grid = (0..=1000).map(|i| i as f64 / 1000.0);
        let knots = (0..=curve.span_count()).flat_map(|k| {
            let s = k as f64 / m;
            [s, (s - 1e-12).max(0.0), (s + 1e-12).min(1.0)]
        });
        for s in grid.chain(knots) {
            let kappa = curve.curvature(s);
            prop_assert!(kappa <= max * (1.0 + 1e-9) || kappa.is_nan(),
                "curvature({s}) = {kappa} > max_curvature = {max} (at {at})");
        }
    }

    /// `QuadraticBasis::pieces_into` (the genetic algorithm's hot path, no curve built) gives
    /// the curve's own pieces bit for bit, so the GA and the final evaluation agree exactly.
    #[test]
    fn basis_pieces_equal_the_curves_bit_for_bit(points in control_polygon()) {
        let curve = quadratic(&points);
        let basis = QuadraticBasis::new(points.len());
        let mut pieces = Vec::new();
        basis.pieces_into(&points, &mut pieces);
        prop_assert_eq!(pieces.len(), curve.span_count());
        for (k, piece) in pieces.iter().enumerate() {
            let own = curve.quadratic_piece(k);
            for (mine, theirs) in [(piece.c0, own.c0), (piece.c1, own.c1), (piece.c2, own.c2)] {
                prop_assert_eq!(mine.x.to_bits(), theirs.x.to_bits(), "span {}", k);
                prop_assert_eq!(mine.y.to_bits(), theirs.y.to_bits(), "span {}", k);
            }
        }
    }
}

// ---------------------------------------------------------------------------------------
// Geometry
// ---------------------------------------------------------------------------------------

const WORLD: Bounds = Bounds::new(0.0, 0.0, 10.0, 10.0);

/// A convex polygon inside the world: 3 to 8 points on an ellipse at sorted angles
/// (counter-clockwise), at least a few degrees apart so that no two nearly coincide.
fn convex_polygon() -> impl Strategy<Value = Vec<Point2<f64>>> {
    (
        (1.0..9.0f64, 1.0..9.0f64),
        (0.05..2.0f64, 0.05..2.0f64),
        0.0..std::f64::consts::TAU,
        prop::collection::vec(0.0..1.0f64, 3..9),
    )
        .prop_filter_map(
            "angles too close",
            |((cx, cy), (rx, ry), tilt, mut cuts)| {
                cuts.sort_by(f64::total_cmp);
                let gaps = cuts
                    .windows(2)
                    .map(|w| w[1] - w[0])
                    .chain([1.0 + cuts[0] - cuts[cuts.len() - 1]]);
                if gaps.fold(f64::INFINITY, f64::min) < 0.02 || cuts.len() < 3 {
                    return None;
                }
                let (s, c) = tilt.sin_cos();
                Some(
                    cuts.iter()
                        .map(|t| {
                            let (y, x) = (t * std::f64::consts::TAU).sin_cos();
                            let (x, y) = (rx * x, ry * y);
                            Point2::new(cx + c * x - s * y, cy + s * x + c * y)
                        })
                        .collect::<Vec<_>>(),
                )
            },
        )
}

fn obstacle_set() -> impl Strategy<Value = ObstacleSet> {
    prop::collection::vec(convex_polygon(), 1..5)
        .prop_map(|polygons| ObstacleSet::new(polygons).expect("convex polygons decompose"))
}

/// A point in and a little around the world (the field's grid covers the world only).
fn point() -> impl Strategy<Value = Point2<f64>> {
    (-1.0..11.0f64, -1.0..11.0f64).prop_map(|(x, y)| Point2::new(x, y))
}

fn field_params() -> impl Strategy<Value = (f64, f64)> {
    (0.02..0.5f64, 0.1..2.0f64)
}

proptest! {
    /// The field's lower bound never exceeds the exact distance from a point to the
    /// obstacles, and when the field says "inside" the point is inside an obstacle.
    #[test]
    fn field_bounds_are_sound_for_points(
        obstacles in obstacle_set(),
        (step, band) in field_params(),
        points in prop::collection::vec(point(), 32),
    ) {
        let field = DistanceField::new(&obstacles, &WORLD, step, band);
        for p in &points {
            let (lower, inside) = field.bounds_at(p);
            let exact = obstacles.distance_to_point(p);
            prop_assert!(lower <= exact, "at {p}: bound {lower} > distance {exact}");
            if inside {
                prop_assert!(obstacles.contains_point(p), "at {p}: said inside, is not");
            }
        }
    }

    /// `Clearance::lower_bound` (field and border only) never exceeds the exact
    /// `Clearance::at_heading` of the robot's rectangle with the same cutoff: the planner's
    /// shortcut never makes a pose look safer than it is.
    #[test]
    fn clearance_lower_bound_never_exceeds_the_clearance(
        obstacles in obstacle_set(),
        (step, band) in field_params(),
        (length, width, overhang) in (0.1..1.5f64, 0.05..1.0f64, 0.0..1.0f64)
            .prop_map(|(l, w, o)| (l, w, o * l)),
        poses in prop::collection::vec((point(), 0.0..std::f64::consts::TAU), 16),
        cutoff in prop_oneof![0.0..3.0f64, Just(f64::INFINITY)],
    ) {
        let field = DistanceField::new(&obstacles, &WORLD, step, band);
        let footprint = Footprint::new(length, width, overhang);
        let cover = footprint.disc_cover();
        let clearance = Clearance {
            obstacles: &obstacles,
            field: Some((&field, &cover)),
            bounds: &WORLD,
            footprint: &footprint,
        };
        for (p, theta) in &poses {
            let heading = Vector2::new(theta.cos(), theta.sin());
            let lower = clearance.lower_bound(p, &heading, cutoff);
            let exact = clearance.at_heading(p, &heading, cutoff);
            prop_assert!(lower <= exact,
                "pose ({}, {}, {theta}): lower bound {lower} > clearance {exact}", p.x, p.y);
            prop_assert!(lower >= 0.0 && exact >= 0.0 && exact <= cutoff);
        }
    }
}

// ---------------------------------------------------------------------------------------
// Decision
// ---------------------------------------------------------------------------------------

fn footprint() -> impl Strategy<Value = Footprint> {
    (0.1..3.0f64, 0.05..1.5f64, 0.0..1.0f64).prop_map(|(l, w, o)| Footprint::new(l, w, o * l))
}

fn mover() -> impl Strategy<Value = Mover> {
    (
        (-20.0..20.0f64, -20.0..20.0f64, -7.0..7.0f64),
        prop_oneof![Just(0.0), 0.0..5.0f64],
        footprint(),
    )
        .prop_map(|((x, y, theta), speed, shape)| Mover::new(Pose2::new(x, y, theta), speed, shape))
}

fn params() -> impl Strategy<Value = DecisionParams> {
    (0.1..5.0f64, 0.0..20.0f64, 0.1..3.0f64, 0.0..0.5f64).prop_map(
        |(critical, band, delta, safety_margin)| DecisionParams {
            ttc_warning: critical + band,
            ttc_critical: critical,
            delta,
            safety_margin,
        },
    )
}

proptest! {
    /// For any pair: the probability is in [0, 1], the TTC is non-negative (or infinite),
    /// the times and windows are non-negative, and the numbers agree with each other
    /// (probability 0 exactly when there is no action; eq. 9's prediction is `ttc < delta`).
    #[test]
    fn assessments_are_consistent(robot in mover(), obstacle in mover(), params in params()) {
        let a = assess(&robot, &obstacle, &params);
        prop_assert!((0.0..=1.0).contains(&a.probability), "{a:?}");
        prop_assert!(a.ttc >= 0.0, "{a:?}");
        prop_assert!(a.ct_robot >= 0.0 && a.ct_obstacle >= 0.0, "{a:?}");
        for w in [a.robot_window, a.obstacle_window, a.contact].into_iter().flatten() {
            prop_assert!(w.entry >= 0.0 && w.exit >= w.entry, "{a:?}");
        }
        prop_assert_eq!(a.probability == 0.0, a.action == Action::None, "{:?}", a);
        prop_assert_eq!(a.collision_predicted, a.ttc < params.delta, "{:?}", a);
        // imminent, or a collision by eq. 9: brake (with a risk at all)
        if a.probability > 0.0 && (a.ttc < params.ttc_critical || a.collision_predicted) {
            prop_assert_eq!(a.action, Action::EmergencyBrake, "{:?}", a);
        }
    }

    /// An obstacle driving straight away from the robot, which does not drive towards it
    /// (its velocity has no component towards the obstacle), far enough that their grown
    /// rectangles' bounding discs are apart: separating, no action, probability 0.
    #[test]
    fn a_separating_pair_needs_no_action(
        (x, y) in (-20.0..20.0f64, -20.0..20.0f64),
        away in 0.0..std::f64::consts::TAU,
        // the robot's heading, relative to `away`, pointing away from the obstacle or across
        relative in std::f64::consts::FRAC_PI_2..(3.0 * std::f64::consts::FRAC_PI_2),
        (robot_speed, obstacle_speed) in (0.0..5.0f64, 0.0..5.0f64),
        (robot_shape, obstacle_shape) in (footprint(), footprint()),
        gap in 0.01..10.0f64,
        params in params(),
    ) {
        let grown = |f: &Footprint| f.reach() + params.safety_margin * std::f64::consts::SQRT_2;
        let distance = grown(&robot_shape) + grown(&obstacle_shape) + gap;
        let robot = Mover::new(Pose2::new(x, y, away + relative), robot_speed, robot_shape);
        let obstacle = Mover::new(
            Pose2::new(x + distance * away.cos(), y + distance * away.sin(), away),
            obstacle_speed,
            obstacle_shape,
        );
        let a = assess(&robot, &obstacle, &params);
        prop_assert_eq!(a.encounter, Encounter::Separating, "{:?}", a);
        prop_assert_eq!(a.action, Action::None, "{:?}", a);
        prop_assert_eq!(a.probability, 0.0, "{:?}", a);
        prop_assert!(a.contact.is_none(), "{:?}", a);
    }
}

// ---------------------------------------------------------------------------------------
// Scenario validation
// ---------------------------------------------------------------------------------------

fn paper_like() -> Value {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/paper_like.json");
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// What a mutation puts in place of a value.
#[derive(Debug, Clone)]
enum Mutation {
    Remove,
    Replace(Value),
}

/// The values a mutation writes: numbers at and past every limit, the non-numbers a JSON
/// writer might produce, and every wrong type.
fn replacement() -> impl Strategy<Value = Value> {
    let special: Vec<Value> = vec![
        json!(0),
        json!(-1),
        json!(1),
        json!(2),
        json!(-0.0),
        json!(0.5),
        json!(1e-308),
        json!(5e-324),
        json!(1e308),
        json!(-1e308),
        json!(1e300),
        json!(9_223_372_036_854_775_807_i64),
        json!(9_223_372_036_854_775_808_u64),
        json!(u64::MAX),
        json!(i64::MIN),
        json!(4_294_967_296_u64),
        json!(1e19),
        json!(1e12),
        json!(100_000),
        json!("NaN"),
        json!("inf"),
        json!("-Infinity"),
        json!("1"),
        json!(""),
        json!(null),
        json!(true),
        json!([]),
        json!([1, 2]),
        json!([[0, 0], [1, 0]]),
        json!({}),
        json!({"x": 1}),
    ];
    prop_oneof![
        prop::sample::select(special),
        any::<f64>()
            .prop_filter("JSON has no non-finite numbers", |v| v.is_finite())
            .prop_map(|v| json!(v)),
        any::<i64>().prop_map(|v| json!(v)),
        (-1e3..1e3f64).prop_map(|v| json!(v)),
        "[a-z_]{0,8}".prop_map(Value::String),
    ]
}

fn mutation() -> impl Strategy<Value = (Vec<usize>, Mutation)> {
    (
        prop::collection::vec(any::<usize>(), 1..6),
        prop_oneof![
            1 => Just(Mutation::Remove),
            4 => replacement().prop_map(Mutation::Replace),
        ],
    )
}

/// Walks `path` into `value` (each step picks a key or an index modulo the size; it stops
/// early at a leaf or an empty container) and mutates what it reaches.
fn apply(value: &mut Value, path: &[usize], mutation: &Mutation) {
    let (&step, rest) = path.split_first().expect("paths are not empty");
    let (container_len, key) = match value {
        Value::Object(map) if !map.is_empty() => {
            let key = map.keys().nth(step % map.len()).unwrap().clone();
            (map.len(), Some(key))
        }
        Value::Array(items) if !items.is_empty() => (items.len(), None),
        _ => {
            // a leaf or an empty container: mutate it in place
            if let Mutation::Replace(new) = mutation {
                *value = new.clone();
            }
            return;
        }
    };
    let go_deeper = !rest.is_empty();
    match (value, key) {
        (Value::Object(map), Some(key)) => {
            if go_deeper && matches!(map[&key], Value::Object(_) | Value::Array(_)) {
                apply(map.get_mut(&key).unwrap(), rest, mutation);
            } else {
                match mutation {
                    Mutation::Remove => {
                        map.remove(&key);
                    }
                    Mutation::Replace(new) => {
                        map.insert(key, new.clone());
                    }
                }
            }
        }
        (Value::Array(items), None) => {
            let index = step % container_len;
            if go_deeper && matches!(items[index], Value::Object(_) | Value::Array(_)) {
                apply(&mut items[index], rest, mutation);
            } else {
                match mutation {
                    Mutation::Remove => {
                        items.remove(index);
                    }
                    Mutation::Replace(new) => items[index] = new.clone(),
                }
            }
        }
        _ => unreachable!(),
    }
}

proptest! {
    /// Any JSON made by one to three mutations of a valid scenario is refused with an
    /// error that names where it went wrong, or accepted; never a panic. An accepted
    /// scenario writes out as JSON that reads back as the same scenario.
    #[test]
    fn mutated_scenarios_are_refused_or_accepted(
        mutations in prop::collection::vec(mutation(), 1..4),
    ) {
        let mut value = paper_like();
        for (path, mutation) in &mutations {
            apply(&mut value, path, mutation);
        }
        let text = serde_json::to_string(&value).unwrap();
        match Scenario::from_json(&text) {
            Ok(scenario) => {
                let again = Scenario::from_json(&scenario.to_json());
                prop_assert!(again.is_ok(), "{text}\nreads back as {again:?}");
                prop_assert_eq!(again.unwrap(), scenario);
            }
            Err(e) => {
                prop_assert!(!e.to_string().is_empty());
            }
        }
        // the same value handed over already parsed, as the Python bindings do
        let _ = Scenario::from_value(value);
    }
}
