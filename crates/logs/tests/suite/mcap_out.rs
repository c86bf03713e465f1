//! The MCAP writer's output, read back with the mcap crate: profile, schemas, channels, data.
// A test file: clippy.toml lets tests unwrap and index, and this marks its helpers as tests
// too (clippy counts only `#[test]` functions and `cfg(test)` items: rust-clippy#13981).
#![cfg(test)]

use lqri_files::Ros2McapWriter;
use lqri_msgs::{Imu, Message, Status, decode};
use lqri_testing::assert_close;

#[test]
fn writes_a_ros2_profile_file_readable_back() {
    let mut buf = std::io::Cursor::new(Vec::new());
    {
        let mut w = Ros2McapWriter::new(&mut buf, "mem.mcap").unwrap();
        let imu = w.topic::<Imu>("/imu/data").unwrap();
        let status = w.topic::<Status>("/lqri/status").unwrap();
        for k in 0..10u64 {
            let mut m = Imu::default();
            m.linear_acceleration.z = 9.8 + k as f64;
            w.write(imu, k * 1_000_000, &m).unwrap();
        }
        w.write(status, 5, &Status { v_max: 0.7, ..Status::default() }).unwrap();
        w.finish().unwrap();
    }
    let bytes = buf.into_inner();
    let mut zs = vec![];
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        let schema = m.channel.schema.as_ref().unwrap();
        assert_eq!(schema.encoding, "ros2msg");
        assert_eq!(m.channel.message_encoding, "cdr");
        if m.channel.topic == "/imu/data" {
            assert_eq!(schema.name, Imu::NAME);
            assert_eq!(String::from_utf8(schema.data.to_vec()).unwrap(), Imu::definition());
            zs.push(decode::<Imu>(&m.data).unwrap().linear_acceleration.z);
        } else {
            assert_eq!(decode::<Status>(&m.data).unwrap().v_max, 0.7);
        }
    }
    assert_eq!(zs, (0..10).map(|k| 9.8 + k as f64).collect::<Vec<_>>());
    // The header's profile.
    assert!(bytes.windows(4).any(|w| w == b"ros2"));
}

mod fuzz {
    use lqri_files::Ros2McapWriter;
    use lqri_logs::{TimeSource, read_mcap_imu};
    use lqri_msgs::{Imu, Message};
    use proptest::prelude::*;

    use super::{fuzz_cases, fuzz_seed};

    fn valid() -> Vec<u8> {
        written(None)
    }

    /// 40 Imu messages, their z accelerations 9.81 + k/64, in chunks compressed or not.
    fn written(compression: Option<mcap::Compression>) -> Vec<u8> {
        let mut buf = std::io::Cursor::new(Vec::new());
        let mut w = Ros2McapWriter::with_compression(&mut buf, "mem", compression).unwrap();
        let t = w.topic::<Imu>("/imu/data").unwrap();
        for k in 0..40u64 {
            let mut imu = Imu::default();
            imu.header.stamp = lqri_msgs::Time::from_seconds(k as f64 * 0.01 + 1.0);
            imu.linear_acceleration.z = 9.81 + k as f64 / 64.0;
            w.write(t, k * 10_000_000, &imu).unwrap();
        }
        w.finish().unwrap();
        buf.into_inner()
    }

    #[test]
    fn an_unknown_compression_and_a_file_cut_inside_its_magic_are_named() {
        let mut bytes = written(Some(mcap::Compression::Zstd));
        let at = bytes.windows(4).position(|w| w == b"zstd").unwrap();
        bytes[at..at + 4].copy_from_slice(b"brot");
        let e = read_mcap_imu(&bytes, "f.mcap", None, TimeSource::Header, &["z"]).unwrap_err().to_string();
        assert!(e.contains("compressed with `brot`"), "{e}");
        let cut = &written(None)[..5];
        assert!(lqri_logs::is_mcap(cut));
        let e = read_mcap_imu(cut, "f.mcap", None, TimeSource::Header, &["z"]).unwrap_err().to_string();
        assert!(e.starts_with("f.mcap"), "{e}");
    }

    #[test]
    fn zstd_and_lz4_chunks_read_the_same_samples() {
        // ros2 bag record's compression and the Python mcap writer's default were refused
        // with "Unsupported compression format".
        let read = |b: &[u8]| read_mcap_imu(b, "f.mcap", None, TimeSource::Header, &["z"]).unwrap();
        let plain = read(&written(None));
        assert_eq!(plain.len(), 40);
        for c in [mcap::Compression::Zstd, mcap::Compression::Lz4] {
            let bytes = written(Some(c));
            let got = read(&bytes);
            assert_eq!(
                (got.time_s.clone(), got.signals.clone()),
                (plain.time_s.clone(), plain.signals.clone()),
                "{c:?}"
            );
        }
    }

