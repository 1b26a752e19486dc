//! What a model provides to the FMI layer ([`FmuModel`]): its numbers. The layer
//! ([`super::instance`]) owns the state machine, the argument checks, the FMU states and the
//! logging, and calls a model only with value references, types, lengths, modes and values it
//! has already checked against the model's [`Table`](super::variables::Table).

use super::instance::{EventInfo, FmiError, FmiResult, Log};
use super::variables::Variable;

/// One model behind an FMU instance (Model Exchange or Co-Simulation; the model is told which
/// when it is made).
pub trait FmuModel: Send {
    /// Back to the just-instantiated state: default parameters and start values, t = 0.
    fn reset(&mut self) -> FmiResult;

    /// The model's time [s].
    fn time(&self) -> f64;

    /// Sets the model's time (fmi2SetupExperiment's startTime, Model Exchange's fmi2SetTime).
    fn set_time(&mut self, t: f64) -> FmiResult;

    /// fmi2ExitInitializationMode: checks the parameters set during setup as a whole and
    /// computes the initial state. Returns a line for the log (the initial values).
    fn initialize(&mut self) -> FmiResult<String>;

    /// The value of a real variable (the layer checked that it is one).
    fn get_real(&mut self, v: &Variable) -> FmiResult<f64>;

    /// The value of an enumeration variable (the layer checked that it is one).
    fn get_integer(&mut self, v: &Variable) -> FmiResult<i32> {
        Err(FmiError::error(format!("{} has no integer value", v.name)))
    }

    /// Sets parameters and inputs, all or none (the layer checked that each may be set now and
    /// is finite). `in_setup`: before fmi2ExitInitializationMode, when fixed parameters may
    /// change and the whole set is checked at initialisation.
    fn set_reals(&mut self, values: &[(&Variable, f64)], in_setup: bool) -> FmiResult;

    /// Sets enumeration parameters, all or none (checked as for [`Self::set_reals`]).
    fn set_integers(&mut self, values: &[(&Variable, i32)], in_setup: bool) -> FmiResult {
        let _ = in_setup;
        match values.first() {
            None => Ok(()),
            Some((v, _)) => Err(FmiError::error(format!("{} is not an integer", v.name))),
        }
    }

    /// The continuous states (length checked).
    fn states(&mut self, out: &mut [f64]) -> FmiResult;

    /// Sets the continuous states (length checked, every entry finite).
    fn set_states(&mut self, x: &[f64]) -> FmiResult;

    /// The state derivatives at the current point (length checked).
    fn derivatives(&mut self, out: &mut [f64]) -> FmiResult;

    /// The event indicators at the current point (length checked).
    fn event_indicators(&mut self, out: &mut [f64]) -> FmiResult {
        let _ = out;
        Ok(())
    }

    /// The nominal magnitudes of the states (length checked): 1 unless the model knows better.
    fn nominals(&mut self, out: &mut [f64]) -> FmiResult {
        out.fill(1.0);
        Ok(())
    }

    /// Model Exchange: an integrator step was accepted; `Ok(true)` asks for event mode.
    fn completed_integrator_step(&mut self, log: &Log) -> FmiResult<bool> {
        let _ = log;
        Ok(false)
    }

    /// Model Exchange: one event iteration.
    fn new_discrete_states(&mut self, log: &Log) -> FmiResult<EventInfo> {
        let _ = log;
        Ok(EventInfo::default())
    }

    /// Co-Simulation: advances from the current time `t` by `h` (the layer checked both, and
    /// the stop time) with the inputs held.
    fn do_step(&mut self, t: f64, h: f64, log: &Log) -> FmiResult;

    /// The model's part of an FMU state, as bytes that [`Self::restore`] reads back (also those
    /// of fmi2SerializeFMUstate): everything that determines its future numbers.
    fn save(&mut self) -> FmiResult<Vec<u8>>;

    /// Restores bytes written by [`Self::save`] of the same model and variant; bytes from
    /// outside are checked (nothing non-finite or inconsistent may enter).
    fn restore(&mut self, bytes: &[u8]) -> FmiResult;

    /// Checks bytes as [`Self::restore`] would, without restoring them (fmi2DeSerializeFMUstate).
    fn check_saved(&self, bytes: &[u8]) -> FmiResult;

    /// The directional derivative of each unknown (an output or a state derivative, the layer
    /// checked) at the current point, for the seeds `dx` of the states and `du` of the inputs
    /// (the layer summed the importer's seeds by state and input).
    fn directional_derivative(
        &mut self,
        unknowns: &[&Variable],
        dx: &[f64],
        du: &[f64],
        out: &mut [f64],
    ) -> FmiResult;

