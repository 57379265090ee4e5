//! Unit tests of the social-force terms, each against a hand-computed value or a property.

use super::*;

#[test]
fn grid_index_is_the_clamped_floor() {
    let floor_index =
        |x: f64, cell: f64, n: usize| ((x / cell).floor().max(0.0) as usize).min(n - 1);
    let xs = [
        -3.7,
        -0.5,
        -1e-300,
        -0.0,
        0.0,
        1e-300,
        0.49,
        0.5,
        0.999_999,
        1.0,
        2.5,
        4.9,
        5.0,
        7.3,
        1e9,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NAN,
    ];
    for x in xs {
        for cell in [0.5, 1.0, 2.5] {
            assert_eq!(
                grid_index(x, cell, 10),
                floor_index(x, cell, 10),
                "x {x}, cell {cell}"
            );
        }
    }
    assert_eq!(grid_index(-0.1, 1.0, 10), 0);
    assert_eq!(grid_index(3.99, 1.0, 10), 3);
    assert_eq!(grid_index(12.0, 1.0, 10), 9);
}

fn close(a: V2, b: V2, tol: f64) -> bool {
    (a[0] - b[0]).abs() < tol && (a[1] - b[1]).abs() < tol
}

#[test]
fn driving_relaxes_towards_desired_velocity() {
    // At rest, desired 1.34 m/s along +x, τ 0.5 s: a = 1.34 / 0.5 = 2.68 m/s² along +x.
    assert!(close(
        driving([1.0, 0.0], 1.34, [0.0, 0.0], 0.5),
        [2.68, 0.0],
        1e-12
    ));
    // Already at the desired velocity: no force.
    assert!(close(
        driving([0.0, 1.0], 1.0, [0.0, 1.0], 0.5),
        [0.0, 0.0],
        1e-12
    ));
}

#[test]
fn ped_repulsion_static_neighbour_is_circular() {
    // A standing neighbour (y = 0): b = |r|, force = V0/σ·exp(−|r|/σ) along r.
    // |r| = 0.6, V0 2.1, σ 0.3: 7·e^−2 = 0.947347…
    let f = ped_repulsion([0.6, 0.0], [0.0, 0.0], 2.1, 0.3);
    let expect = 7.0 * (-2.0f64).exp();
    assert!(close(f, [expect, 0.0], 1e-12), "{f:?}");
}

#[test]
fn ped_repulsion_stronger_in_front_of_a_walker() {
    // β steps 0.5 m towards α: in front (r = 1 m) b = ½√(1.5² − 0.5²) = 0.707 m, behind
    // (r = −1 m) b = ½√(2.5² − 0.5²) = 1.225 m, so α in front is pushed harder.
    let front = ped_repulsion([1.0, 0.0], [0.5, 0.0], 2.1, 0.3);
    let behind = ped_repulsion([-1.0, 0.0], [0.5, 0.0], 2.1, 0.3);
    assert!(front[0] > 0.0 && behind[0] < 0.0);
    assert!(front[0] > -behind[0], "front {front:?} behind {behind:?}");
}

#[test]
fn ped_repulsion_matches_numerical_gradient() {
    let (r, y) = ([0.7, -0.4], [0.9, 0.5]);
    let pot = |r: V2| {
        let s = norm(r) + norm(sub(r, y));
        let b = 0.5 * (s * s - dot(y, y)).sqrt();
        2.1 * (-b / 0.3).exp()
    };
    let h = 1e-6;
    let g = [
        -(pot([r[0] + h, r[1]]) - pot([r[0] - h, r[1]])) / (2.0 * h),
        -(pot([r[0], r[1] + h]) - pot([r[0], r[1] - h])) / (2.0 * h),
    ];
    let f = ped_repulsion(r, y, 2.1, 0.3);
    assert!(close(f, g, 1e-6), "analytic {f:?} numeric {g:?}");
}

#[test]
fn time_to_collision_of_a_head_on_pair() {
    // 4 m apart, closing at 2.6 m/s, radii 0.25 + 0.25: contact after (4 − 0.5)/2.6 s.
    let (tau, _) = time_to_collision([4.0, 0.0], [-2.6, 0.0], 0.5).expect("collide");
    assert!((tau - 3.5 / 2.6).abs() < 1e-12, "{tau}");
    // Walking apart, side by side at the same velocity, missing by more than r: none.
    assert!(time_to_collision([-4.0, 0.0], [-2.6, 0.0], 0.5).is_none());
    assert!(time_to_collision([0.0, 0.6], [0.0, 0.0], 0.5).is_none());
    assert!(time_to_collision([4.0, 0.6], [-2.6, 0.0], 0.5).is_none());
    // Already overlapping: contact's business.
    assert!(time_to_collision([0.3, 0.0], [-1.0, 0.0], 0.5).is_none());
}

#[test]
fn anticipation_is_minus_the_energy_gradient_and_spares_side_by_side_walkers() {
    let (k, t0) = (1.5, 3.0);
    let (x, v, r) = ([3.0, 0.4], [-2.0, -0.1], 0.5);
    let energy = |v: V2| {
        let (tau, _) = time_to_collision(x, v, r).expect("collide");
        k / (tau * tau) * (-tau / t0).exp()
    };
    let h = 1e-6;
    let g = [
        -(energy([v[0] + h, v[1]]) - energy([v[0] - h, v[1]])) / (2.0 * h),
        -(energy([v[0], v[1] + h]) - energy([v[0], v[1] - h])) / (2.0 * h),
    ];
    let f = anticipation(x, v, r, k, t0, 10.0, 1e9);
    assert!(close(f, g, 1e-6), "analytic {f:?} numeric {g:?}");
    // α is above β's path (x has +y): it is pushed up and back.
    assert!(f[0] > 0.0 && f[1] > 0.0, "{f:?}");
    // Companions walking side by side: no relative velocity, no force.
    assert_eq!(
        anticipation([0.0, 0.6], [0.0, 0.0], r, k, t0, 10.0, 20.0),
        [0.0, 0.0]
    );
    // Beyond the horizon, none; the cap holds for an imminent grazing contact.
    assert_eq!(anticipation(x, v, r, k, t0, 1.0, 20.0), [0.0, 0.0]);
    let graze = anticipation([0.6, 0.49], [-1.5, 0.0], r, k, t0, 10.0, 5.0);
    assert!((norm(graze) - 5.0).abs() < 1e-9, "{graze:?}");
}

