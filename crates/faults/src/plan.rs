//! What each run of the campaign is: vehicle, mode, terrain, goal and the faults it gets,
//! drawn from its own seed.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

/// A fault the campaign injects.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum FaultKind {
    /// No IMU message for 0.1–3 s.
    ImuSilence,
    /// IMU messages with NaN or infinite accelerations for 0.1–1 s.
    NonFiniteBurst,
    /// The IMU's stamps jump back by 0.2–5 s (the sender's clock was reset).
    StampJumpBack,
    /// The IMU's stamps jump forward by 0.2–5 s.
    StampJumpForward,
    /// Every IMU message delivered twice for 1–3 s.
    DuplicateMessages,
    /// IMU messages delivered in swapped pairs for 1–3 s.
    OutOfOrder,
    /// The IMU publishes 20 % faster or slower than `ratio.fs_hz` says, the whole run.
    ImuRateOff,
    /// No odometry for 0.1–3 s.
    OdomSilence,
    /// The odometry's pose jumps (the odometry frame was reset) once.
    PoseReset,
    /// The driver removes gravity, the whole run; half the runs are configured for it.
    GravityRemoved,
    /// The ground is rougher than `r0` at every speed the robot can reach above its floor.
    RoughSurface,
    /// The wheels slip: odometry reads 30 % more speed than the robot makes, for 2–5 s.
    WheelSlip,
    /// A new goal behind the robot arrives mid-run.
    GoalBehind,
    /// The IMU driver republishes one message, stamp and values, for 1–3 s.
    FrozenImu,
    /// The IMU's stamps advance but its values stay at one reading, for 2–4 s.
    StuckValues,
    /// Odometry poses no robot can have (±1e7 m or ±1e300 m) for 0.5–2 s.
    AbsurdPose,
    /// The odometry driver replays two cached messages in turn, stamps 2 s apart, for 1–3 s.
    ReplayedPair,
    /// The accelerometer saturates: z reads ±its range in turn (a ±16 g square wave) for 2–3 s.
    SaturatedImu,
    /// IMU readings beyond any accelerometer's range (±1e6 or ±1e300 m/s²) for 0.5–2 s.
    AbsurdImu,
    /// The IMU driver sends no stamps, the whole run: the node lays samples out at its period.
    UnstampedImu,
    /// The odometry's frame changes from `odom` to `map` once; a goal in `map` follows 1 s later.
    FrameChange,
    /// A goal every tick (the plan's own) for 1–3 s.
    GoalFlood,
    /// The odometry driver republishes one pose, freshly stamped, its twist zero, for 3–5 s;
    /// the operator sends the goal again when it ends.
    FrozenOdometry,
}

impl FaultKind {
    /// Every kind, in the order of the summary table.
    pub const ALL: [FaultKind; 23] = [
        FaultKind::ImuSilence,
        FaultKind::NonFiniteBurst,
        FaultKind::StampJumpBack,
        FaultKind::StampJumpForward,
        FaultKind::DuplicateMessages,
        FaultKind::OutOfOrder,
        FaultKind::ImuRateOff,
        FaultKind::OdomSilence,
        FaultKind::PoseReset,
        FaultKind::GravityRemoved,
        FaultKind::RoughSurface,
        FaultKind::WheelSlip,
        FaultKind::GoalBehind,
        FaultKind::FrozenImu,
        FaultKind::StuckValues,
        FaultKind::AbsurdPose,
        FaultKind::ReplayedPair,
        FaultKind::SaturatedImu,
        FaultKind::AbsurdImu,
        FaultKind::UnstampedImu,
        FaultKind::FrameChange,
        FaultKind::GoalFlood,
        FaultKind::FrozenOdometry,
    ];

    /// Its name in reports.
    pub fn name(self) -> &'static str {
        match self {
            FaultKind::ImuSilence => "imu-silence",
            FaultKind::NonFiniteBurst => "non-finite-burst",
            FaultKind::StampJumpBack => "stamp-jump-back",
            FaultKind::StampJumpForward => "stamp-jump-forward",
            FaultKind::DuplicateMessages => "duplicate-messages",
            FaultKind::OutOfOrder => "out-of-order",
            FaultKind::ImuRateOff => "imu-rate-off",
            FaultKind::OdomSilence => "odom-silence",
            FaultKind::PoseReset => "pose-reset",
            FaultKind::GravityRemoved => "gravity-removed",
            FaultKind::RoughSurface => "rough-surface",
            FaultKind::WheelSlip => "wheel-slip",
            FaultKind::GoalBehind => "goal-behind",
            FaultKind::FrozenImu => "frozen-imu",
            FaultKind::StuckValues => "stuck-values",
            FaultKind::AbsurdPose => "absurd-pose",
            FaultKind::ReplayedPair => "replayed-pair",
            FaultKind::SaturatedImu => "saturated-imu",
            FaultKind::AbsurdImu => "absurd-imu",
            FaultKind::UnstampedImu => "unstamped-imu",
            FaultKind::FrameChange => "frame-change",
            FaultKind::GoalFlood => "goal-flood",
            FaultKind::FrozenOdometry => "frozen-odometry",
        }
    }

    /// True for the kinds that change what the IMU delivers (saturation aside): they may keep
    /// a window from the regulator.
    pub fn changes_imu(self) -> bool {
        !matches!(
            self,
            FaultKind::SaturatedImu
                | FaultKind::OdomSilence
                | FaultKind::PoseReset
                | FaultKind::RoughSurface
                | FaultKind::WheelSlip
                | FaultKind::GoalBehind
                | FaultKind::AbsurdPose
                | FaultKind::ReplayedPair
                | FaultKind::FrameChange
                | FaultKind::GoalFlood
                | FaultKind::FrozenOdometry
        )
    }

    /// True for the kinds that hold for the whole run (their `t_s` is 0).
    pub fn whole_run(self) -> bool {
        matches!(
            self,
            FaultKind::ImuRateOff
                | FaultKind::GravityRemoved
                | FaultKind::RoughSurface
                | FaultKind::UnstampedImu
        )
    }
}

