//! The social-force terms (Helbing & Molnár 1995; anticipation after Karamouzas et al. 2014), each a small pure function of plain
//! vectors so it can be tested on its own. Accelerations in m/s² (unit mass).

/// A 2-D vector in metres (or m/s, m/s²).
pub type V2 = [f64; 2];

#[inline]
pub fn add(a: V2, b: V2) -> V2 {
    [a[0] + b[0], a[1] + b[1]]
}
#[inline]
pub fn sub(a: V2, b: V2) -> V2 {
    [a[0] - b[0], a[1] - b[1]]
}
#[inline]
pub fn scale(a: V2, k: f64) -> V2 {
    [a[0] * k, a[1] * k]
}
#[inline]
pub fn dot(a: V2, b: V2) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}
#[inline]
pub fn norm(a: V2) -> f64 {
    (a[0] * a[0] + a[1] * a[1]).sqrt()
}
/// The unit vector of `a`, or zero for a (near) zero vector.
#[inline]
pub fn unit(a: V2) -> V2 {
    let n = norm(a);
    if n > 1e-12 {
        scale(a, 1.0 / n)
    } else {
        [0.0, 0.0]
    }
}

/// The grid column (or row) of the offset `x / cell` along an axis of `n` cells, clamped to
/// `0..n`: `floor(x / cell)` for the cells inside, 0 below (and for NaN), `n − 1` above.
/// Truncation equals the floor on the non-negative values left after `max(0)`, and it compiles
/// to one instruction where `f64::floor` is a libm call on baseline x86-64 (no SSE4.1 `roundsd`),
/// called for every agent and neighbour lookup of every step: same indices, no call.
#[inline]
pub fn grid_index(x: f64, cell: f64, n: usize) -> usize {
    ((x / cell).max(0.0) as usize).min(n - 1)
}

/// Driving term: relax the velocity `v` towards the desired one, `v0` along the unit direction
/// `e`, within the relaxation time `tau_s`: `(v0·e − v) / τ`.
#[inline]
pub fn driving(e: V2, v0: f64, v: V2, tau_s: f64) -> V2 {
    scale(sub(scale(e, v0), v), 1.0 / tau_s)
}

/// Pedestrian repulsion of agent β on α with the elliptical potential of Helbing & Molnár:
/// `V(b) = V0·exp(−b/σ)`, where the semi-minor axis `b` of the ellipse through α with foci at β
/// and β's next step `y = v_β·Δt` is `2b = √((|r| + |r − y|)² − |y|²)`, `r = r_α − r_β`.
/// Returns `−∇_r V = (V0/σ)·exp(−b/σ)·∂b/∂r` (pointing away from β). `step` is `v_β·Δt`.
#[inline]
pub fn ped_repulsion(r: V2, step: V2, v0_m2_s2: f64, sigma_m: f64) -> V2 {
    ped_repulsion_normed(r, norm(r), step, norm(step), v0_m2_s2, sigma_m)
}

/// [`ped_repulsion`] with the lengths `nr = |r|` and `ny = |step|` already known: the steering
/// loop has `|r|` from the pair's distance check and each neighbour's `|step|` from once per
/// step, instead of two more square roots per pair (the same bits: `norm` is one expression).
#[inline]
pub fn ped_repulsion_normed(r: V2, nr: f64, step: V2, ny: f64, v0_m2_s2: f64, sigma_m: f64) -> V2 {
    if nr < 1e-9 {
        return [0.0, 0.0];
    }
    let ry = sub(r, step);
    let nry = norm(ry);
    let s = nr + nry;
    let b = 0.5 * (s * s - ny * ny).max(0.0).sqrt();
    if b < 1e-9 {
        return [0.0, 0.0];
    }
    // ∂b/∂r = (|r| + |r−y|) / (4b) · (r/|r| + (r−y)/|r−y|)
    let mut grad = scale(r, 1.0 / nr);
    if nry > 1e-9 {
        grad = add(grad, scale(ry, 1.0 / nry));
    }
    let k = v0_m2_s2 / sigma_m * (-b / sigma_m).exp() * s / (4.0 * b);
    scale(grad, k)
}

/// Time to collision of two discs (Karamouzas, Skinner & Guy 2014): the first `t ≥ 0` at which
/// `|x + v·t| = r`, for `x = x_α − x_β`, `v = v_α − v_β` and the summed radii `r`; `None` when
/// they never touch on their current velocities or already overlap (contact, not anticipation,
/// handles that). Also returns the discriminant's root `√D` (for the force's gradient).
#[inline]
pub fn time_to_collision(x: V2, v: V2, r: f64) -> Option<(f64, f64)> {
    let c = dot(x, x) - r * r;
    let a = dot(v, v);
    // b > 0: approaching.
    let b = -dot(x, v);
    if c <= 0.0 || a < 1e-12 || b <= 0.0 {
        return None;
    }
    let disc = b * b - a * c;
    if disc <= 0.0 {
        return None;
    }
    let sd = disc.sqrt();
    let tau = (b - sd) / a;
    (tau > 0.0).then_some((tau, sd))
}

