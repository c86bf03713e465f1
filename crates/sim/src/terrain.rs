//! Terrain as a vertical profile `z(s)` along the travelled distance `s` (SPEC §10): ISO 8608
//! random roughness, discrete features (tile joints, stones and roots), a sequence of surfaces,
//! and the spatial low-pass of the tyre's contact patch. Left and right wheels get independent
//! roughness; joints span both.

use crate::error::SimError;
use crate::surface::validate_segments;
pub use crate::surface::{Feature, ISO_N0_CYCLES_PER_M, IsoClass, Roughness, Surface};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Exp, Poisson};
use realfft::RealFftPlanner;
use realfft::num_complex::Complex;

/// Which wheel track.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Side {
    /// Left wheels.
    Left = 0,
    /// Right wheels.
    Right = 1,
}

thread_local! {
    // Plans are cached per size: experiments generate many profiles of the same few sizes.
    static PLANNER: std::cell::RefCell<RealFftPlanner<f64>> = std::cell::RefCell::new(RealFftPlanner::new());
}

/// Length over which one surface blends into the next, m.
const TRANSITION_M: f64 = 0.1;
/// Profile before `s = 0` (rear wheels start behind the body's reference point), m.
const MARGIN_M: f64 = 2.0;

/// A generated, contact-filtered road profile for both wheel tracks.
#[derive(Debug, Clone, PartialEq)]
pub struct RoadProfile {
    dx_m: f64,
    z_m: [Vec<f64>; 2],
    /// Mean of the two tracks: what a rigid axle follows.
    z_axle_m: Vec<f64>,
    /// Lug relief of the surface under each grid point, m (`None` if zero everywhere).
    lug_relief_m: Option<Vec<f64>>,
    segment_starts_m: Vec<f64>,
    segment_names: Vec<String>,
}

impl RoadProfile {
    /// Generates the profile of `segments` (start distance, surface; the first must start at
    /// 0 and the starts must increase) over `length_m`, on a grid of `dx_m`, filtered by a
    /// contact patch of `patch_m` (0 for none). A pure function of its arguments and `seed`.
    /// Beyond its length the profile repeats.
    pub fn generate(
        segments: &[(f64, Surface)],
        length_m: f64,
        dx_m: f64,
        patch_m: f64,
        seed: u64,
    ) -> Result<Self, SimError> {
        validate_segments(segments)?;
        if !(dx_m.is_finite() && dx_m > 0.0 && dx_m <= 0.05) {
            return Err(SimError::range("terrain grid dx_m", dx_m, "(0, 0.05] m"));
        }
        if !(length_m.is_finite() && length_m > 0.0 && length_m <= 20_000.0) {
            return Err(SimError::range("terrain length_m", length_m, "(0, 20000] m"));
        }
        if !(patch_m.is_finite() && (0.0..=1.0).contains(&patch_m)) {
            return Err(SimError::range("vehicle.contact_patch_m", patch_m, "[0, 1] m"));
        }
        let points = ((length_m + 2.0 * MARGIN_M) / dx_m).ceil() as usize;
        let m = smooth_size(points.max(64));
        let mut z = [vec![0.0; m], vec![0.0; m]];
        let mut relief = segments.iter().any(|(_, s)| s.lug_relief_m > 0.0).then(|| vec![0.0; m]);
        let ifft = PLANNER.with(|p| p.borrow_mut().plan_fft_inverse(m));
        let s_of = |i: usize| i as f64 * dx_m - MARGIN_M;
        for (k, (start, surface)) in segments.iter().enumerate() {
            let end = segments.get(k + 1).map_or(f64::INFINITY, |(s, _)| *s);
            let layers = segment_layers(seed, k, *start, surface, dx_m, ifft.as_ref());
            if segments.len() == 1 {
                z = layers;
                if let Some(relief) = &mut relief {
                    relief.fill(surface.lug_relief_m);
                }
                break;
            }
            // Blend this segment in over [start − T/2, end + T/2] with linear ramps.
            let weight = |i: usize| {
                let s = s_of(i);
                let rise = if k == 0 { 1.0 } else { ramp((s - start) / TRANSITION_M + 0.5) };
                let fall = if end.is_finite() { 1.0 - ramp((s - end) / TRANSITION_M + 0.5) } else { 1.0 };
                rise * fall
            };
            for (total, layer) in z.iter_mut().zip(&layers) {
                for (i, (zt, zl)) in total.iter_mut().zip(layer).enumerate() {
                    *zt += weight(i) * zl;
                }
            }
            if let Some(relief) = &mut relief {
                for (i, r) in relief.iter_mut().enumerate() {
                    *r += weight(i) * surface.lug_relief_m;
                }
            }
        }
        let taps = (patch_m / dx_m).round() as usize;
        for side in &mut z {
            patch_filter(side, taps);
        }
        let z_axle_m = z[0].iter().zip(&z[1]).map(|(l, r)| 0.5 * (l + r)).collect();
        Ok(Self {
            dx_m,
            z_axle_m,
            z_m: z,
            lug_relief_m: relief,
            segment_starts_m: segments.iter().map(|(s, _)| *s).collect(),
            segment_names: segments.iter().map(|(_, surf)| surf.name.clone()).collect(),
        })
    }