    /// A line for the log at fmi2Terminate (counters of the run, for instance).
    fn summary(&self) -> String {
        format!("terminated at t = {}", self.time())
    }
}

/// A reader of the bytes of [`FmuModel::save`]: little-endian numbers, every read checked.
pub struct Reader<'a>(pub &'a [u8]);

impl Reader<'_> {
    fn take(&mut self, n: usize) -> FmiResult<&[u8]> {
        if self.0.len() < n {
            return Err(FmiError::error("serialized FMU state is truncated"));
        }
        let (a, rest) = self.0.split_at(n);
        self.0 = rest;
        Ok(a)
    }

    /// A u64.
    pub fn u64(&mut self) -> FmiResult<u64> {
        let mut b = [0; 8];
        b.copy_from_slice(self.take(8)?);
        Ok(u64::from_le_bytes(b))
    }

    /// An f64.
    pub fn f64(&mut self) -> FmiResult<f64> {
        Ok(f64::from_bits(self.u64()?))
    }

    /// A finite f64, refused by `what` otherwise.
    pub fn finite(&mut self, what: &str) -> FmiResult<f64> {
        let v = self.f64()?;
        if v.is_finite() {
            Ok(v)
        } else {
            Err(FmiError::error(format!(
                "serialized FMU state: {what} = {v} is not finite"
            )))
        }
    }

    /// A byte.
    pub fn u8(&mut self) -> FmiResult<u8> {
        Ok(self.take(1)?[0])
    }

    /// A length-prefixed vector of at most `max` entries.
    pub fn vec(&mut self, max: usize) -> FmiResult<Vec<f64>> {
        let n = self.u64()? as usize;
        if n > max {
            return Err(FmiError::error("serialized FMU state: bad vector length"));
        }
        (0..n).map(|_| self.f64()).collect()
    }

    /// A length-prefixed string of at most `max` bytes.
    pub fn string(&mut self, max: usize) -> FmiResult<String> {
        let n = self.u64()? as usize;
        if n > max {
            return Err(FmiError::error("serialized FMU state: bad string length"));
        }
        String::from_utf8(self.take(n)?.to_vec())
            .map_err(|_| FmiError::error("serialized FMU state: a string is not UTF-8"))
    }

    /// Refuses bytes left over.
    pub fn end(&self) -> FmiResult {
        if self.0.is_empty() {
            Ok(())
        } else {
            Err(FmiError::error("serialized FMU state has trailing bytes"))
        }
    }
}

/// A writer of the bytes of [`FmuModel::save`], for [`Reader`].
#[derive(Debug, Default)]
pub struct Writer(pub Vec<u8>);

impl Writer {
    /// A u64.
    pub fn u64(&mut self, v: u64) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }

    /// An f64.
    pub fn f64(&mut self, v: f64) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }

    /// A byte.
    pub fn u8(&mut self, v: u8) {
        self.0.push(v);
    }

    /// A length-prefixed vector.
    pub fn vec(&mut self, v: &[f64]) {
        self.u64(v.len() as u64);
        for x in v {
            self.f64(*x);
        }
    }

    /// A length-prefixed string.
    pub fn string(&mut self, s: &str) {
        self.u64(s.len() as u64);
        self.0.extend_from_slice(s.as_bytes());
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn writer_and_reader_round_trip_and_refuse_bad_bytes() {
        let mut w = Writer::default();
        w.u64(7);
        w.f64(-2.5);
        w.u8(3);
        w.vec(&[1.0, 2.0]);
        w.string("abc");
        w.f64(f64::NAN);
        let b = w.0;
        let mut r = Reader(&b);
        assert_eq!(r.u64().unwrap(), 7);
        assert_eq!(r.finite("x").unwrap(), -2.5);
        assert_eq!(r.u8().unwrap(), 3);
        assert_eq!(r.vec(2).unwrap(), vec![1.0, 2.0]);
        assert_eq!(r.string(3).unwrap(), "abc");
        let e = r.finite("t").unwrap_err();
        assert!(e.message.contains("t = NaN is not finite"), "{}", e.message);
        r.end().unwrap();
        assert!(Reader(&b[..3]).u64().is_err());
        let mut r = Reader(&b[..]);
        r.u64().unwrap();
        r.f64().unwrap();
        r.u8().unwrap();
        assert!(r.vec(1).is_err(), "a vector longer than allowed");
        assert!(Reader(&b).end().is_err());
    }
}
