//! Plane vectors as `[f64; 2]`: the few operations the stages need.

/// A vector in the plane (x, y).
pub type V2 = [f64; 2];

/// a + b
#[inline]
pub fn add(a: V2, b: V2) -> V2 {
    [a[0] + b[0], a[1] + b[1]]
}

/// a - b
#[inline]
pub fn sub(a: V2, b: V2) -> V2 {
    [a[0] - b[0], a[1] - b[1]]
}

/// s a
#[inline]
pub fn scale(s: f64, a: V2) -> V2 {
    [s * a[0], s * a[1]]
}

/// a . b
#[inline]
pub fn dot(a: V2, b: V2) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}

/// z-component of a x b
#[inline]
pub fn cross(a: V2, b: V2) -> f64 {
    a[0] * b[1] - a[1] * b[0]
}

/// z x a: a turned by +90 degrees (the velocity of point a on a unit-rate rotation).
#[inline]
pub fn rot90(a: V2) -> V2 {
    [-a[1], a[0]]
}

/// |a|
#[inline]
pub fn norm(a: V2) -> f64 {
    a[0].hypot(a[1])
}

/// Unit vector at angle phi.
#[inline]
pub fn unit(phi: f64) -> V2 {
    let (s, c) = phi.sin_cos();
    [c, s]
}
