//! The statistics of `robot-table`: per figure over the seeds, the mean,
//! its 95 % confidence interval (Student's t) and the worst seed.

/// Two-sided 95 % quantiles of Student's t, t(0.975, df), for df 1..=30
/// (the usual tables' values, three decimals).
const T_975: [f64; 30] = [
    12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, // 1-10
    2.201, 2.179, 2.160, 2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086, // 11-20
    2.080, 2.074, 2.069, 2.064, 2.060, 2.056, 2.052, 2.048, 2.045, 2.042, // 21-30
];

/// t(0.975, df), the quantile of Student's t with `df` degrees of freedom
/// that a two-sided 95 % interval uses: the table for df up to 30, beyond
/// it the Cornish-Fisher expansion around the normal quantile 1.959964
/// (within 0.001 of the exact value there). `None` for df 0.
pub fn t_975(df: u64) -> Option<f64> {
    match df {
        0 => None,
        1..=30 => Some(T_975[df as usize - 1]),
        _ => {
            let z: f64 = 1.959_963_985;
            let n = df as f64;
            let g1 = (z.powi(3) + z) / 4.0;
            let g2 = (5.0 * z.powi(5) + 16.0 * z.powi(3) + 3.0 * z) / 96.0;
            let g3 = (3.0 * z.powi(7) + 19.0 * z.powi(5) + 17.0 * z.powi(3) - 15.0 * z) / 384.0;
            Some(z + g1 / n + g2 / n.powi(2) + g3 / n.powi(3))
        }
    }
}

/// Which way a figure is better: the worst seed is the other end.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Better {
    /// Higher is better (ratios, catches): the worst is the lowest.
    Higher,
    /// Lower is better (losses, stuck episodes, cycles): the worst is the highest.
    Lower,
}

/// One figure over the seeds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Summary {
    /// Seeds with a value.
    pub n: usize,
    /// Mean over them.
    pub mean: f64,
    /// Half the width of the 95 % confidence interval of the mean,
    /// t(0.975, n-1)·s/√n with s the sample standard deviation; `None`
    /// for a single value.
    pub half_width: Option<f64>,
    /// The worst value and its seed (the first such seed on a tie).
    pub worst: (f64, u64),
}

impl Summary {
    /// The summary of `values`, each with its seed; `None` when there are none.
    pub fn of(values: &[(u64, f64)], better: Better) -> Option<Summary> {
        let n = values.len();
        let &first = values.first()?;
        let mean = values.iter().map(|(_, v)| v).sum::<f64>() / n as f64;
        let half_width = t_975(n as u64 - 1).map(|t| {
            let squares: f64 = values.iter().map(|(_, v)| (v - mean).powi(2)).sum();
            let sd = (squares / (n as f64 - 1.0)).sqrt();
            t * sd / (n as f64).sqrt()
        });
        let worse = |a: f64, b: f64| match better {
            Better::Higher => a < b,
            Better::Lower => a > b,
        };
        let (seed, worst) =
            values
                .iter()
                .skip(1)
                .fold(first, |w, &(s, v)| if worse(v, w.1) { (s, v) } else { w });
        Some(Summary {
            n,
            mean,
            half_width,
            worst: (worst, seed),
        })
    }

    /// Whether the 95 % interval of the mean leaves out 0: `Some(true)`
    /// above it, `Some(false)` below, `None` when it holds 0 or there is
    /// no interval (a single value).
    pub fn apart_from_zero(&self) -> Option<bool> {
        let h = self.half_width?;
        (self.mean.abs() > h).then_some(self.mean > 0.0)
    }

    /// `mean ± half-width; worst w (seed s)`, numbers with `decimals`
    /// decimals (`(n=1)` in place of the interval for a single seed).
    pub fn cell(&self, decimals: usize) -> String {
        let interval = match self.half_width {
            Some(h) => format!("± {h:.decimals$}"),
            None => "(n=1)".into(),
        };
        format!(
            "{:.decimals$} {interval}; worst {:.decimals$} (seed {})",
            self.mean, self.worst.0, self.worst.1
        )
    }
}