    /// Grid spacing, m.
    pub fn dx_m(&self) -> f64 {
        self.dx_m
    }

    /// The profile samples of one side (grid starts at `s = −2 m`).
    pub fn samples(&self, side: Side) -> &[f64] {
        let [left, right] = &self.z_m;
        match side {
            Side::Left => left,
            Side::Right => right,
        }
    }

    /// Height `z(s)` and slope `dz/ds` of one wheel track at distance `s_m`, by linear
    /// interpolation on the grid.
    pub fn height_and_slope(&self, side: Side, s_m: f64) -> (f64, f64) {
        interpolate(self.samples(side), self.dx_m, s_m)
    }

    /// Height and slope of an axle (the mean of both tracks) at distance `s_m`.
    pub fn axle_height_and_slope(&self, s_m: f64) -> (f64, f64) {
        interpolate(&self.z_axle_m, self.dx_m, s_m)
    }

    /// Lug relief of the surface at distance `s_m`, m.
    pub fn lug_relief_m(&self, s_m: f64) -> f64 {
        self.lug_relief_m.as_ref().map_or(0.0, |r| interpolate(r, self.dx_m, s_m).0)
    }

    /// Index of the surface at distance `s_m`.
    pub fn surface_index(&self, s_m: f64) -> usize {
        self.segment_starts_m.iter().rposition(|start| s_m >= *start).unwrap_or(0)
    }

    /// Names of the surfaces, in order.
    pub fn surface_names(&self) -> &[String] {
        &self.segment_names
    }

    /// Start distances of the surfaces, m.
    pub fn surface_starts_m(&self) -> &[f64] {
        &self.segment_starts_m
    }
}

/// Both sides' profiles of segment `k` (starting at `start` m) over the whole grid: its
/// roughness, then its features, each from its own random stream.
fn segment_layers(
    seed: u64,
    k: usize,
    start: f64,
    surface: &Surface,
    dx_m: f64,
    ifft: &dyn realfft::ComplexToReal<f64>,
) -> [Vec<f64>; 2] {
    let m = ifft.len();
    let mut layers = [vec![0.0; m], vec![0.0; m]];
    for (side, layer) in layers.iter_mut().enumerate() {
        let mut rng = stream(seed, k, side);
        random_profile(&surface.roughness, dx_m, &mut rng, ifft, layer);
    }
    for (f, feature) in surface.features.iter().enumerate() {
        match *feature {
            Feature::Joints { spacing_m, width_m, depth_m } => {
                add_joints(&mut layers, start, (spacing_m, width_m, depth_m), dx_m);
            }
            Feature::Bumps { rate_per_m, mean_height_m, min_length_m, max_length_m } => {
                for (side, layer) in layers.iter_mut().enumerate() {
                    let mut rng = stream(seed, k, 2 + 2 * f + side);
                    add_bumps(layer, dx_m, rate_per_m, mean_height_m, (min_length_m, max_length_m), &mut rng);
                }
            }
        }
    }
    layers
}

/// Joints at `start + j·spacing` over the whole grid (it repeats), across both sides.
fn add_joints(
    layers: &mut [Vec<f64>; 2],
    start: f64,
    (spacing_m, width_m, depth_m): (f64, f64, f64),
    dx_m: f64,
) {
    let m = layers[0].len();
    let first = ((-MARGIN_M - start) / spacing_m).floor() as i64;
    let last = ((m as f64 * dx_m - MARGIN_M - start) / spacing_m).ceil() as i64;
    for j in first..=last {
        let s0 = start + j as f64 * spacing_m;
        let i0 = ((s0 + MARGIN_M) / dx_m).ceil().max(0.0) as usize;
        let i1 = (((s0 + width_m + MARGIN_M) / dx_m).ceil().max(0.0) as usize).min(m);
        for layer in layers.iter_mut() {
            for z in layer.iter_mut().take(i1).skip(i0) {
                *z -= depth_m;
            }
        }
    }
}

/// The smallest `2^a·3^b ≥ n` (an FFT size that transforms fast).
fn smooth_size(n: usize) -> usize {
    let mut best = n.next_power_of_two();
    let mut three = 1;
    while three < best {
        let mut size = three;
        while size < n {
            size *= 2;
        }
        best = best.min(size);
        three *= 3;
    }
    best
}

