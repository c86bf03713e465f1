//! A second source of speed for a log: BorealTC's wheel file, or odometry in an MCAP file; and
//! the mean speed over each ratio window.

use lqri_core::{DiffDrive, WheelSpeeds};
use lqri_msgs::{Message, Odometry, decode};

use crate::csv_log::{CsvColumns, LineLimit, read_csv};
use crate::error::LogError;
use crate::mcap_in::with_offset;

/// Speed samples in time order: time, s, forward speed, m/s, and yaw rate, rad/s. Built by
/// [`SpeedTrack::new`], which sorts and drops what cannot be used, and counts both.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SpeedTrack {
    time_s: Vec<f64>,
    speed_mps: Vec<f64>,
    yaw_rate_radps: Vec<f64>,
    /// Samples dropped for a non-finite stamp, speed or yaw rate.
    pub rejected: u64,
    /// Samples stamped before the one read before them (the track is sorted).
    pub out_of_order: u64,
}

/// A log's median speed above this, m/s, is in another unit (mm/s gives 1000 times m/s):
/// 72 km/h, beyond any ground robot this controller is for.
pub const MAX_GROUND_SPEED_MPS: f64 = 20.0;

/// Track width of BorealTC's robot, a Clearpath Husky A200, m: turns the wheel file's
/// `velR − velL` into a yaw rate.
pub const BOREALTC_TRACK_M: f64 = 0.555;

/// BorealTC's Husky as the core's differential drive.
const BOREALTC_DRIVE: DiffDrive = match DiffDrive::new(BOREALTC_TRACK_M) {
    Ok(d) => d,
    Err(_) => panic!("the Husky's track width is a valid width"),
};

impl SpeedTrack {
    /// One track of several read one after the other (a bag split into files), with their
    /// counts added up.
    pub fn joined(tracks: &[SpeedTrack]) -> Self {
        let cat = |f: fn(&SpeedTrack) -> &Vec<f64>| -> Vec<f64> {
            tracks.iter().flat_map(|t| f(t).iter().copied()).collect()
        };
        let mut out = Self::new(&cat(|t| &t.time_s), &cat(|t| &t.speed_mps), &cat(|t| &t.yaw_rate_radps));
        out.rejected += tracks.iter().map(|t| t.rejected).sum::<u64>();
        out.out_of_order += tracks.iter().map(|t| t.out_of_order).sum::<u64>();
        out
    }

    /// The track of these samples, in any order: a sample with a non-finite stamp, speed or
    /// yaw rate is dropped and counted, the rest sorted by time (stable, so equal stamps keep
    /// the order they were read in).
    pub fn new(time_s: &[f64], speed_mps: &[f64], yaw_rate_radps: &[f64]) -> Self {
        let mut samples: Vec<(f64, f64, f64)> = Vec::with_capacity(time_s.len());
        let (mut rejected, mut out_of_order) = (0, 0);
        for ((&t, &v), &w) in time_s.iter().zip(speed_mps).zip(yaw_rate_radps) {
            if !(t.is_finite() && v.is_finite() && w.is_finite()) {
                rejected += 1;
                continue;
            }
            if samples.last().is_some_and(|&(last, _, _)| t < last) {
                out_of_order += 1;
            }
            samples.push((t, v, w));
        }
        samples.sort_by(|a, b| a.0.total_cmp(&b.0));
        Self {
            time_s: samples.iter().map(|s| s.0).collect(),
            speed_mps: samples.iter().map(|s| s.1).collect(),
            yaw_rate_radps: samples.iter().map(|s| s.2).collect(),
            rejected,
            out_of_order,
        }
    }

    /// The track, or an error naming `file` when its median speed is beyond
    /// [`MAX_GROUND_SPEED_MPS`]: speeds in mm/s (or any unit but m/s) would otherwise be read
    /// as a robot at hundreds of m/s, and a tuning or a replay built on them.
    pub fn plausible(self, file: &str) -> Result<Self, LogError> {
        let mut speeds: Vec<f64> = self.speed_mps.iter().map(|v| v.abs()).collect();
        speeds.sort_unstable_by(f64::total_cmp);
        let median = speeds.get(speeds.len() / 2).copied().unwrap_or(0.0);
        if median > MAX_GROUND_SPEED_MPS {
            return Err(LogError::Implausible {
                file: file.to_owned(),
                message: format!(
                    "median speed {} m/s, beyond the {MAX_GROUND_SPEED_MPS} m/s of any ground robot: the speeds must be in m/s",
                    lqri_core::error::measured(median, 4)
                ),
            });
        }
        Ok(self)
    }

    /// Samples kept.
    pub fn len(&self) -> usize {
        self.time_s.len()
    }

    /// True when no sample was kept.
    pub fn is_empty(&self) -> bool {
        self.time_s.is_empty()
    }

    /// The indices of the samples stamped in `[t0, t1)`: two binary searches, so a window
    /// costs O(log n) however long the log.
    fn between(&self, t0: f64, t1: f64) -> std::ops::Range<usize> {
        let lo = self.time_s.partition_point(|&t| t < t0);
        let hi = self.time_s.partition_point(|&t| t < t1).max(lo);
        lo..hi
    }

