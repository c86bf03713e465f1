//! CDR layout against hand-worked bytes, round trips, definitions, and malformed input.

use lqri_msgs::*;
use proptest::prelude::*;

#[test]
fn header_bytes_follow_the_cdr_rules() {
    let h = Header { stamp: Time { sec: 1, nanosec: 2 }, frame_id: "a".into() };
    // CDR_LE header; sec; nanosec; string length 2 (with its NUL); 'a', NUL.
    let want = [0, 1, 0, 0, 1, 0, 0, 0, 2, 0, 0, 0, 2, 0, 0, 0, b'a', 0];
    assert_eq!(encode(&h).unwrap(), want);
}

#[test]
fn doubles_align_to_eight_after_the_header() {
    // Header is 14 bytes with frame "a": 2 bytes of padding, then 8-byte aligned doubles:
    // quaternion 32, 9 doubles 72, vector 24, 72, 24, 72 = 16 + 296 = 312 payload bytes.
    let mut imu = Imu::default();
    imu.header.frame_id = "a".into();
    let bytes = encode(&imu).unwrap();
    assert_eq!(bytes.len(), 4 + 312);
    // orientation.x starts at payload offset 16.
    imu.orientation.x = 1.5;
    let bytes = encode(&imu).unwrap();
    assert_eq!(&bytes[4 + 16..4 + 24], &1.5f64.to_le_bytes());
    assert_eq!(&bytes[4 + 14..4 + 16], &[0, 0]);
}

#[test]
fn every_type_round_trips() {
    let header = Header { stamp: Time::from_seconds(1234.5678), frame_id: "odom".into() };
    let mut odom =
        Odometry { header: header.clone(), child_frame_id: "base_link".into(), ..Default::default() };
    odom.pose.pose.orientation = Quaternion::from_yaw(0.7);
    odom.pose.covariance[35] = 0.01;
    odom.twist.twist.linear.x = 0.8;
    assert_eq!(decode::<Odometry>(&encode(&odom).unwrap()).unwrap(), odom);
    let cmd = TwistStamped {
        header: header.clone(),
        twist: Twist { linear: Vector3 { x: 1.0, y: 0.0, z: 0.0 }, ..Default::default() },
    };
    assert_eq!(decode::<TwistStamped>(&encode(&cmd).unwrap()).unwrap(), cmd);
    let limit = SpeedLimit { header: header.clone(), percentage: false, speed_limit: 0.65 };
    assert_eq!(decode::<SpeedLimit>(&encode(&limit).unwrap()).unwrap(), limit);
    let status = Status {
        header,
        ratio: 0.1,
        v_max: 0.7,
        mode: "closed-loop".into(),
        state: "tracking".into(),
        surface: "mulch".into(),
        rejected_imu_samples: 3,
        rejected_poses: 0,
        discarded_windows: 1,
        warning: "nobody subscribes to the output".into(),
        a_w_mps2: 0.42,
        vdv_ms175: 3.5,
        comfort_class: "a little uncomfortable".into(),
    };
    assert_eq!(decode::<Status>(&encode(&status).unwrap()).unwrap(), status);
    let goal = PoseStamped::default();
    assert_eq!(decode::<PoseStamped>(&encode(&goal).unwrap()).unwrap(), goal);
    assert!((Quaternion::from_yaw(-2.5).yaw() + 2.5).abs() < 1e-12);
}

#[test]
fn names_and_definitions() {
    assert_eq!(Imu::dds_type_name(), "sensor_msgs::msg::dds_::Imu_");
    assert_eq!(Status::dds_type_name(), "lqri_msgs::msg::dds_::Status_");
    let d = Odometry::definition();
    assert!(d.starts_with("std_msgs/Header header\n"));
    for dep in [
        "MSG: std_msgs/Header",
        "MSG: builtin_interfaces/Time",
        "MSG: geometry_msgs/PoseWithCovariance",
        "MSG: geometry_msgs/Pose",
        "MSG: geometry_msgs/Point",
        "MSG: geometry_msgs/Quaternion",
        "MSG: geometry_msgs/TwistWithCovariance",
        "MSG: geometry_msgs/Twist",
        "MSG: geometry_msgs/Vector3",
    ] {
        assert_eq!(d.matches(&format!("{dep}\n")).count(), 1, "{dep} once in\n{d}");
    }
    assert!(Status::definition().contains("float64 ratio"));
    // The warning field, as ros/lqri_msgs/msg/Status.msg (the interface package) has it.
    assert!(Status::definition().contains("\nstring warning\n"));
}

