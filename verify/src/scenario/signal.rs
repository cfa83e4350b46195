//! Reference signals: piecewise segments (constant, ramp, tabulated) and their analytic
//! derivatives.

/// One segment of a reference signal, active from `from` (s) until the next segment starts.
#[derive(Clone, Debug, PartialEq)]
pub enum Segment {
    /// η_d = value + rate·(t − from); rate 0 is a constant (a step at `from`).
    Ramp {
        /// Start time, s.
        from: f64,
        /// η_d at `from` (m or rad).
        value: f64,
        /// dη_d/dt (m/s or rad/s).
        rate: f64,
    },
    /// Linear interpolation in the (t, value) points (absolute times, strictly increasing),
    /// held constant before the first and after the last point.
    Table {
        /// Start time, s.
        from: f64,
        /// (t in s, η_d in m or rad), t strictly increasing.
        points: Vec<(f64, f64)>,
    },
}

impl Segment {
    /// Start time of the segment, s.
    pub fn from(&self) -> f64 {
        match self {
            Segment::Ramp { from, .. } | Segment::Table { from, .. } => *from,
        }
    }

    fn eval(&self, t: f64) -> (f64, f64) {
        match self {
            Segment::Ramp { from, value, rate } => (value + rate * (t - from), *rate),
            Segment::Table { points, .. } => {
                let (t0, v0) = points[0];
                let (tn, vn) = points[points.len() - 1];
                if t <= t0 {
                    return (v0, 0.0);
                }
                if t >= tn {
                    return (vn, 0.0);
                }
                // Segment containing t: points[i].0 <= t < points[i+1].0.
                let i = points.partition_point(|p| p.0 <= t).saturating_sub(1);
                let (ta, va) = points[i];
                let (tb, vb) = points[i + 1];
                let slope = (vb - va) / (tb - ta);
                (va + slope * (t - ta), slope)
            }
        }
    }
}

/// A reference signal η_d(t) for one position state: segments sorted by `from` (strictly
/// increasing). Before the first segment's start its value at that start is held.
///
/// Derivatives are analytic within a segment: η̇_d is the ramp rate or the table slope, and
/// η̈_d = 0 everywhere. The Dirac impulses of steps (and kinks) at segment boundaries are
/// ignored: a step in η_d is a step in the error η̃ that the feedback gains act on.
#[derive(Clone, Debug, PartialEq)]
pub struct Reference {
    /// The segments, by increasing `from`.
    pub segments: Vec<Segment>,
}

impl Reference {
    /// The constant signal `value`.
    pub fn constant(value: f64) -> Self {
        Reference {
            segments: vec![Segment::Ramp {
                from: 0.0,
                value,
                rate: 0.0,
            }],
        }
    }

    /// (η_d, η̇_d, η̈_d) at time t.
    pub fn sample(&self, t: f64) -> (f64, f64, f64) {
        let i = self.segments.partition_point(|s| s.from() <= t);
        let (v, dv) = if i == 0 {
            let s = &self.segments[0];
            (s.eval(s.from()).0, 0.0)
        } else {
            self.segments[i - 1].eval(t)
        };
        (v, dv, 0.0)
    }
}

/// Disturbance on one DOF, a body-frame generalized force (N or N·m), Eq. 29:
/// d(t) = constant + amplitude·cos(omega·t + phase).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Disturbance {
    /// The constant part, N or N·m.
    pub constant: f64,
    /// The amplitude of the cosine, N or N·m.
    pub amplitude: f64,
    /// rad/s.
    pub omega: f64,
    /// rad.
    pub phase: f64,
}

impl Disturbance {
    /// d(t).
    pub fn at(&self, t: f64) -> f64 {
        self.constant + self.amplitude * (self.omega * t + self.phase).cos()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn steps_ramps_tables() {
        let r = Reference {
            segments: vec![
                Segment::Ramp {
                    from: 0.0,
                    value: 5.0,
                    rate: 0.0,
                },
                Segment::Ramp {
                    from: 40.0,
                    value: 2.0,
                    rate: 0.5,
                },
                Segment::Table {
                    from: 80.0,
                    points: vec![(80.0, 1.0), (90.0, 3.0)],
                },
            ],
        };
        assert_eq!(r.sample(0.0), (5.0, 0.0, 0.0));
        assert_eq!(r.sample(39.999), (5.0, 0.0, 0.0));
        assert_eq!(r.sample(40.0), (2.0, 0.5, 0.0));
        assert_eq!(r.sample(42.0), (3.0, 0.5, 0.0));
        assert_eq!(r.sample(85.0), (2.0, 0.2, 0.0));
        assert_eq!(r.sample(100.0), (3.0, 0.0, 0.0));
        let late = Reference {
            segments: vec![Segment::Ramp {
                from: 10.0,
                value: 1.0,
                rate: 2.0,
            }],
        };
        assert_eq!(late.sample(0.0), (1.0, 0.0, 0.0));
        let d = Disturbance {
            constant: 5.0,
            amplitude: 10.0,
            omega: 0.2,
            phase: 0.0,
        };
        assert!((d.at(std::f64::consts::PI / 0.2) - (-5.0)).abs() < 1e-12);
    }
}