/// The differences `a - b`, seed by seed, over the seeds both have, in
/// `a`'s order: a paired comparison, whose interval leaves out what the
/// seeds' worlds share.
pub fn paired(a: &[(u64, f64)], b: &[(u64, f64)]) -> Vec<(u64, f64)> {
    a.iter()
        .filter_map(|&(seed, x)| {
            let &(_, y) = b.iter().find(|(s, _)| *s == seed)?;
            Some((seed, x - y))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn t_quantiles_match_the_tables() {
        assert_eq!(t_975(0), None);
        assert_eq!(t_975(1), Some(12.706));
        assert_eq!(t_975(2), Some(4.303));
        assert_eq!(t_975(19), Some(2.093));
        assert_eq!(t_975(30), Some(2.042));
        // Beyond the table: the expansion against the tables' values.
        for (df, exact) in [
            (31, 2.0395),
            (40, 2.0211),
            (60, 2.0003),
            (120, 1.9799),
            (1000, 1.9623),
        ] {
            let t = t_975(df).unwrap();
            assert!(
                (t - exact).abs() < 1e-3,
                "t(0.975, {df}) = {t}, not {exact}"
            );
        }
        // It falls with the degrees of freedom, toward the normal's 1.96.
        let all: Vec<f64> = (1..200).map(|df| t_975(df).unwrap()).collect();
        assert!(all.windows(2).all(|w| w[0] > w[1]), "{all:?}");
        assert!(all[198] > 1.96);
    }

    #[test]
    fn the_interval_is_t_times_the_standard_error() {
        // 1, 2, 3: mean 2, s = 1, t(0.975, 2) = 4.303, half-width 4.303/√3.
        let s = Summary::of(&[(1, 1.0), (2, 2.0), (3, 3.0)], Better::Higher).unwrap();
        assert_eq!(s.n, 3);
        assert_eq!(s.mean, 2.0);
        assert!((s.half_width.unwrap() - 4.303 / 3f64.sqrt()).abs() < 1e-12);
        assert_eq!(s.worst, (1.0, 1));
        // Twenty seeds, values 0.90 and 1.00 alternating: s = 0.0513, mean
        // 0.95, half-width 2.093 * 0.051299 / √20 = 0.024008.
        let twenty: Vec<(u64, f64)> = (1..=20)
            .map(|seed| (seed, if seed % 2 == 0 { 1.0 } else { 0.9 }))
            .collect();
        let s = Summary::of(&twenty, Better::Higher).unwrap();
        assert!((s.mean - 0.95).abs() < 1e-12);
        assert!((s.half_width.unwrap() - 0.024008).abs() < 1e-5, "{s:?}");
        assert_eq!(s.worst, (0.9, 1), "the first of the tied seeds");
    }

    #[test]
    fn the_worst_seed_is_the_bad_end() {
        let values = [(4, 5.0), (9, 2.0), (11, 7.0), (12, 2.0)];
        let low = Summary::of(&values, Better::Higher).unwrap();
        assert_eq!(low.worst, (2.0, 9));
        let high = Summary::of(&values, Better::Lower).unwrap();
        assert_eq!(high.worst, (7.0, 11));
        assert_eq!(Summary::of(&[], Better::Lower), None);
        let one = Summary::of(&[(3, 0.5)], Better::Higher).unwrap();
        assert_eq!((one.half_width, one.worst), (None, (0.5, 3)));
        assert_eq!(one.cell(2), "0.50 (n=1); worst 0.50 (seed 3)");
        assert_eq!(
            low.cell(1),
            format!("4.0 ± {:.1}; worst 2.0 (seed 9)", low.half_width.unwrap())
        );
    }

    #[test]
    fn a_paired_difference_is_apart_from_zero_where_the_rows_overlap() {
        // Two rows whose own intervals overlap widely (the seeds' worlds
        // vary a lot), but one is 0.05 above the other on every seed.
        let b: Vec<(u64, f64)> = (1..=10).map(|s| (s, 0.5 + 0.04 * s as f64)).collect();
        let a: Vec<(u64, f64)> = b.iter().map(|&(s, v)| (s, v + 0.05)).collect();
        let (sa, sb) = (
            Summary::of(&a, Better::Higher).unwrap(),
            Summary::of(&b, Better::Higher).unwrap(),
        );
        assert!(sa.mean - sa.half_width.unwrap() < sb.mean + sb.half_width.unwrap());
        let d = paired(&a, &b);
        assert_eq!(d.len(), 10);
        assert!(d.iter().all(|&(_, v)| (v - 0.05).abs() < 1e-12));
        let mut noisy = d.clone();
        noisy[0].1 = 0.06;
        assert_eq!(
            Summary::of(&noisy, Better::Higher)
                .unwrap()
                .apart_from_zero(),
            Some(true)
        );
        let below: Vec<(u64, f64)> = noisy.iter().map(|&(s, v)| (s, -v)).collect();
        assert_eq!(
            Summary::of(&below, Better::Higher)
                .unwrap()
                .apart_from_zero(),
            Some(false)
        );
        // Around 0: the interval holds it.
        let around = [(1, 0.1), (2, -0.1), (3, 0.05)];
        assert_eq!(
            Summary::of(&around, Better::Higher)
                .unwrap()
                .apart_from_zero(),
            None
        );
        assert_eq!(
            Summary::of(&[(1, 0.3)], Better::Higher)
                .unwrap()
                .apart_from_zero(),
            None,
            "one pair has no interval"
        );
        // Only the seeds both have are paired, in the first one's order.
        assert_eq!(
            paired(&[(3, 1.0), (1, 2.0), (7, 0.0)], &[(1, 0.5), (3, 0.25)]),
            [(3, 0.75), (1, 1.5)]
        );
    }
}
