//! `hisplat render --distributed` under `mpirun` (the `mpi` feature; CI
//! builds the binary with it and runs these): 1, 2 and 3 ranks render
//! every method, shaded and unshaded, within 1 grey level (max) and 0.01
//! (mean) of the one-process render, and exactly with one rank; without
//! `mpirun` it is one rank; a rank that cannot read its file ends the job
//! with rank 0 naming it, not a hang.
#![cfg(feature = "mpi")]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

use hisplat_host::{compare, Image};

/// The `hisplat` binary built with the `mpi` feature, beside this test's
/// `deps` folder (`cargo build --release -p hisplat-host --features mpi`).
fn binary() -> PathBuf {
    let exe = std::env::current_exe().unwrap();
    let dir = exe.parent().and_then(Path::parent).unwrap();
    let bin = dir.join("hisplat");
    assert!(
        bin.exists(),
        "{}: build it first (cargo build --release -p hisplat-host --features mpi)",
        bin.display()
    );
    bin
}

/// Runs `cmd`, killed after two minutes (a hang is a failure, not a stall).
fn run(mut cmd: Command) -> Output {
    let child = cmd
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("mpirun (Open MPI) is installed");
    let id = child.id();
    let start = Instant::now();
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || tx.send(child.wait_with_output()));
    loop {
        if let Ok(out) = rx.recv_timeout(Duration::from_millis(200)) {
            return out.unwrap();
        }
        if start.elapsed() > Duration::from_secs(120) {
            let _ = Command::new("kill").arg("-9").arg(id.to_string()).status();
            panic!("{cmd:?} hung");
        }
    }
}

fn mpirun(ranks: usize) -> Command {
    let mut c = Command::new("mpirun");
    c.args(["--oversubscribe", "--allow-run-as-root", "-np"])
        .arg(ranks.to_string());
    c
}

fn out_dir() -> PathBuf {
    let d = std::env::temp_dir().join(format!("hisplat-distributed-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn ranks_render_every_method_as_one_process() {
    let dir = out_dir();
    let bin = binary();
    let mut checked = 0;
    // (A plane every third slice: the ranks' slabs cut planes that lie
    // apart.)
    for (method, extra) in [
        ("raycast", &[][..]),
        ("standard", &[]),
        ("fast", &[]),
        ("fast", &["--stride", "3"]),
        ("complete", &[]),
        ("intermediate", &[]),
        ("wavelet", &[]),
    ] {
        for shaded in [false, true] {
            let mut args: Vec<String> = [
                "render",
                "--method",
                method,
                "--size",
                "96x96",
                "--threads",
                "1",
                "--azimuth",
                "35",
                "--elevation",
                "30",
                // A distributed render takes no segments, so `auto` leaves
                // them out there: the single process must too.
                "--preintegration",
                "0",
                "--shading",
            ]
            .map(String::from)
            .to_vec();
            args.push(if shaded { "on" } else { "off" }.into());
            args.extend(extra.iter().map(|a| a.to_string()));
            if method == "wavelet" {
                args.extend(["--phantom", "ripples:32", "--levels", "2"].map(String::from));
            }
            let single = dir.join(format!("{method}-{}-{shaded}.png", extra.len()));
            let mut one = Command::new(&bin);
            one.args(&args).arg("-o").arg(&single);
            let out = run(one);
            assert!(
                out.status.success(),
                "{}",
                String::from_utf8_lossy(&out.stderr)
            );
            let reference = Image::read_png(&single).unwrap();
            for ranks in 1..=3 {
                let path = dir.join(format!("{method}-{}-{shaded}-{ranks}.png", extra.len()));
                let mut c = mpirun(ranks);
                c.arg(&bin)
                    .args(&args)
                    .arg("--distributed")
                    .arg("-o")
                    .arg(&path);
                let out = run(c);
                let log = String::from_utf8_lossy(&out.stderr);
                assert!(
                    out.status.success(),
                    "{method} {extra:?} {ranks} ranks: {log}"
                );
                let e = compare(&Image::read_png(&path).unwrap(), &reference).unwrap();
                assert!(
                    e.max_abs <= 1.0 && e.mean_abs <= 0.01,
                    "{method} {extra:?} shaded {shaded}, {ranks} ranks: {e:?}"
                );
                if ranks == 1 {
                    assert_eq!(
                        std::fs::read(&path).unwrap(),
                        std::fs::read(&single).unwrap()
                    );
                } else {
                    assert!(log.contains(&format!("{ranks} ranks")), "{log}");
                }
                checked += 1;
            }
        }
    }
    assert_eq!(checked, 42);
    let _ = std::fs::remove_dir_all(&dir);
}

/// Without `mpirun` a distributed render is one rank: the same bytes.
#[test]
fn without_mpirun_it_is_one_rank() {
    let dir = out_dir().join("alone");
    std::fs::create_dir_all(&dir).unwrap();
    let (a, b) = (dir.join("a.png"), dir.join("b.png"));
    let mut plain = Command::new(binary());
    plain.args(["render", "--size", "64x64", "-o"]).arg(&a);
    let mut alone = Command::new(binary());
    alone
        .args(["render", "--size", "64x64", "--distributed", "-o"])
        .arg(&b);
    assert!(run(plain).status.success());
    let out = run(alone);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
    let _ = std::fs::remove_dir_all(&dir);
}

/// Rank 1 is handed a damaged file (Open MPI's `a : b` runs two programs
/// in one job): the job ends, non-zero, with rank 0 saying which rank
/// failed and why — and rank 0, whose file is fine, does not wait forever.
#[test]
fn a_failing_rank_is_reported_by_rank_0() {
    let dir = out_dir().join("failing");
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("bad.nii");
    std::fs::write(&bad, b"not a volume at all").unwrap();
    let good = dir.join("good.nii");
    let mut phantom = Command::new(binary());
    phantom.args(["phantom", "sphere:16", "-o"]).arg(&good);
    assert!(run(phantom).status.success());
    let bin = binary();
    let mut c = mpirun(1);
    c.arg(&bin)
        .args(["render", "--distributed", "--input"])
        .arg(&good)
        .arg("-o")
        .arg(dir.join("x.png"))
        .args([":", "-np", "1"])
        .arg(&bin)
        .args(["render", "--distributed", "--input"])
        .arg(&bad)
        .arg("-o")
        .arg(dir.join("x.png"));
    let out = run(c);
    let log = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{log}");
    assert!(log.contains("rank 1: ") && log.contains("bad.nii"), "{log}");
    assert!(!log.contains("rank 0: "), "{log}");
    assert!(!dir.join("x.png").exists());
    let _ = std::fs::remove_dir_all(&dir);
}
