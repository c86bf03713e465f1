//! A second source of speed for a log: BorealTC's wheel file, or odometry in an MCAP file; and
//! the mean speed over each ratio window.

use lqri_msgs::{Message, Odometry, decode};

use crate::csv_log::{CsvColumns, read_csv};
use crate::error::LogError;
use crate::mcap_in::with_offset;

/// Speed samples: time, s, forward speed, m/s, and yaw rate, rad/s.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SpeedTrack {
    /// Time stamps, s.
    pub time_s: Vec<f64>,
    /// Forward speed, m/s.
    pub speed_mps: Vec<f64>,
    /// Yaw rate, rad/s.
    pub yaw_rate_radps: Vec<f64>,
}

/// Track width of BorealTC's robot, a Clearpath Husky A200, m: turns the wheel file's
/// `velR − velL` into a yaw rate.
pub const BOREALTC_TRACK_M: f64 = 0.555;

impl SpeedTrack {
    /// Mean of the finite samples stamped in `[t0, t1)`, or `None` if there are none.
    pub fn mean_between(&self, t0: f64, t1: f64) -> Option<f64> {
        let (sum, n) = self
            .time_s
            .iter()
            .zip(&self.speed_mps)
            .filter(|(t, v)| (t0..t1).contains(*t) && v.is_finite())
            .fold((0.0, 0usize), |(s, n), (_, v)| (s + v, n + 1));
        (n > 0).then(|| sum / n as f64)
    }

    /// Smallest and largest speed, and largest |yaw rate|, of the finite samples in
    /// `[t0, t1)`, or `None` if there are none.
    pub fn range_between(&self, t0: f64, t1: f64) -> Option<(f64, f64, f64)> {
        let mut out: Option<(f64, f64, f64)> = None;
        for ((t, v), w) in self.time_s.iter().zip(&self.speed_mps).zip(&self.yaw_rate_radps) {
            if (t0..t1).contains(t) && v.is_finite() && w.is_finite() {
                let (lo, hi, turn) = out.unwrap_or((*v, *v, 0.0));
                out = Some((lo.min(*v), hi.max(*v), turn.max(w.abs())));
            }
        }
        out
    }
}

/// Body speed `(velL + velR)/2` and yaw rate `(velR − velL)/w` from a BorealTC `pro_XX.csv`
/// (`time,curL,curR,velL,velR`), with the Husky's track width `w`.
pub fn read_wheels_csv(text: &[u8], source: &str) -> Result<SpeedTrack, LogError> {
    let CsvColumns { time_s, signals, .. } = read_csv(text, source, "time", &["velL", "velR"])?;
    let speed_mps = signals[0].iter().zip(&signals[1]).map(|(l, r)| 0.5 * (l + r)).collect();
    let yaw_rate_radps =
        signals[0].iter().zip(&signals[1]).map(|(l, r)| (r - l) / BOREALTC_TRACK_M).collect();
    Ok(SpeedTrack { time_s, speed_mps, yaw_rate_radps })
}

/// `twist.twist.linear.x` and `angular.z` of the `nav_msgs/msg/Odometry` messages on `topic`
/// (or on the first Odometry topic), stamped by their headers.
pub fn read_mcap_odometry(bytes: &[u8], source: &str, topic: Option<&str>) -> Result<SpeedTrack, LogError> {
    let err = |message: String| LogError::Mcap { file: source.to_owned(), message };
    let stream = crate::mcap_in::message_stream(bytes).map_err(|e| err(with_offset(bytes, e.to_string())))?;
    let mut track = SpeedTrack::default();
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
        let odom: Odometry =
            decode(&message.data).map_err(|e| err(format!("message {index} on {topic}: {e}")))?;
        track.time_s.push(odom.header.stamp.seconds());
        track.speed_mps.push(odom.twist.twist.linear.x);
        track.yaw_rate_radps.push(odom.twist.twist.angular.z);
    }
    if track.time_s.is_empty() {
        return Err(err(match topic {
            Some(t) => format!("no messages on odometry topic {t}"),
            None => format!("no {} topic", Odometry::NAME),
        }));
    }
    Ok(track)
}
