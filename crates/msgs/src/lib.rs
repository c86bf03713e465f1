//! ROS 2 message types in one place, for the MCAP logs and the ROS 2 node alike: serde structs
//! laid out as the ROS 2 IDL, their CDR encoding (the 4-byte encapsulation header, then
//! little-endian CDR), and their `.msg` definitions in the `ros2msg` form MCAP schemas carry.
//!
//! ```
//! use lqri_msgs::{Imu, Message, Time, decode, encode};
//!
//! let mut imu = Imu::default();
//! imu.header.stamp = Time::from_seconds(12.5);
//! imu.linear_acceleration.z = 9.81;
//! let bytes = encode(&imu)?;
//! assert_eq!(&bytes[..4], &[0, 1, 0, 0]); // CDR, little endian
//! assert_eq!(decode::<Imu>(&bytes)?, imu);
//! assert_eq!(Imu::NAME, "sensor_msgs/msg/Imu");
//! assert!(Imu::definition().contains("MSG: std_msgs/Header"));
//! # Ok::<(), lqri_msgs::MsgError>(())
//! ```

mod definitions;
mod types;

use byteorder::LittleEndian;
use serde::Serialize;
use serde::de::DeserializeOwned;
use thiserror::Error;

pub use definitions::definition_of;
pub use types::*;

/// The encapsulation header of little-endian plain CDR (`CDR_LE`).
pub const CDR_LE_HEADER: [u8; 4] = [0x00, 0x01, 0x00, 0x00];

/// A message that cannot be encoded or decoded.
#[derive(Debug, Error)]
pub enum MsgError {
    /// Fewer than the 4 bytes of the encapsulation header.
    #[error("message of {0} bytes is shorter than the 4-byte CDR encapsulation header")]
    TooShort(usize),
    /// An encapsulation other than plain CDR.
    #[error("unsupported CDR encapsulation {0:02x?} (expected 00 00 or 00 01: plain CDR)")]
    Encapsulation([u8; 2]),
    /// The payload does not decode as the message type.
    #[error("bad CDR for {type_name}: {message}")]
    Cdr {
        /// The ROS 2 type.
        type_name: &'static str,
        /// What the decoder said.
        message: String,
    },
}

/// A ROS 2 message type.
pub trait Message: Serialize + DeserializeOwned {
    /// The ROS 2 name, `package/msg/Type`.
    const NAME: &'static str;

    /// The DDS type name, `package::msg::dds_::Type_`.
    fn dds_type_name() -> String {
        let mut parts = Self::NAME.split('/');
        let (pkg, _, ty) = (parts.next().unwrap_or(""), parts.next(), parts.next().unwrap_or(""));
        format!("{pkg}::msg::dds_::{ty}_")
    }

    /// The full `ros2msg` definition: this type's `.msg` text, then each type it uses after a
    /// `MSG: package/Type` separator.
    fn definition() -> String {
        definition_of(Self::NAME).unwrap_or_default()
    }
}

macro_rules! message {
    ($($ty:ident => $name:literal),* $(,)?) => {
        $(impl Message for $ty {
            const NAME: &'static str = $name;
        })*
    };
}

message! {
    Time => "builtin_interfaces/msg/Time",
    Header => "std_msgs/msg/Header",
    Vector3 => "geometry_msgs/msg/Vector3",
    Point => "geometry_msgs/msg/Point",
    Quaternion => "geometry_msgs/msg/Quaternion",
    Pose => "geometry_msgs/msg/Pose",
    PoseWithCovariance => "geometry_msgs/msg/PoseWithCovariance",
    Twist => "geometry_msgs/msg/Twist",
    TwistWithCovariance => "geometry_msgs/msg/TwistWithCovariance",
    TwistStamped => "geometry_msgs/msg/TwistStamped",
    PoseStamped => "geometry_msgs/msg/PoseStamped",
    Imu => "sensor_msgs/msg/Imu",
    Odometry => "nav_msgs/msg/Odometry",
    SpeedLimit => "nav2_msgs/msg/SpeedLimit",
    Status => "lqri_msgs/msg/Status",
    Float64 => "std_msgs/msg/Float64",
    Clock => "rosgraph_msgs/msg/Clock",
    KeyValue => "diagnostic_msgs/msg/KeyValue",
    DiagnosticStatus => "diagnostic_msgs/msg/DiagnosticStatus",
    DiagnosticArray => "diagnostic_msgs/msg/DiagnosticArray",
}

/// The message as ROS 2 sends it: `CDR_LE` header, then the CDR payload.
pub fn encode<M: Message>(message: &M) -> Result<Vec<u8>, MsgError> {
    let payload = cdr_encoding::to_vec::<M, LittleEndian>(message)
        .map_err(|e| MsgError::Cdr { type_name: M::NAME, message: e.to_string() })?;
    let mut out = Vec::with_capacity(4 + payload.len());
    out.extend_from_slice(&CDR_LE_HEADER);
    out.extend_from_slice(&payload);
    Ok(out)
}

/// A message from its serialized form (encapsulation header included). Big-endian CDR
/// (`00 00`) is accepted too.
pub fn decode<M: Message>(bytes: &[u8]) -> Result<M, MsgError> {
    let [b0, b1, _, _, payload @ ..] = bytes else {
        return Err(MsgError::TooShort(bytes.len()));
    };
    let err = |e: cdr_encoding::Error| MsgError::Cdr { type_name: M::NAME, message: e.to_string() };
    match [*b0, *b1] {
        [0x00, 0x01] => cdr_encoding::from_bytes::<M, LittleEndian>(payload).map(|(m, _)| m).map_err(err),
        [0x00, 0x00] => {
            cdr_encoding::from_bytes::<M, byteorder::BigEndian>(payload).map(|(m, _)| m).map_err(err)
        }
        other => Err(MsgError::Encapsulation(other)),
    }
}