    /// The speeds and yaw rates of the samples stamped in `[t0, t1)` and of up to one more on
    /// either side, and where the ones inside are among them.
    pub fn samples_around(&self, t0: f64, t1: f64) -> (&[f64], &[f64], std::ops::Range<usize>) {
        let inside = self.between(t0, t1);
        let from = inside.start.saturating_sub(1);
        let to = (inside.end + 1).min(self.time_s.len());
        let inner = inside.start - from..inside.end - from;
        (
            self.speed_mps.get(from..to).unwrap_or_default(),
            self.yaw_rate_radps.get(from..to).unwrap_or_default(),
            inner,
        )
    }

    /// Mean speed of the samples stamped in `[t0, t1)`, or `None` if there are none.
    pub fn mean_between(&self, t0: f64, t1: f64) -> Option<f64> {
        let span = self.speed_mps.get(self.between(t0, t1)).unwrap_or_default();
        (!span.is_empty()).then(|| span.iter().sum::<f64>() / span.len() as f64)
    }

    /// Smallest and largest speed, and largest |yaw rate|, of the samples in `[t0, t1)`, or
    /// `None` if there are none.
    pub fn range_between(&self, t0: f64, t1: f64) -> Option<(f64, f64, f64)> {
        let span = self.between(t0, t1);
        let speeds = self.speed_mps.get(span.clone()).unwrap_or_default();
        let turns = self.yaw_rate_radps.get(span).unwrap_or_default();
        let first = *speeds.first()?;
        Some(speeds.iter().zip(turns).fold((first, first, 0.0f64), |(lo, hi, turn), (&v, &w)| {
            (lo.min(v), hi.max(v), turn.max(w.abs()))
        }))
    }
}

/// Body speed `(velL + velR)/2` and yaw rate `(velR − velL)/w` from a BorealTC `pro_XX.csv`
/// (`time,curL,curR,velL,velR`), with the Husky's track width `w`.
/// Read as the IMU's CSV is, as a stream with its line length bounded: never whole.
pub fn read_wheels_csv(text: impl std::io::Read, source: &str) -> Result<SpeedTrack, LogError> {
    let limited = LineLimit::new(std::io::BufReader::new(text));
    let CsvColumns { time_s, signals, .. } = read_csv(limited, source, "time", &["velL", "velR"])?;
    let [left, right] = signals.as_slice() else {
        return Err(LogError::Empty { file: source.to_owned() });
    };
    let twists: Vec<lqri_core::Twist2> = left
        .iter()
        .zip(right)
        .map(|(&left_mps, &right_mps)| BOREALTC_DRIVE.twist(WheelSpeeds { left_mps, right_mps }))
        .collect();
    let speed_mps: Vec<f64> = twists.iter().map(|t| t.linear_mps).collect();
    let yaw_rate_radps: Vec<f64> = twists.iter().map(|t| t.angular_radps).collect();
    SpeedTrack::new(&time_s, &speed_mps, &yaw_rate_radps).plausible(source)
}

/// `twist.twist.linear.x` and `angular.z` of the `nav_msgs/msg/Odometry` messages on `topic`
/// (or on the first Odometry topic), stamped by their headers.
pub fn read_mcap_odometry(bytes: &[u8], source: &str, topic: Option<&str>) -> Result<SpeedTrack, LogError> {
    let err = |message: String| LogError::Mcap { file: source.to_owned(), message };
    let stream = crate::mcap_in::message_stream(bytes).map_err(|e| err(with_offset(bytes, e.to_string())))?;
    let (mut time_s, mut speed_mps, mut yaw_rate_radps) = (Vec::new(), Vec::new(), Vec::new());
    let mut chosen = topic.map(str::to_owned);
    for (index, message) in stream.enumerate() {
        let message = message.map_err(|e| err(with_offset(bytes, format!("after message {index}: {e}"))))?;
        let schema = message.channel.schema.as_ref().map_or("", |s| s.name.as_str());
        let is_odom = schema == Odometry::NAME || schema == "nav_msgs/Odometry";
        match &chosen {
            Some(t) if *t != message.channel.topic => continue,
            Some(t) if !is_odom => {
                return Err(err(format!("topic {t} carries {schema}, not {}", Odometry::NAME)));
            }
            None if !is_odom => continue,
            None => chosen = Some(message.channel.topic.clone()),
            Some(_) => {}
        }
        let topic = chosen.as_deref().unwrap_or_default();
        if message.channel.message_encoding != "cdr" {
            return Err(err(format!(
                "topic {topic} is encoded as {}, not cdr",
                message.channel.message_encoding
            )));
        }
        let odom: Odometry =
            decode(&message.data).map_err(|e| err(format!("message {index} on {topic}: {e}")))?;
        time_s.push(odom.header.stamp.seconds());
        speed_mps.push(odom.twist.twist.linear.x);
        yaw_rate_radps.push(odom.twist.twist.angular.z);
    }
    if time_s.is_empty() {
        return Err(err(match topic {
            Some(t) => format!("no messages on odometry topic {t}"),
            None => format!("no {} topic", Odometry::NAME),
        }));
    }
    SpeedTrack::new(&time_s, &speed_mps, &yaw_rate_radps).plausible(source)
}
