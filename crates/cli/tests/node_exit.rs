//! `lqri node` exits on SIGINT whatever its output streams do: with stdout and stderr into a
//! pipe that is already full and that nobody reads, every write it makes would block (a paused
//! terminal, a parent that reads only at exit). Its log is written off the control loop, and
//! its last report is waited for at most a second.

use std::io::Write;
use std::process::Command;
use std::time::{Duration, Instant};

#[test]
fn the_node_exits_on_sigint_with_its_output_into_a_full_pipe() {
    let (reader, mut writer) = std::io::pipe().unwrap();
    // Fill the pipe from this side first (its capacity is 64 KiB on Linux): the node's first
    // byte on either stream then blocks. A non-blocking fill would be exact; writing a
    // byte at a time on a thread and stopping when it stalls is as good.
    let mut filler = writer.try_clone().unwrap();
    let filled = std::thread::spawn(move || {
        let mut n = 0usize;
        while n < 1 << 20 && filler.write_all(&[b'.'; 4096]).is_ok() {
            n += 4096;
        }
    });
    std::thread::sleep(Duration::from_millis(300));
    assert!(!filled.is_finished(), "the pipe took 1 MiB without blocking");
    let domain = 170 + (std::process::id() % 40) as u16;
    let mut child = Command::new(env!("CARGO_BIN_EXE_lqri"))
        .args(["node", "--goal", "5,0"])
        .env("ROS_DOMAIN_ID", domain.to_string())
        .stdout(writer.try_clone().unwrap())
        .stderr(writer.try_clone().unwrap())
        .spawn()
        .unwrap();
    writer.flush().ok();
    std::thread::sleep(Duration::from_secs(3));
    assert!(child.try_wait().unwrap().is_none(), "the node ended before SIGINT");
    let sent = Instant::now();
    let _ = Command::new("kill").args(["-INT", &child.id().to_string()]).status();
    let mut exited = None;
    while sent.elapsed() < Duration::from_secs(10) {
        if let Some(status) = child.try_wait().unwrap() {
            exited = Some((status, sent.elapsed()));
            break;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let _ = child.kill();
    let _ = child.wait();
    drop(reader);
    let (status, after) = exited.expect("the node did not exit within 10 s of SIGINT");
    assert!(status.success(), "{status}");
    // The node lingers 0.2 s for its last messages, and waits at most 1 s for each of its log
    // and its report.
    assert!(after < Duration::from_secs(4), "exited {after:?} after SIGINT");
}

#[test]
fn a_recording_on_a_full_disk_says_why_and_keeps_the_report() {
    // A file size limit stands in for a full disk (EFBIG, "File too large"; SIGXFSZ ignored
    // as a shell's `trap` leaves it). The writer's error used to be the mcap crate's "I/O
    // error from writing", and the node's report was lost with it.
    let dir = std::env::temp_dir().join(format!("lqri-record-full-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("r.mcap");
    let domain = 130 + (std::process::id() % 40) as u16;
    let script = format!(
        "trap '' XFSZ; ulimit -f 64; exec '{}' node --goal 5,0 --record '{}'",
        env!("CARGO_BIN_EXE_lqri"),
        file.display()
    );
    let child = Command::new("sh")
        .args(["-c", &script])
        .env("ROS_DOMAIN_ID", domain.to_string())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // 100 ticks a second of status, ratio and command messages fill 32 KiB within a second.
    std::thread::sleep(Duration::from_secs(3));
    let _ = Command::new("kill").args(["-INT", &child.id().to_string()]).status();
    let out = child.wait_with_output().unwrap();
    let (stdout, stderr) = (String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(stdout.contains("lqri node stopped after") && stdout.contains("recorded"), "{stdout}");
    assert!(stderr.contains("File too large") && stderr.contains("the recording stopped there"), "{stderr}");
}