/// Anticipatory avoidance, the power law of Karamouzas et al. (2014, PRL 113, 238701): the
/// interaction energy `E(τ) = k/τ² · exp(−τ/τ0)` of the time to collision `τ`
/// ([`time_to_collision`]), and the avoidance acceleration `−∇_v E`. With `∇_v τ = τ(x + vτ)/√D`
/// it is `k·exp(−τ/τ0)·(2/τ + 1/τ0)·(x + vτ)/(τ√D)`: along the relative position at the moment
/// of contact, away from it, strong for imminent collisions and vanishing for pairs that walk
/// side by side (no relative velocity, no collision) or apart. Zero beyond `horizon_s`; the
/// magnitude is capped at `max_m_s2` (the energy diverges at grazing contacts, √D → 0).
#[inline]
pub fn anticipation(
    x: V2,
    v: V2,
    r: f64,
    k_m2_s2: f64,
    t0_s: f64,
    horizon_s: f64,
    max_m_s2: f64,
) -> V2 {
    let Some((tau, sd)) = time_to_collision(x, v, r) else {
        return [0.0, 0.0];
    };
    if tau > horizon_s {
        return [0.0, 0.0];
    }
    let at_contact = add(x, scale(v, tau));
    let k = k_m2_s2 * (-tau / t0_s).exp() * (2.0 / tau + 1.0 / t0_s) / (tau * sd);
    let f = scale(at_contact, k);
    let n = norm(f);
    if n > max_m_s2 {
        scale(f, max_m_s2 / n)
    } else {
        f
    }
}

/// Field-of-view weight: 1 when the other pedestrian (in direction `to_other` from α) lies
/// within ±fov/2 of α's heading `e`, else `outside`. `cos_half_fov` = cos(fov/2).
#[inline]
pub fn fov_weight(e: V2, to_other: V2, cos_half_fov: f64, outside: f64) -> f64 {
    fov_weight_normed(e, norm(e), to_other, norm(to_other), cos_half_fov, outside)
}

/// [`fov_weight`] with `ne = |e|` and `n_other = |to_other|` already known (the heading's
/// length once per walker, the distance once per pair).
#[inline]
pub fn fov_weight_normed(
    e: V2,
    ne: f64,
    to_other: V2,
    n_other: f64,
    cos_half_fov: f64,
    outside: f64,
) -> f64 {
    if dot(e, to_other) >= n_other * ne * cos_half_fov {
        1.0
    } else {
        outside
    }
}

/// Obstacle repulsion from the obstacle's nearest point `nearest`, for an agent centred at `p`:
/// `U(d) = U0·exp(−d/R)` with `d = |p − nearest|`; returns `−∇U = (U0/R)·exp(−d/R)·n`, `n` the unit
/// vector from the obstacle to the agent. Zero when the agent sits on the point (no direction).
#[inline]
pub fn obstacle_repulsion(p: V2, nearest: V2, u0_m2_s2: f64, r_m: f64) -> V2 {
    let d = sub(p, nearest);
    let nd = norm(d);
    if nd < 1e-9 {
        return [0.0, 0.0];
    }
    scale(d, u0_m2_s2 / r_m * (-nd / r_m).exp() / nd)
}

/// Group cohesion (after Moussaïd et al. 2010): a walker of a group of `n` is pulled towards the
/// group's centroid `c` once farther than `threshold_m`, with `strength_m_s2` per metre beyond
/// it, capped at one `strength_m_s2`. Zero for a lone walker or inside the threshold.
#[inline]
pub fn group_cohesion(p: V2, c: V2, n: usize, threshold_m: f64, strength_m_s2: f64) -> V2 {
    let d = sub(c, p);
    let nd = norm(d);
    if n < 2 || nd <= threshold_m {
        return [0.0, 0.0];
    }
    scale(d, strength_m_s2 * (nd - threshold_m).min(1.0) / nd)
}

/// Driving term of a standing agent (a standing group's member, a dwelling or pausing walker)
/// whose spot lies `offset` away: within `slack_m` of it, only damping towards rest (`−v / τ`),
/// so a small nudge is not pulled back and nobody rocks about the spot; farther, a return to
/// the spot at `(|offset| − slack) / τ`, at most `v0`.
#[inline]
pub fn hold_driving(offset: V2, v: V2, v0: f64, slack_m: f64, tau_s: f64) -> V2 {
    let d = norm(offset);
    if d <= slack_m {
        return scale(v, -1.0 / tau_s);
    }
    driving(unit(offset), v0.min((d - slack_m) / tau_s), v, tau_s)
}

/// Dead zone: `a` shortened by `threshold` (zero when weaker). A standing agent ignores the
/// steady pushes of its neighbours and the obstacles it stands by, and yields only to real ones
/// (someone squeezing past), without a jump at the threshold.
#[inline]
pub fn dead_zone(a: V2, threshold: f64) -> V2 {
    let n = norm(a);
    if n <= threshold {
        [0.0, 0.0]
    } else {
        scale(a, (n - threshold) / n)
    }
}

/// Caps a velocity at `v_max` (keeping its direction).
#[inline]
pub fn cap_speed(v: V2, v_max: f64) -> V2 {
    let n = norm(v);
    if n > v_max { scale(v, v_max / n) } else { v }
}

#[cfg(test)]
mod tests;
