//! A generic explicit Runge-Kutta step driven by a [`Tableau`], with preallocated stages.

use super::tableau::Tableau;

/// Stage storage for one tableau and one state length; reusable, no allocation per step.
#[derive(Debug, Clone)]
pub struct ExplicitRk {
    tab: &'static Tableau,
    k: Vec<Vec<f64>>,
    tmp: Vec<f64>,
}

impl ExplicitRk {
    /// Stages for `tab` on states of length `n`.
    pub fn new(tab: &'static Tableau, n: usize) -> Self {
        ExplicitRk {
            tab,
            k: vec![vec![0.0; n]; tab.b.len()],
            tmp: vec![0.0; n],
        }
    }

    /// The tableau.
    pub fn tableau(&self) -> &'static Tableau {
        self.tab
    }

    /// Stage derivative `s` of the last step (stage 0 is f at the step's start; for
    /// Dormand-Prince the last stage is f at the step's end).
    pub fn stage(&self, s: usize) -> &[f64] {
        &self.k[s]
    }

    /// One step of size `h` from `(t, y)`: `y_out` gets the solution and, for an embedded
    /// tableau, `err` the error estimate (untouched otherwise). `f(t, y, dy)` is the ODE;
    /// `first`, if given, is `f(t, y)` already evaluated (the first stage, then not asked
    /// of f).
    #[allow(clippy::too_many_arguments)]
    pub fn step<E>(
        &mut self,
        f: &mut impl FnMut(f64, &[f64], &mut [f64]) -> Result<(), E>,
        t: f64,
        y: &[f64],
        h: f64,
        first: Option<&[f64]>,
        y_out: &mut [f64],
        err: &mut [f64],
    ) -> Result<(), E> {
        let tab = self.tab;
        let skip = match first {
            Some(k0) => {
                self.k[0].copy_from_slice(k0);
                1
            }
            None => 0,
        };
        for s in skip..tab.b.len() {
            self.tmp.copy_from_slice(y);
            for (j, &a) in tab.a[s].iter().enumerate() {
                if a != 0.0 {
                    let ha = h * a;
                    for (x, kj) in self.tmp.iter_mut().zip(&self.k[j]) {
                        *x += ha * kj;
                    }
                }
            }
            let (done, rest) = self.k.split_at_mut(s);
            let _ = done;
            f(t + tab.c[s] * h, &self.tmp, &mut rest[0])?;
        }
        y_out.copy_from_slice(y);
        for (s, &b) in tab.b.iter().enumerate() {
            if b != 0.0 {
                let hb = h * b;
                for (x, ks) in y_out.iter_mut().zip(&self.k[s]) {
                    *x += hb * ks;
                }
            }
        }
        if let Some(e) = tab.e {
            err.fill(0.0);
            for (s, &w) in e.iter().enumerate() {
                if w != 0.0 {
                    let hw = h * w;
                    for (x, ks) in err.iter_mut().zip(&self.k[s]) {
                        *x += hw * ks;
                    }
                }
            }
        }
        Ok(())
    }
}