    #[test]
    fn a_changed_sample_fails_its_chunk_crc_and_the_offset_is_named() {
        // A changed sample used to be accepted (changing r fivefold in a real case).
        for c in [None, Some(mcap::Compression::Zstd)] {
            let mut bytes = written(c);
            assert_eq!(lqri_logs::mcap_in::integrity_fault(&bytes), None);
            let z = (9.81f64 + 17.0 / 64.0).to_le_bytes();
            match bytes.windows(8).position(|w| w == z) {
                Some(at) => bytes[at + 7] ^= 0x40,
                // Compressed: flip a byte inside the chunk's compressed records instead.
                None => {
                    let n = bytes.len();
                    bytes[n / 3] ^= 0x40;
                }
            }
            let e =
                read_mcap_imu(&bytes, "f.mcap", None, TimeSource::Header, &["z"]).unwrap_err().to_string();
            assert!(e.starts_with("f.mcap"), "{e}");
            assert!(e.contains("the chunk at byte offset"), "{e}");
            if c.is_none() {
                assert!(e.contains("fails its CRC"), "{e}");
            }
        }
    }

    #[test]
    fn a_changed_sample_in_a_file_without_chunks_fails_the_data_section_crc() {
        // Without chunks the Data End record's CRC is the only check; it was not made, and a
        // changed byte changed r from 0.0026 to 0.0073, exit 0.
        let mut buf = std::io::Cursor::new(Vec::new());
        let mut w = mcap::WriteOptions::new().profile("ros2").use_chunks(false).create(&mut buf).unwrap();
        let schema = w.add_schema(Imu::NAME, "ros2msg", Imu::definition().as_bytes()).unwrap();
        let channel = w.add_channel(schema, "/imu/data", "cdr", &Default::default()).unwrap();
        for k in 0..40u32 {
            let mut imu = Imu::default();
            imu.header.stamp = lqri_msgs::Time::from_seconds(f64::from(k) * 0.01 + 1.0);
            imu.linear_acceleration.z = 9.81 + f64::from(k) / 64.0;
            let header = mcap::records::MessageHeader {
                channel_id: channel,
                sequence: k,
                log_time: 0,
                publish_time: 0,
            };
            w.write_to_known_channel(&header, &lqri_msgs::encode(&imu).unwrap()).unwrap();
        }
        w.finish().unwrap();
        drop(w);
        let mut bytes = buf.into_inner();
        assert!(!bytes.windows(4).any(|b| b == b"zstd"));
        read_mcap_imu(&bytes, "f.mcap", None, TimeSource::Header, &["z"]).unwrap();
        let z = (9.81f64 + 17.0 / 64.0).to_le_bytes();
        let at = bytes.windows(8).position(|w| w == z).unwrap();
        bytes[at + 7] ^= 0x40;
        let e = read_mcap_imu(&bytes, "f.mcap", None, TimeSource::Header, &["z"]).unwrap_err().to_string();
        assert!(e.contains("the data section (bytes 0 to") && e.contains("fails its CRC"), "{e}");
    }

    #[test]
    fn odometry_on_a_channel_not_in_cdr_is_refused_as_the_imu_is() {
        let mut buf = std::io::Cursor::new(Vec::new());
        let mut w = mcap::WriteOptions::new().profile("ros2").create(&mut buf).unwrap();
        let odom = lqri_msgs::Odometry::default();
        let schema = w
            .add_schema(lqri_msgs::Odometry::NAME, "ros2msg", lqri_msgs::Odometry::definition().as_bytes())
            .unwrap();
        let channel = w.add_channel(schema, "/odom", "json", &Default::default()).unwrap();
        let header =
            mcap::records::MessageHeader { channel_id: channel, sequence: 0, log_time: 0, publish_time: 0 };
        w.write_to_known_channel(&header, &lqri_msgs::encode(&odom).unwrap()).unwrap();
        w.finish().unwrap();
        drop(w);
        let e = lqri_logs::read_mcap_odometry(&buf.into_inner(), "f.mcap", None).unwrap_err().to_string();
        assert!(e.contains("topic /odom is encoded as json, not cdr"), "{e}");
    }

    #[test]
    fn a_record_inside_a_chunk_that_does_not_parse_is_named_by_its_offset() {
        // A Schema record whose name claims more bytes than it holds, inside a chunk whose CRC
        // was not stored: the reader's own error named no place.
        let mut bytes = valid();
        let name = b"sensor_msgs/msg/Imu";
        let at = bytes.windows(name.len()).position(|w| w == name).unwrap();
        bytes[at - 4..at].copy_from_slice(&0xFFFF_0000u32.to_le_bytes());
        let chunk = 8 + 9 + u64::from_le_bytes(bytes[9..17].try_into().unwrap()) as usize;
        assert_eq!(bytes[chunk], 0x06, "the second record is the chunk");
        bytes[chunk + 9 + 24..chunk + 9 + 28].fill(0);
        let e = read_mcap_imu(&bytes, "f.mcap", None, TimeSource::Header, &["z"]).unwrap_err().to_string();
        assert!(e.contains(&format!("the chunk at byte offset {chunk} holds a record at offset")), "{e}");
        assert!(e.contains("(opcode 0x03) that does not parse"), "{e}");
        // The same break in the summary's copy of the Schema, outside any chunk.
        let mut bytes = valid();
        let at = bytes.windows(name.len()).rposition(|w| w == name).unwrap();
        bytes[at - 4..at].copy_from_slice(&0xFFFF_0000u32.to_le_bytes());
        let place = lqri_logs::mcap_in::framing_fault(&bytes).expect("a place");
        assert!(place.contains("(opcode 0x03) does not parse"), "{place}");
    }

