//! Where the gait's path constraints are sampled: evenly along the swing and double support,
//! plus the points the refined path check adds where a constraint dips between samples.

/// Samples of double support's path constraints per constraint at `samples` of the swing's
/// (half, at least 8).
pub fn double_support_samples(samples: usize) -> usize {
    (samples / 2).max(8)
}

/// Where a path constraint is sampled, as a fraction in `(0, 1)` of its phase: of the swing's
/// time, or of double support's span `u = s+ - s` (rad).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SamplePoint {
    /// A fraction of the swing time, from toe-off.
    Swing(f64),
    /// A fraction of double support's span, from heel strike.
    DoubleSupport(f64),
}

/// Where the path constraints are sampled: `per_constraint` evenly spaced samples of the swing
/// (cell centres) and half as many of double support, plus the points the refined path check
/// added where a constraint dipped between them (the exchange method of semi-infinite
/// programming). Each list holds every sample as a fraction of its phase, in increasing order,
/// so that an evaluation only scales it.
#[derive(Clone, Debug, PartialEq)]
pub struct Sampling {
    per_constraint: usize,
    /// The swing's samples, fractions of the swing time.
    swing: Vec<f64>,
    /// Double support's nodes (both ends included) and cell centres, fractions of its span.
    nodes: Vec<f64>,
    centres: Vec<f64>,
}

impl Sampling {
    /// `n` evenly spaced samples per path constraint (at least 8), nothing added.
    pub fn even(n: usize) -> Self {
        let n = n.max(8);
        let m = double_support_samples(n);
        Sampling {
            per_constraint: n,
            swing: (0..n).map(|k| (k as f64 + 0.5) / n as f64).collect(),
            nodes: (0..m).map(|k| k as f64 / (m - 1) as f64).collect(),
            centres: (0..m).map(|k| (k as f64 + 0.5) / m as f64).collect(),
        }
    }

    /// The evenly spaced samples of the swing per path constraint.
    pub fn per_constraint(&self) -> usize {
        self.per_constraint
    }

    /// The swing's sample times for a swing of `t_end` s, increasing: the cell centres
    /// `(k + 1/2) t_end / n` and the added fractions of `t_end`.
    pub fn swing_times(&self, t_end: f64) -> Vec<f64> {
        self.swing.iter().map(|c| c * t_end).collect()
    }

    /// The swing's samples per path constraint, the added ones included.
    pub fn swing_count(&self) -> usize {
        self.swing.len()
    }

    /// Double support's sample points over a span of `span` rad of `u`, increasing: the nodes
    /// (both ends included) and the cell centres of [`double_support_samples`] even cells, each
    /// with the added fractions of `span`.
    pub fn double_support_points(&self, span: f64) -> (Vec<f64>, Vec<f64>) {
        let scale = |v: &[f64]| v.iter().map(|c| c * span).collect();
        (scale(&self.nodes), scale(&self.centres))
    }

    /// Double support's samples per path constraint, the added ones included.
    pub fn double_support_count(&self) -> usize {
        self.nodes.len()
    }

    /// Adds samples at `point` and splitting the interval between its neighbouring samples
    /// into [`SPLIT`] equal parts, so that a dip between samples shrinks with the square of
    /// the new spacing wherever the optimum moves it within the interval. Points outside
    /// `(0, 1)` or within 1e-9 of a sample are left out, where a row would only repeat another.
    /// Double support's points go to both its nodes and its centres, judged against the nodes.
    /// Returns how many were added.
    pub fn add_around(&mut self, point: SamplePoint) -> usize {
        let (c, lists) = match point {
            SamplePoint::Swing(c) => (c, vec![&mut self.swing]),
            SamplePoint::DoubleSupport(c) => (c, vec![&mut self.nodes, &mut self.centres]),
        };
        if !(c > 0.0 && c < 1.0) {
            return 0;
        }
        let known = lists[0].clone();
        let below = known.iter().copied().filter(|&f| f <= c).fold(0.0, f64::max);
        let above = known.iter().copied().filter(|&f| f >= c).fold(1.0, f64::min);
        let split = (1..SPLIT).map(|j| below + (above - below) * j as f64 / SPLIT as f64);
        let mut new: Vec<f64> = Vec::new();
        for f in std::iter::once(c).chain(split) {
            let seen = known.iter().chain(&new).any(|e| (e - f).abs() < 1e-9);
            if f > 0.0 && f < 1.0 && !seen {
                new.push(f);
            }
        }
        for list in lists {
            list.extend(&new);
            list.sort_by(f64::total_cmp);
        }
        new.len()
    }
}

/// Into how many equal parts [`Sampling::add_around`] splits a dip's interval.
pub const SPLIT: usize = 8;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gait::state::{GaitState, DEFAULT_SAMPLES};

    #[test]
    fn samples_added_around_a_dip_split_its_interval_and_keep_the_order() {
        let mut s = Sampling::even(8);
        // A dip at 0.5 lies between the cell centres 0.4375 and 0.5625: the dip itself is
        // their midpoint, one of the split points, so 7 new samples, not 8.
        assert_eq!(s.add_around(SamplePoint::Swing(0.5)), SPLIT - 1);
        let times = s.swing_times(2.0);
        assert_eq!(times.len(), 8 + SPLIT - 1);
        assert!(times.windows(2).all(|w| w[0] < w[1]), "{times:?}");
        let gaps: Vec<f64> = times.windows(2).map(|w| w[1] - w[0]).collect();
        let split_gap = 2.0 * 0.125 / SPLIT as f64;
        assert_eq!(gaps.iter().filter(|&&g| (g - split_gap).abs() < 1e-12).count(), SPLIT);
        // Again at the same point: nothing new. Outside (0, 1): nothing.
        assert_eq!(s.add_around(SamplePoint::Swing(0.5)), 0);
        assert_eq!(s.add_around(SamplePoint::Swing(1.0)), 0);
        // Double support's points take the additions in both lists; the swing's are unchanged.
        assert_eq!(s.add_around(SamplePoint::DoubleSupport(0.01)), SPLIT);
        let (nodes, centres) = s.double_support_points(1.0);
        assert_eq!((nodes.len(), centres.len()), (8 + SPLIT, 8 + SPLIT));
        assert_eq!(s.double_support_count(), 8 + SPLIT);
        assert_eq!(s.swing_count(), 8 + SPLIT - 1);
        // Setting the samples again removes every addition.
        let mut state = GaitState::default();
        state.add_samples_around(SamplePoint::Swing(0.3));
        state.set_samples(DEFAULT_SAMPLES);
        assert_eq!(state.sampling(), &Sampling::even(DEFAULT_SAMPLES));
    }
}
