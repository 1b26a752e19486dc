//! Butcher tableaux as constants. The integrators know no physics.

use std::f64::consts::SQRT_2;

/// An explicit Runge-Kutta method: `a` strictly lower triangular (row i has i entries).
#[derive(Debug)]
pub struct Tableau {
    /// Stage coefficients.
    pub a: &'static [&'static [f64]],
    /// Weights of the solution.
    pub b: &'static [f64],
    /// Stage times.
    pub c: &'static [f64],
    /// Weights of the error estimate (solution minus embedded solution), if embedded.
    pub e: Option<&'static [f64]>,
    /// Order of the error estimate's lower solution plus one (for step control).
    pub order: u32,
}

/// Classical fourth-order Runge-Kutta.
pub const RK4: Tableau = Tableau {
    a: &[&[], &[0.5], &[0.0, 0.5], &[0.0, 0.0, 1.0]],
    b: &[1.0 / 6.0, 1.0 / 3.0, 1.0 / 3.0, 1.0 / 6.0],
    c: &[0.0, 0.5, 0.5, 1.0],
    e: None,
    order: 4,
};

const G1: f64 = (SQRT_2 - 1.0) / 2.0;
const G2: f64 = (2.0 - SQRT_2) / 2.0;
const G3: f64 = -SQRT_2 / 2.0;
const G4: f64 = 1.0 + SQRT_2 / 2.0;

/// Runge-Kutta-Gill (Gill 1951), the chapter's integrator: fourth order, sqrt(2) weights.
pub const RK_GILL: Tableau = Tableau {
    a: &[&[], &[0.5], &[G1, G2], &[0.0, G3, G4]],
    b: &[
        1.0 / 6.0,
        (2.0 - SQRT_2) / 6.0,
        (2.0 + SQRT_2) / 6.0,
        1.0 / 6.0,
    ],
    c: &[0.0, 0.5, 0.5, 1.0],
    e: None,
    order: 4,
};

/// Dormand-Prince 5(4): fifth-order solution, fourth-order embedded error estimate.
pub const DOPRI5: Tableau = Tableau {
    a: &[
        &[],
        &[1.0 / 5.0],
        &[3.0 / 40.0, 9.0 / 40.0],
        &[44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0],
        &[
            19372.0 / 6561.0,
            -25360.0 / 2187.0,
            64448.0 / 6561.0,
            -212.0 / 729.0,
        ],
        &[
            9017.0 / 3168.0,
            -355.0 / 33.0,
            46732.0 / 5247.0,
            49.0 / 176.0,
            -5103.0 / 18656.0,
        ],
        &[
            35.0 / 384.0,
            0.0,
            500.0 / 1113.0,
            125.0 / 192.0,
            -2187.0 / 6784.0,
            11.0 / 84.0,
        ],
    ],
    b: &[
        35.0 / 384.0,
        0.0,
        500.0 / 1113.0,
        125.0 / 192.0,
        -2187.0 / 6784.0,
        11.0 / 84.0,
        0.0,
    ],
    c: &[0.0, 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0, 1.0, 1.0],
    e: Some(&[
        35.0 / 384.0 - 5179.0 / 57600.0,
        0.0,
        500.0 / 1113.0 - 7571.0 / 16695.0,
        125.0 / 192.0 - 393.0 / 640.0,
        -2187.0 / 6784.0 + 92097.0 / 339200.0,
        11.0 / 84.0 - 187.0 / 2100.0,
        -1.0 / 40.0,
    ]),
    order: 5,
};

#[cfg(test)]
mod tests {
    use super::*;

    fn check(t: &Tableau) {
        assert!((t.b.iter().sum::<f64>() - 1.0).abs() < 1e-14);
        for (i, row) in t.a.iter().enumerate() {
            assert_eq!(row.len(), i);
            assert!((row.iter().sum::<f64>() - t.c[i]).abs() < 1e-14, "row {i}");
        }
        // Order conditions up to 4: sum b c = 1/2, b c^2 = 1/3, b c^3 = 1/4, b a c = 1/6.
        let bc: f64 = t.b.iter().zip(t.c).map(|(b, c)| b * c).sum();
        let bc2: f64 = t.b.iter().zip(t.c).map(|(b, c)| b * c * c).sum();
        let bc3: f64 = t.b.iter().zip(t.c).map(|(b, c)| b * c * c * c).sum();
        let bac: f64 =
            t.a.iter()
                .enumerate()
                .map(|(i, row)| t.b[i] * row.iter().zip(t.c).map(|(a, c)| a * c).sum::<f64>())
                .sum();
        assert!((bc - 0.5).abs() < 1e-14 && (bc2 - 1.0 / 3.0).abs() < 1e-14);
        assert!((bc3 - 0.25).abs() < 1e-14 && (bac - 1.0 / 6.0).abs() < 1e-14);
    }

    #[test]
    fn tableaux_satisfy_order_conditions() {
        check(&RK4);
        check(&RK_GILL);
        check(&DOPRI5);
        let e = DOPRI5.e.unwrap();
        assert!(e.iter().sum::<f64>().abs() < 1e-15);
    }
}