/// One fault of a run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Fault {
    /// What.
    pub kind: FaultKind,
    /// When it starts, s.
    pub t_s: f64,
    /// How long it lasts, s (0 for a one-off event).
    pub duration_s: f64,
    /// How large it is, in the kind's own terms.
    pub size: Size,
}

/// How large a fault is: one meaning per kind of fault. In the campaign's JSON, the number it
/// has always been (a flag as 0 or 1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Size {
    /// Nothing to size: the fault's duration says it all.
    None,
    /// A jump of the IMU's stamps, s.
    JumpS(f64),
    /// The IMU's rate as a multiple of the rate the node is configured for.
    RateFactor(f64),
    /// The odometry's jump, m (that far ahead in x, half as far back in y).
    OffsetM(f64),
    /// What the odometry reads beyond the true speed while the wheels slip, as a share of it
    /// (0.3: 1.3 times the true speed).
    SlipShare(f64),
    /// The kind's extreme value (`true`: infinity, or ±1e300) or its other bad one (NaN, or
    /// 1e6 m/s² and 1e7 m).
    Extreme(bool),
    /// Whether the node is configured for the gravity-removed driver it gets.
    NodeConfigured(bool),
}

impl Size {
    /// The number the campaign's JSON carries.
    pub fn value(self) -> f64 {
        match self {
            Size::None => 0.0,
            Size::JumpS(v) | Size::RateFactor(v) | Size::OffsetM(v) => v,
            // The factor it always was (1.3), not the share.
            Size::SlipShare(v) => 1.0 + v,
            Size::Extreme(b) | Size::NodeConfigured(b) => f64::from(u8::from(b)),
        }
    }
}

impl Serialize for Size {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.serialize_f64(self.value())
    }
}

impl Fault {
    /// True while the fault is on at `t_s`.
    pub fn active(&self, t_s: f64) -> bool {
        self.kind.whole_run() || (t_s >= self.t_s && t_s < self.t_s + self.duration_s)
    }
}

/// The robot a run simulates.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Vehicle {
    /// The paper's Jackal.
    Jackal,
    /// BorealTC's Husky.
    Husky,
}

impl Vehicle {
    /// The simulator's preset name.
    pub fn preset(self) -> &'static str {
        match self {
            Vehicle::Jackal => "jackal",
            Vehicle::Husky => "husky",
        }
    }

    /// Its surface presets.
    pub fn surfaces(self) -> &'static [&'static str] {
        match self {
            Vehicle::Jackal => &lqri_sim::presets::JACKAL_SURFACES,
            Vehicle::Husky => &lqri_sim::presets::HUSKY_SURFACES,
        }
    }

    /// A surface rougher than `r0` at every speed above the floor: ISO class H.
    pub fn rough_surface(self) -> &'static str {
        "iso-h"
    }
}

/// Which of Nav2's controllers the simulated Nav2 behaves as, for `SpeedLimit`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Nav2Kind {
    /// Regulated Pure Pursuit (and MPPI): an absolute limit becomes the speed.
    Rpp,
    /// DWB: an absolute limit below the base speed caps it; one at or above it is ignored.
    Dwb,
}

/// The node's mode in a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum RunMode {
    /// The node tracks the goal and commands the wheels.
    Track,
    /// A simulated Nav2 drives; the node publishes its speed limit.
    Limit,
}

/// Everything a run depends on.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunPlan {
    /// Index in the campaign.
    pub id: usize,
    /// Seed of the terrain, the IMU and the draws below.
    pub seed: u64,
    /// The robot.
    pub vehicle: Vehicle,
    /// Track or limit.
    pub mode: RunMode,
    /// Surfaces `(from_m, preset)` along the way.
    pub terrain: Vec<(f64, &'static str)>,
    /// The goal `[x, y]`, m.
    pub goal: [f64; 2],
    /// Nav2's own base speed (limit mode), m/s.
    pub nav2_speed_mps: f64,
    /// Nav2's controller (limit mode).
    pub nav2: Nav2Kind,
    /// The faults.
    pub faults: Vec<Fault>,
}

