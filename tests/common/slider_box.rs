//! The page's slider box (index.html) as a seeded random sample, shared by the coverage test
//! and the benchmarks: `m1, m2, k, U` in [0.1, 5], `f_c` in [0, 0.99] and below `U`, `d` in
//! [0.1, 16]; static friction `f_s = f_c` unless a ratio `f_s / f_c` is set
//! ([`Point::with_static_ratio`]).

#![allow(dead_code)]

use frictopt::{System, SystemParams};

/// SplitMix64: a tiny seeded generator (the sample must be the same on every machine).
pub struct Rng(pub u64);

impl Rng {
    pub fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64
    }
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
}

/// One point of the page's slider box.
#[derive(Debug, Clone, Copy)]
pub struct Point {
    pub m1: f64,
    pub m2: f64,
    pub k: f64,
    pub u: f64,
    pub fc: f64,
    pub d: f64,
    /// `f_s / f_c` (1: the paper's model); `f_s` is kept below `0.99 U`.
    pub fs_ratio: f64,
    /// Damper beside the spring (0: none, the paper's model).
    pub c: f64,
}

impl Point {
    pub fn random(rng: &mut Rng) -> Self {
        let u = rng.range(0.1, 5.0);
        Point { m1: rng.range(0.1, 5.0), m2: rng.range(0.1, 5.0), k: rng.range(0.1, 5.0), u, fc: rng.range(0.0, 0.99f64.min(0.99 * u)), d: rng.range(0.1, 16.0), fs_ratio: 1.0, c: 0.0 }
    }

    /// The same point with static friction `ratio f_c` (capped at `0.99 U`).
    pub fn with_static_ratio(self, ratio: f64) -> Self {
        Point { fs_ratio: ratio, ..self }
    }

    /// The same point with a damper `c` beside the spring.
    pub fn with_damping(self, c: f64) -> Self {
        Point { c, ..self }
    }

    /// The static friction of the point (`None`: equal to `f_c`).
    pub fn static_friction(&self) -> Option<f64> {
        (self.fs_ratio != 1.0).then(|| (self.fs_ratio * self.fc).min(0.99 * self.u).max(self.fc))
    }

    /// A start for a slider path: every slider moved by up to 10% of its range.
    pub fn nearby(&self, rng: &mut Rng) -> Self {
        let mut nudge = |v: f64, lo: f64, hi: f64| (v + 0.1 * (hi - lo) * rng.range(-1.0, 1.0)).clamp(lo, hi);
        let u = nudge(self.u, 0.1, 5.0);
        Point {
            m1: nudge(self.m1, 0.1, 5.0),
            m2: nudge(self.m2, 0.1, 5.0),
            k: nudge(self.k, 0.1, 5.0),
            u,
            fc: nudge(self.fc, 0.0, 0.99).min(0.99 * u),
            d: nudge(self.d, 0.1, 16.0),
            fs_ratio: self.fs_ratio,
            c: self.c,
        }
    }

    pub fn lerp(&self, to: &Point, s: f64) -> Point {
        let l = |a: f64, b: f64| a + (b - a) * s;
        Point { m1: l(self.m1, to.m1), m2: l(self.m2, to.m2), k: l(self.k, to.k), u: l(self.u, to.u), fc: l(self.fc, to.fc), d: l(self.d, to.d), fs_ratio: l(self.fs_ratio, to.fs_ratio), c: l(self.c, to.c) }
    }

    pub fn system(&self) -> System {
        System::new(SystemParams { masses: vec![self.m1, self.m2], stiffness: vec![self.k], damping: if self.c > 0.0 { vec![self.c] } else { vec![] }, friction: self.fc, static_friction: self.static_friction(), u_max: self.u, ..Default::default() })
            .unwrap_or_else(|e| panic!("{self:?}: {e}"))
    }
}