/// Linear interpolation on a periodic grid starting at `−MARGIN_M`: value and slope.
fn interpolate(z: &[f64], dx_m: f64, s_m: f64) -> (f64, f64) {
    let m = z.len();
    if m == 0 {
        return (0.0, 0.0);
    }
    let x = (s_m + MARGIN_M) / dx_m;
    let floor = x.floor();
    let frac = x - floor;
    let k = floor as i64;
    // The common case needs no modulo.
    let i = if (0..m as i64 - 1).contains(&k) { k as usize } else { k.rem_euclid(m as i64) as usize };
    let j = if i + 1 == m { 0 } else { i + 1 };
    let (Some(&a), Some(&b)) = (z.get(i), z.get(j)) else { return (0.0, 0.0) };
    (a + (b - a) * frac, (b - a) / dx_m)
}

fn ramp(x: f64) -> f64 {
    x.clamp(0.0, 1.0)
}

/// An independent, reproducible random stream for (seed, segment, purpose).
fn stream(seed: u64, segment: usize, purpose: usize) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(((segment as u64) << 32) | purpose as u64);
    rng
}

/// Harmonic superposition on the FFT grid: `z(s) = Σ_k √(2 G_d(n_k) Δn) cos(2π n_k s + φ_k)`,
/// `n_k = k/(M·dx)`, uniform random phases, `k = 1 … M/2 − 1`.
fn random_profile(
    roughness: &Roughness,
    dx_m: f64,
    rng: &mut ChaCha8Rng,
    ifft: &dyn realfft::ComplexToReal<f64>,
    out: &mut [f64],
) {
    let m = out.len();
    let dn = 1.0 / (m as f64 * dx_m);
    let mut spectrum = vec![Complex::new(0.0, 0.0); m / 2 + 1];
    for (k, bin) in spectrum.iter_mut().enumerate().take(m / 2).skip(1) {
        let amplitude = (2.0 * roughness.psd(k as f64 * dn) * dn).sqrt();
        // realfft's inverse sums X_k e^{+iθ} over both halves: X_k = A/2·e^{iφ} gives A·cos.
        *bin = random_unit(rng) * (amplitude / 2.0);
    }
    // Lengths match the plan by construction, so the transform cannot fail.
    if ifft.process(&mut spectrum, out).is_err() {
        out.fill(0.0);
    }
}

/// `e^{iφ}` with `φ` uniform on [0, 2π), by rejection from the square (no trigonometry).
fn random_unit(rng: &mut ChaCha8Rng) -> Complex<f64> {
    loop {
        let (x, y) = (2.0 * rng.random::<f64>() - 1.0, 2.0 * rng.random::<f64>() - 1.0);
        let r2 = x * x + y * y;
        if r2 > 1e-12 && r2 <= 1.0 {
            let inv = r2.sqrt().recip();
            return Complex::new(x * inv, y * inv);
        }
    }
}

fn add_bumps(
    layer: &mut [f64],
    dx_m: f64,
    rate_per_m: f64,
    mean_height_m: f64,
    (min_len, max_len): (f64, f64),
    rng: &mut ChaCha8Rng,
) {
    let length = layer.len() as f64 * dx_m;
    let count = Poisson::new(rate_per_m * length).map_or(0.0, |p| p.sample(rng)) as usize;
    let heights = Exp::new(1.0 / mean_height_m).ok();
    for _ in 0..count {
        let start = rng.random::<f64>() * length;
        let len = min_len + (max_len - min_len) * rng.random::<f64>();
        let h = heights.map_or(mean_height_m, |d| d.sample(rng)).min(5.0 * mean_height_m);
        let first = (start / dx_m) as usize;
        let n = (len / dx_m).ceil() as usize;
        for j in 0..n {
            let s = j as f64 * dx_m / len;
            if let Some(z) = layer.get_mut((first + j) % layer.len()) {
                *z += h * 0.5 * (1.0 - (std::f64::consts::TAU * s).cos());
            }
        }
    }
}

/// The tyre's contact patch: a periodic weighted average over `taps` samples with a Hann
/// (raised-cosine) weight, the shape of a tyre's contact pressure: zero at the patch's edges,
/// highest at its centre. Unlike a flat average it has no spectral nulls at multiples of
/// 1/patch, which would make the ratio's rise with speed artificially abrupt.
fn patch_filter(z: &mut [f64], taps: usize) {
    let m = z.len();
    // A patch longer than the whole profile has nothing to average over.
    if taps <= 1 || taps > m {
        return;
    }
    let weights: Vec<f64> = (0..taps)
        .map(|j| 0.5 - 0.5 * (std::f64::consts::TAU * (j as f64 + 0.5) / taps as f64).cos())
        .collect();
    let norm: f64 = weights.iter().sum();
    let half = taps / 2;
    // The profile is periodic: pad it with its own ends, then convolve without wrapping.
    let mut padded = Vec::with_capacity(m + taps);
    let (Some(tail), Some(head)) = (z.get(m - half..), z.get(..taps - half)) else { return };
    padded.extend_from_slice(tail);
    padded.extend_from_slice(z);
    padded.extend_from_slice(head);
    for (out, window) in z.iter_mut().zip(padded.windows(taps)) {
        *out = window.iter().zip(&weights).map(|(v, w)| v * w).sum::<f64>() / norm;
    }
}