    #[test]
    fn a_truncated_file_names_the_byte_offset_where_it_breaks() {
        let bytes = valid();
        let cut = &bytes[..bytes.len() - 100];
        let e = read_mcap_imu(cut, "f.mcap", None, TimeSource::Header, &["z"]).unwrap_err().to_string();
        assert!(e.contains("byte offset") && e.contains(&format!("ends at byte {}", cut.len())), "{e}");
        assert_eq!(lqri_logs::mcap_in::framing_fault(&bytes), None);
    }

    proptest! {
        // LQRI_FUZZ_CASES and LQRI_FUZZ_SEED run it longer or elsewhere (see the README).
        #![proptest_config(ProptestConfig { cases: fuzz_cases(3000), rng_seed: fuzz_seed(5), ..ProptestConfig::default() })]

        /// Truncations and byte flips of a valid file: an error or samples, never a panic.
        #[test]
        fn mutated_mcap_never_panics(cut in 0usize..4000, flips in proptest::collection::vec((0usize..4000, any::<u8>()), 0..6), codec in 0usize..3) {
            // Checksum-valid files, plain and compressed, are the seeds.
            let mut bytes = written([None, Some(mcap::Compression::Zstd), Some(mcap::Compression::Lz4)][codec]);
            for (pos, b) in flips {
                let n = bytes.len();
                bytes[pos % n] = b;
            }
            bytes.truncate(cut.min(bytes.len()));
            if let Err(e) = read_mcap_imu(&bytes, "f.mcap", None, TimeSource::Header, &["z"]) {
                prop_assert!(e.to_string().starts_with("f.mcap"));
            }
        }
    }
}

/// Cases of a fuzz test: `LQRI_FUZZ_CASES`, or `default`.
fn fuzz_cases(default: u32) -> u32 {
    std::env::var("LQRI_FUZZ_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(default)
}

/// Seed of a fuzz test: `LQRI_FUZZ_SEED`, or `default` (fixed, so that CI is repeatable).
fn fuzz_seed(default: u64) -> proptest::test_runner::RngSeed {
    proptest::test_runner::RngSeed::Fixed(
        std::env::var("LQRI_FUZZ_SEED").ok().and_then(|v| v.parse().ok()).unwrap_or(default),
    )
}

/// The same samples, as CSV and as MCAP, give the same windows: real BorealTC data, with rows
/// out of order and a gap, to exercise the same irregularity handling on both paths.
#[test]
fn csv_and_mcap_of_the_same_samples_agree() {
    use lqri_core::ratio::RatioConfig;
    use lqri_logs::{TimeSource, analyze, read_csv_file, read_mcap_imu};
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/borealtc/sandy_loam_imu_06_excerpt.csv");
    let mut csv = read_csv_file(&path, "time", &["az"]).unwrap();
    // Rows 100 and 101 swapped, 40 rows (0.4 s) missing in the eighth second.
    csv.time_s.swap(100, 101);
    csv.signals[0].swap(100, 101);
    csv.time_s.drain(720..760);
    csv.signals[0].drain(720..760);
    let mut buf = std::io::Cursor::new(Vec::new());
    {
        let mut w = Ros2McapWriter::new(&mut buf, "mem").unwrap();
        let topic = w.topic::<Imu>("/imu/data").unwrap();
        for (t, az) in csv.time_s.iter().zip(&csv.signals[0]) {
            let mut m = Imu::default();
            m.header.stamp = lqri_msgs::Time::from_seconds(*t);
            m.linear_acceleration.z = *az;
            w.write(topic, lqri_files::to_ns(*t), &m).unwrap();
        }
        w.finish().unwrap();
    }
    let mcap = read_mcap_imu(&buf.into_inner(), "mem", None, TimeSource::Header, &["z"]).unwrap();
    let config = RatioConfig::default();
    let (a, b) =
        (analyze(&csv, &[1.0], &config, None).unwrap(), analyze(&mcap, &[1.0], &config, None).unwrap());
    assert_eq!(a.windows.len(), b.windows.len());
    assert_eq!(a.windows.len(), 11, "the gap costs one window of 12");
    for (x, y) in a.windows.iter().zip(&b.windows) {
        assert_eq!(x.r, y.r);
        assert_close!(x.t_start_s, y.t_start_s, 1e-8);
    }
    assert_eq!(a.timing, b.timing);
    assert_eq!((a.timing.out_of_order, a.timing.gaps, a.timing.skipped_windows), (1, 1, 1));
}
