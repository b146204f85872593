//! `--deterministic`: the same run gives the same bits whatever vector units
//! the CPU offers, here imitated by hiding them from glibc.

use crate::common;

use std::path::Path;

use common::{absent_dir, assert_ran, gaitlab, smoke_preset};

/// Glibc told that the CPU has no AVX-512, AVX2, FMA or AVX: what it would
/// see on an older x86-64 CPU.
const OLD_CPU: &str = "glibc.cpu.hwcaps=-AVX512F,-AVX512VL,-AVX2,-FMA,-AVX";

fn learn(out: &Path, tunables: Option<&str>, deterministic: bool) {
    let mut cmd = gaitlab();
    if deterministic {
        cmd.arg("--deterministic");
    }
    cmd.args([
        "poses",
        "learn",
        "--preset",
        &smoke_preset(),
        "--pose",
        "3",
        "--out",
    ])
    .arg(out)
    .env_remove("GLIBC_TUNABLES");
    if let Some(t) = tunables {
        cmd.env("GLIBC_TUNABLES", t);
    }
    assert_ran(&cmd.output().unwrap());
}

fn read(dir: &Path, file: &str) -> Vec<u8> {
    std::fs::read(dir.join(file)).unwrap_or_else(|e| panic!("{}: {e}", dir.join(file).display()))
}

#[test]
fn a_deterministic_run_is_the_same_bits_on_an_older_cpu() {
    let (here, old) = (absent_dir("det-here"), absent_dir("det-old"));
    learn(&here, None, true);
    learn(&old, Some(OLD_CPU), true);
    // The fall module, the pose's network and the ZMP its pose reached (to
    // the last digit).
    for file in [
        "fall/fall_module.safetensors",
        "pose-03/q_network.safetensors",
    ] {
        assert!(read(&here, file) == read(&old, file), "{file} differs");
    }
    let result = |dir: &Path| {
        let mut r: serde_json::Value =
            serde_json::from_slice(&read(dir, "pose-03/result.json")).unwrap();
        r.as_object_mut().unwrap().remove("wall_s");
        r
    };
    assert_eq!(result(&here), result(&old));
    // The checkpoint says which kernel wrote it (tests/kernel.rs of
    // gait-learn: a resume on the other kernel is refused).
    let checkpoint =
        String::from_utf8_lossy(&read(&here, "pose-03/checkpoint.safetensors")).into_owned();
    assert!(
        checkpoint.contains(r#"\"kernel\":\"portable\""#),
        "no kernel in the checkpoint"
    );
    for dir in [here, old] {
        let _ = std::fs::remove_dir_all(dir);
    }
}

#[test]
fn info_names_the_kernel_and_the_pinned_libm() {
    let out = gaitlab()
        .args(["--deterministic", "info"])
        .env_remove("GLIBC_TUNABLES")
        .output()
        .unwrap();
    assert_ran(&out);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("kernel:   portable"), "{text}");
    if cfg!(all(target_os = "linux", target_arch = "x86_64")) {
        assert!(
            text.contains("GLIBC_TUNABLES=glibc.cpu.hwcaps=-AVX,-AVX2,-FMA,-FMA4"),
            "{text}"
        );
    }
    let out = gaitlab().arg("info").output().unwrap();
    assert!(String::from_utf8_lossy(&out.stdout).contains("kernel:   fast"));
}
