//! MCAP files built to hurt the reader: record lengths that run past the end of the file,
//! in every kind of record, and a fuzz of every record's length field. Each must give an
//! error naming the place, never a panic or an allocation of the stated size.
// A test file: clippy.toml lets tests unwrap and index, and this marks its helpers as tests
// too (clippy counts only `#[test]` functions and `cfg(test)` items: rust-clippy#13981).
#![cfg(test)]

use lqri_files::Ros2McapWriter;
use lqri_logs::{TimeSource, read_mcap_imu, read_mcap_odometry};
use lqri_msgs::{Imu, Message, Odometry};
use proptest::prelude::*;

const MAGIC: &[u8; 8] = b"\x89MCAP0\r\n";

/// The magic, one record header with `opcode` and `len`, and 16 bytes: 33 bytes.
fn one_record(opcode: u8, len: u64) -> Vec<u8> {
    let mut bytes = MAGIC.to_vec();
    bytes.push(opcode);
    bytes.extend_from_slice(&len.to_le_bytes());
    bytes.extend_from_slice(&[0; 16]);
    bytes
}

#[test]
fn a_record_length_of_u64_max_is_named_in_every_kind_of_record() {
    // Header, schema, channel, message, chunk, data end, and an opcode the format does not use.
    for opcode in [0x01, 0x03, 0x04, 0x05, 0x06, 0x0f, 0x80] {
        let bytes = one_record(opcode, u64::MAX);
        assert_eq!(bytes.len(), 33);
        let e = read_mcap_imu(&bytes, "f.mcap", None, TimeSource::Header, &["z"]).unwrap_err().to_string();
        assert!(
            e.contains(&format!(
                "the record at byte offset 8 (opcode 0x{opcode:02x}) claims {} bytes",
                u64::MAX
            )),
            "{e}"
        );
        assert!(e.contains("the file ends at byte 33"), "{e}");
        let e = read_mcap_odometry(&bytes, "f.mcap", None).unwrap_err().to_string();
        assert!(e.contains("claims"), "{e}");
    }
}

#[test]
fn a_record_claiming_4_gib_is_refused_before_it_is_reserved() {
    let mut bytes = one_record(0x01, 0xFFFF_FFF0);
    bytes.resize(146, 0);
    let fault = lqri_logs::mcap_in::integrity_fault(&bytes).expect("a fault");
    assert!(fault.contains("claims 4294967280 bytes but the file ends at byte 146"), "{fault}");
}

/// 30 Imu and 30 Odometry messages, in chunks compressed or not, or in no chunks.
fn written(compression: Option<mcap::Compression>) -> Vec<u8> {
    let mut buf = std::io::Cursor::new(Vec::new());
    let mut w = Ros2McapWriter::with_compression(&mut buf, "mem", compression).unwrap();
    let imu_topic = w.topic::<Imu>("/imu/data").unwrap();
    let odom_topic = w.topic::<Odometry>("/odom").unwrap();
    for k in 0..30u64 {
        let stamp = lqri_msgs::Time::from_seconds(k as f64 * 0.01 + 1.0);
        let mut imu = Imu::default();
        imu.header.stamp = stamp;
        imu.linear_acceleration.z = 9.81 + k as f64 / 64.0;
        w.write(imu_topic, k * 10_000_000, &imu).unwrap();
        let mut odom = Odometry::default();
        odom.header.stamp = stamp;
        odom.twist.twist.linear.x = 0.5;
        w.write(odom_topic, k * 10_000_000, &odom).unwrap();
    }
    w.finish().unwrap();
    buf.into_inner()
}

/// Byte offsets of the top-level records' length fields.
fn length_fields(bytes: &[u8]) -> Vec<usize> {
    let mut fields = Vec::new();
    let mut pos = MAGIC.len();
    while pos + 9 <= bytes.len() && bytes[pos..] != MAGIC[..] {
        fields.push(pos + 1);
        let len = u64::from_le_bytes(bytes[pos + 1..pos + 9].try_into().unwrap());
        pos += 9 + len as usize;
    }
    fields
}

/// A length to write: past the end by a little or by a lot, one of the extremes, or any.
fn hostile_length() -> impl Strategy<Value = u64> {
    prop_oneof![
        Just(u64::MAX),
        Just(u64::MAX - 8),
        Just(1u64 << 32),
        Just(0xFFFF_FFF0),
        Just(0),
        0u64..5000,
        any::<u64>(),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: fuzz_cases(2000), rng_seed: fuzz_seed(11), ..ProptestConfig::default() })]

    /// Any record's length set to any value, in files with and without chunks: the IMU and
    /// the odometry readers give samples or an error naming the file, never a panic.
    #[test]
    fn any_record_length_never_panics(which in any::<prop::sample::Index>(), len in hostile_length(), codec in 0usize..3, chunked in any::<bool>()) {
        let compression = [None, Some(mcap::Compression::Zstd), Some(mcap::Compression::Lz4)][codec];
        let mut bytes = if chunked { written(compression) } else { unchunked() };
        let fields = length_fields(&bytes);
        let at = fields[which.index(fields.len())];
        bytes[at..at + 8].copy_from_slice(&len.to_le_bytes());
        if let Err(e) = read_mcap_imu(&bytes, "f.mcap", None, TimeSource::Header, &["z"]) {
            prop_assert!(e.to_string().starts_with("f.mcap"));
        }
        if let Err(e) = read_mcap_odometry(&bytes, "f.mcap", None) {
            prop_assert!(e.to_string().starts_with("f.mcap"));
        }
    }
}

/// The same messages in a file without chunks (each record at the top level).
fn unchunked() -> Vec<u8> {
    let mut buf = std::io::Cursor::new(Vec::new());
    let mut w = mcap::WriteOptions::new().profile("ros2").use_chunks(false).create(&mut buf).unwrap();
    let schema = w.add_schema(Imu::NAME, "ros2msg", b"").unwrap();
    let channel = w.add_channel(schema, "/imu/data", "cdr", &Default::default()).unwrap();
    for k in 0..30u64 {
        let mut imu = Imu::default();
        imu.header.stamp = lqri_msgs::Time::from_seconds(k as f64 * 0.01 + 1.0);
        let header =
            mcap::records::MessageHeader { channel_id: channel, sequence: 0, log_time: k, publish_time: k };
        w.write_to_known_channel(&header, &lqri_msgs::encode(&imu).unwrap()).unwrap();
    }
    w.finish().unwrap();
    drop(w);
    buf.into_inner()
}

fn fuzz_cases(default: u32) -> u32 {
    std::env::var("LQRI_FUZZ_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(default)
}

fn fuzz_seed(default: u64) -> proptest::test_runner::RngSeed {
    proptest::test_runner::RngSeed::Fixed(
        std::env::var("LQRI_FUZZ_SEED").ok().and_then(|v| v.parse().ok()).unwrap_or(default),
    )
}
