//! A second source of speed for a log: BorealTC's wheel file, or odometry in an MCAP file; and
//! the mean speed over each ratio window.

use lqri_msgs::{Message, Odometry, decode};

use crate::csv_log::{CsvColumns, read_csv};
use crate::error::LogError;

/// Speed samples: time, s, and forward speed, m/s.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SpeedTrack {
    /// Time stamps, s.
    pub time_s: Vec<f64>,
    /// Forward speed, m/s.
    pub speed_mps: Vec<f64>,
}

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
}

/// Body speed `(velL + velR)/2` from a BorealTC `pro_XX.csv` (`time,curL,curR,velL,velR`).
pub fn read_wheels_csv(text: &[u8], source: &str) -> Result<SpeedTrack, LogError> {
    let CsvColumns { time_s, signals, .. } = read_csv(text, source, "time", &["velL", "velR"])?;
    let speed_mps = signals[0].iter().zip(&signals[1]).map(|(l, r)| 0.5 * (l + r)).collect();
    Ok(SpeedTrack { time_s, speed_mps })
}

/// `twist.twist.linear.x` of the `nav_msgs/msg/Odometry` messages on `topic`, stamped by
/// their headers.
pub fn read_mcap_odometry(bytes: &[u8], source: &str, topic: &str) -> Result<SpeedTrack, LogError> {
    let err = |message: String| LogError::Mcap { file: source.to_owned(), message };
    let stream = mcap::MessageStream::new(bytes).map_err(|e| err(e.to_string()))?;
    let mut track = SpeedTrack::default();
    for (index, message) in stream.enumerate() {
        let message = message.map_err(|e| err(format!("after message {index}: {e}")))?;
        if message.channel.topic != topic {
            continue;
        }
        let schema = message.channel.schema.as_ref().map_or("", |s| s.name.as_str());
        if schema != Odometry::NAME {
            return Err(err(format!("topic {topic} carries {schema}, not {}", Odometry::NAME)));
        }
        let odom: Odometry =
            decode(&message.data).map_err(|e| err(format!("message {index} on {topic}: {e}")))?;
        track.time_s.push(odom.header.stamp.seconds());
        track.speed_mps.push(odom.twist.twist.linear.x);
    }
    if track.time_s.is_empty() {
        return Err(err(format!("no messages on odometry topic {topic}")));
    }
    Ok(track)
}