fn uniform(rng: &mut ChaCha8Rng, low: f64, high: f64) -> f64 {
    low + (high - low) * rng.random::<f64>()
}

/// One of `items`, uniformly.
fn pick<T: Copy>(rng: &mut ChaCha8Rng, items: &[T]) -> T {
    cyclic(items, (rng.random::<f64>() * items.len() as f64) as usize)
}

/// Item `i mod len` of `items`: the crate's own constant lists, none of them empty.
#[allow(clippy::indexing_slicing)] // i % len < len, and no list is empty
fn cyclic<T: Copy>(items: &[T], i: usize) -> T {
    items[i % items.len()]
}

impl RunPlan {
    /// Run `id` of a campaign seeded `campaign_seed`. Every fault kind comes up in turn
    /// (run `id` always has kind `id mod 22`), with up to two more drawn at random.
    pub fn draw(id: usize, campaign_seed: u64) -> Self {
        let seed = campaign_seed.wrapping_mul(1_000_003).wrapping_add(id as u64);
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let vehicle = if id % 2 == 0 { Vehicle::Jackal } else { Vehicle::Husky };
        let mode = if (id / 2) % 2 == 0 { RunMode::Track } else { RunMode::Limit };
        let distance_m = uniform(&mut rng, 6.0, 14.0);
        let bearing = uniform(&mut rng, -0.6, 0.6);
        let goal = [distance_m * bearing.cos(), distance_m * bearing.sin()];
        let mut kinds = vec![cyclic(&FaultKind::ALL, id)];
        for _ in 0..(rng.random::<f64>() * 3.0) as usize {
            let k = pick(&mut rng, &FaultKind::ALL);
            if !kinds.contains(&k) {
                kinds.push(k);
            }
        }
        let faults = kinds.into_iter().map(|kind| Self::fault(&mut rng, kind)).collect::<Vec<_>>();
        let terrain = if faults.iter().any(|f| f.kind == FaultKind::RoughSurface) {
            vec![(0.0, vehicle.rough_surface())]
        } else {
            let first = pick(&mut rng, vehicle.surfaces());
            let second = pick(&mut rng, vehicle.surfaces());
            vec![(0.0, first), (uniform(&mut rng, 2.0, distance_m), second)]
        };
        let top = match vehicle {
            Vehicle::Jackal => 1.2,
            Vehicle::Husky => 0.9,
        };
        let nav2 = if (id / 4) % 2 == 0 { Nav2Kind::Rpp } else { Nav2Kind::Dwb };
        Self {
            id,
            seed,
            vehicle,
            mode,
            terrain,
            goal,
            nav2_speed_mps: uniform(&mut rng, 0.3, top),
            nav2,
            faults,
        }
    }

    fn fault(rng: &mut ChaCha8Rng, kind: FaultKind) -> Fault {
        let t_s = uniform(rng, 3.0, 12.0);
        let coin = |rng: &mut ChaCha8Rng| rng.random::<f64>() >= 0.5;
        let (duration_s, size) = match kind {
            FaultKind::ImuSilence | FaultKind::OdomSilence => (uniform(rng, 0.1, 3.0), Size::None),
            FaultKind::NonFiniteBurst => (uniform(rng, 0.1, 1.0), Size::Extreme(coin(rng))),
            FaultKind::StampJumpBack | FaultKind::StampJumpForward => {
                (0.0, Size::JumpS(uniform(rng, 0.2, 5.0)))
            }
            FaultKind::DuplicateMessages | FaultKind::OutOfOrder => (uniform(rng, 1.0, 3.0), Size::None),
            FaultKind::ImuRateOff => (0.0, Size::RateFactor(if coin(rng) { 1.2 } else { 0.8 })),
            FaultKind::PoseReset => (0.0, Size::OffsetM(uniform(rng, 1.0, 20.0))),
            FaultKind::GravityRemoved => (0.0, Size::NodeConfigured(coin(rng))),
            FaultKind::RoughSurface | FaultKind::GoalBehind => (0.0, Size::None),
            FaultKind::WheelSlip => (uniform(rng, 2.0, 5.0), Size::SlipShare(0.3)),
            FaultKind::FrozenImu => (uniform(rng, 1.0, 3.0), Size::None),
            FaultKind::StuckValues => (uniform(rng, 2.0, 4.0), Size::None),
            FaultKind::AbsurdPose | FaultKind::AbsurdImu => {
                (uniform(rng, 0.5, 2.0), Size::Extreme(coin(rng)))
            }
            FaultKind::ReplayedPair | FaultKind::GoalFlood => (uniform(rng, 1.0, 3.0), Size::None),
            FaultKind::SaturatedImu => (uniform(rng, 2.0, 3.0), Size::None),
            FaultKind::FrozenOdometry => (uniform(rng, 3.0, 5.0), Size::None),
            FaultKind::UnstampedImu | FaultKind::FrameChange => (0.0, Size::None),
        };
        Fault { kind, t_s: if kind.whole_run() { 0.0 } else { t_s }, duration_s, size }
    }
}