#[test]
fn fov_weight_halves_behind() {
    let c = (100.0f64).to_radians().cos(); // 200° field of view
    assert_eq!(fov_weight([1.0, 0.0], [1.0, 0.5], c, 0.5), 1.0);
    // 95° off the heading is still inside ±100°.
    let a = 95.0f64.to_radians();
    assert_eq!(fov_weight([1.0, 0.0], [a.cos(), a.sin()], c, 0.5), 1.0);
    assert_eq!(fov_weight([1.0, 0.0], [-1.0, 0.1], c, 0.5), 0.5);
}

#[test]
fn obstacle_repulsion_decays_with_distance() {
    // d = 0.4 m, U0 10, R 0.2: 50·e^−2 = 6.766764… along +y.
    let f = obstacle_repulsion([0.0, 0.4], [0.0, 0.0], 10.0, 0.2);
    assert!(close(f, [0.0, 50.0 * (-2.0f64).exp()], 1e-12), "{f:?}");
    assert_eq!(
        obstacle_repulsion([1.0, 1.0], [1.0, 1.0], 10.0, 0.2),
        [0.0, 0.0]
    );
}

#[test]
fn group_cohesion_pulls_back_stragglers_only() {
    // Centroid 1.5 m ahead, threshold 0.5 m: 1 m beyond it → the full 1 m/s² towards it.
    let f = group_cohesion([0.0, 0.0], [1.5, 0.0], 3, 0.5, 1.0);
    assert!(close(f, [1.0, 0.0], 1e-12), "{f:?}");
    // 0.25 m beyond → a quarter of it.
    let f = group_cohesion([0.0, 0.0], [0.0, 0.75], 2, 0.5, 1.0);
    assert!(close(f, [0.0, 0.25], 1e-12), "{f:?}");
    assert_eq!(
        group_cohesion([0.0, 0.0], [0.4, 0.0], 3, 0.5, 1.0),
        [0.0, 0.0]
    );
    assert_eq!(
        group_cohesion([0.0, 0.0], [3.0, 0.0], 1, 0.5, 1.0),
        [0.0, 0.0]
    );
}

#[test]
fn hold_driving_damps_inside_the_slack_and_returns_beyond() {
    // 0.2 m off the spot (slack 0.3 m), moving at 0.4 m/s: pure damping, −v/τ = −0.8 m/s².
    let a = hold_driving([0.2, 0.0], [0.4, 0.0], 1.3, 0.3, 0.5);
    assert!(close(a, [-0.8, 0.0], 1e-12), "{a:?}");
    // At rest on the spot: no force at all (no dithering).
    assert_eq!(
        hold_driving([0.0, 0.0], [0.0, 0.0], 1.3, 0.3, 0.5),
        [0.0, 0.0]
    );
    // 0.55 m off, at rest: back at (0.55 − 0.3) / 0.5 = 0.5 m/s, a = 0.5 / 0.5 = 1 m/s².
    let a = hold_driving([0.0, -0.55], [0.0, 0.0], 1.3, 0.3, 0.5);
    assert!(close(a, [0.0, -1.0], 1e-12), "{a:?}");
    // Far off: the return speed is capped at v0 (0.5 m/s → a = 1 m/s²).
    let a = hold_driving([5.0, 0.0], [0.0, 0.0], 0.5, 0.3, 0.5);
    assert!(close(a, [1.0, 0.0], 1e-12), "{a:?}");
}

#[test]
fn dead_zone_ignores_weak_pushes_and_is_continuous() {
    assert_eq!(dead_zone([0.9, 1.2], 1.5), [0.0, 0.0]);
    // |a| = 2.5, threshold 1.5: the same direction, length 1.
    assert!(close(dead_zone([1.5, 2.0], 1.5), [0.6, 0.8], 1e-12));
    let just_above = dead_zone([1.5 + 1e-9, 0.0], 1.5);
    assert!(norm(just_above) < 1e-8);
    assert_eq!(dead_zone([3.0, 0.0], 0.0), [3.0, 0.0]);
}

#[test]
fn cap_speed_keeps_direction() {
    let v = cap_speed([3.0, 4.0], 1.3);
    assert!(close(v, [0.78, 1.04], 1e-12));
    assert_eq!(cap_speed([0.3, 0.4], 1.3), [0.3, 0.4]);
}

proptest::proptest! {
    #[test]
    fn static_ped_repulsion_is_antisymmetric(x in -3.0f64..3.0, y in -3.0f64..3.0) {
        proptest::prop_assume!(x.abs() + y.abs() > 1e-3);
        // Two standing pedestrians push each other with equal and opposite forces.
        let a = ped_repulsion([x, y], [0.0, 0.0], 2.1, 0.3);
        let b = ped_repulsion([-x, -y], [0.0, 0.0], 2.1, 0.3);
        proptest::prop_assert!(close(a, scale(b, -1.0), 1e-12));
    }
}