#[test]
fn diagnostics_bytes_follow_the_cdr_rules() {
    let array = DiagnosticArray {
        header: Header { stamp: Time { sec: 1, nanosec: 0 }, frame_id: String::new() },
        status: vec![DiagnosticStatus {
            level: DiagnosticStatus::WARN,
            name: "n".into(),
            message: String::new(),
            hardware_id: String::new(),
            values: vec![KeyValue { key: "k".into(), value: "v".into() }],
        }],
    };
    // sec, nanosec, frame "" (length 1: its NUL) + 3 bytes padding, 1 status; level 1 + 3
    // padding; "n"; ""; "" (each a length and its NUL, padded to 4); 1 value: "k", "v".
    #[rustfmt::skip]
    let want = [
        0, 1, 0, 0,
        1, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 0,
        1, 0, 0, 0,
        1, 0, 0, 0,
        2, 0, 0, 0, b'n', 0, 0, 0,
        1, 0, 0, 0, 0, 0, 0, 0,
        1, 0, 0, 0, 0, 0, 0, 0,
        1, 0, 0, 0,
        2, 0, 0, 0, b'k', 0, 0, 0,
        2, 0, 0, 0, b'v', 0,
    ];
    assert_eq!(encode(&array).unwrap(), want);
    assert_eq!(decode::<DiagnosticArray>(&want).unwrap(), array);
    let f = Float64 { data: 0.25 };
    assert_eq!(encode(&f).unwrap()[4..], 0.25f64.to_le_bytes());
    let c = Clock { clock: Time { sec: 7, nanosec: 8 } };
    assert_eq!(decode::<Clock>(&encode(&c).unwrap()).unwrap(), c);
    let d = DiagnosticArray::definition();
    for dep in
        ["MSG: diagnostic_msgs/DiagnosticStatus\n", "MSG: diagnostic_msgs/KeyValue\n", "byte ERROR=2\n"]
    {
        assert_eq!(d.matches(dep).count(), 1, "{dep} once in\n{d}");
    }
    assert_eq!(Clock::NAME, "rosgraph_msgs/msg/Clock");
}

#[test]
fn malformed_bytes_are_errors() {
    assert!(matches!(decode::<Imu>(&[0, 1]), Err(MsgError::TooShort(2))));
    assert!(matches!(decode::<Imu>(&[0, 7, 0, 0, 1]), Err(MsgError::Encapsulation(_))));
    let bytes = encode(&Imu::default()).unwrap();
    let e = decode::<Imu>(&bytes[..bytes.len() - 5]).unwrap_err();
    assert!(e.to_string().contains("sensor_msgs/msg/Imu"), "{e}");
}

#[test]
fn time_from_seconds() {
    assert_eq!(Time::from_seconds(1.25), Time { sec: 1, nanosec: 250_000_000 });
    // builtin_interfaces/msg/Time: nanosec is valid in [0, 1e9).
    assert_eq!(Time { sec: 1, nanosec: 999_999_999 }.seconds(), 1.999_999_999);
    assert!(Time { sec: 1, nanosec: 1_000_000_000 }.seconds().is_nan());
    assert!(Time { sec: 1, nanosec: u32::MAX }.seconds().is_nan());
    assert_eq!(Time::from_seconds(-3.0), Time::default());
    assert_eq!(Time::from_seconds(f64::NAN), Time::default());
    assert_eq!(Time::from_seconds(1e12).sec, i32::MAX);
}

proptest! {
    /// Any Imu round-trips, and arbitrary bytes never panic the decoder.
    #[test]
    fn imu_round_trips(v in proptest::array::uniform9(-1e6..1e6f64), frame in "[a-z_/]{0,20}", sec in 0i32..i32::MAX, ns in 0u32..1_000_000_000) {
        let imu = Imu {
            header: Header { stamp: Time { sec, nanosec: ns }, frame_id: frame },
            orientation: Quaternion { x: v[0], y: v[1], z: v[2], w: v[3] },
            orientation_covariance: v,
            angular_velocity: Vector3 { x: v[4], y: v[5], z: v[6] },
            angular_velocity_covariance: v,
            linear_acceleration: Vector3 { x: v[7], y: v[8], z: 9.81 },
            linear_acceleration_covariance: v,
        };
        prop_assert_eq!(decode::<Imu>(&encode(&imu).unwrap()).unwrap(), imu);
    }

    #[test]
    fn arbitrary_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..400)) {
        let _ = decode::<Imu>(&bytes);
        let _ = decode::<Odometry>(&bytes);
        let _ = decode::<Status>(&bytes);
    }
}
