//! A real Slurm cluster (one node on localhost, `scripts/slurm-local`) renders scenes as
//! array jobs through `scripts/slurm-render`; the merged images equal one-machine renders
//! byte for byte, a task that fails once is retried, and bad input stops the script.

use crate::support::{conformance_dir, ray2_bin, scratch};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn script(name: &str) -> Command {
    Command::new(Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts").join(name))
}

/// The cluster of this test, stopped when dropped (also when the test fails).
struct Cluster {
    dir: PathBuf,
}

impl Cluster {
    fn up(dir: PathBuf) -> Cluster {
        let out = script("slurm-local").arg("up").env("SLURM_LOCAL_DIR", &dir).output().unwrap();
        let cluster = Cluster { dir };
        assert!(out.status.success(), "slurm-local up: {}", String::from_utf8_lossy(&out.stderr));
        cluster
    }

    /// `scripts/slurm-render ARGS` on this cluster with `ray2` as the binary.
    fn render(&self, ray2: &Path, args: &[&str]) -> Output {
        script("slurm-render")
            .args(args)
            .env("SLURM_CONF", self.dir.join("slurm.conf"))
            .env("RAY2", ray2)
            .output()
            .unwrap()
    }
}

impl Drop for Cluster {
    fn drop(&mut self) {
        let _ = script("slurm-local").arg("down").env("SLURM_LOCAL_DIR", &self.dir).status();
    }
}

fn ok(out: Output) -> Output {
    assert!(
        out.status.success(),
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

#[test]
fn array_jobs_render_retry_and_merge_byte_identically() {
    if std::env::var_os("RAY2_SKIP_SLURM").is_some() {
        eprintln!("SKIPPED: the Slurm test (RAY2_SKIP_SLURM is set)");
        return;
    }
    assert!(
        nix::unistd::Uid::effective().is_root(),
        "the Slurm test needs root (scripts/slurm-local runs munged, slurmctld and slurmd as root); \
         RAY2_SKIP_SLURM=1 skips it"
    );
    let dir = scratch("slurm");
    let cluster = Cluster::up(dir.join("cluster"));
    let ray2 = PathBuf::from(env!("CARGO_BIN_EXE_ray2"));
    let demo = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/bunny.xml");
    let scenes = [
        conformance_dir().join("scenes/ray2/glass-ball.xml"),
        conformance_dir().join("scenes/ray1/bunny-norms.xml"),
        demo,
    ];
    for (k, scene) in scenes.iter().enumerate() {
        let (tiled, whole) = (dir.join(format!("tiled-{k}.png")), dir.join(format!("whole-{k}.png")));
        ok(cluster.render(
            &ray2,
            &[&scene.display().to_string(), "-o", &tiled.display().to_string(), "--tiles", "7"],
        ));
        ok(ray2_bin()
            .args(["render", &scene.display().to_string(), "-q", "-o", &whole.display().to_string()])
            .output()
            .unwrap());
        assert!(std::fs::read(&tiled).unwrap() == std::fs::read(&whole).unwrap(), "{}", scene.display());
        assert!(!dir.join(format!(".tiled-{k}.png.parts")).exists(), "the work folder is removed");
    }

    // Tile 3 fails once (exit 1, worth retrying): only it is resubmitted, and the image
    // is complete.
    let marker = dir.join("failed-once");
    let flaky = dir.join("flaky-ray2");
    std::fs::write(
        &flaky,
        format!(
            "#!/bin/sh\nif [ \"$SLURM_ARRAY_TASK_ID\" = 3 ] && [ ! -e '{m}' ]; then touch '{m}'; exit 1; fi\nexec '{r}' \"$@\"\n",
            m = marker.display(),
            r = ray2.display()
        ),
    )
    .unwrap();
    std::fs::set_permissions(&flaky, std::os::unix::fs::PermissionsExt::from_mode(0o755)).unwrap();
    let scene = scenes[0].display().to_string();
    let (retried, whole) = (dir.join("retried.png"), dir.join("whole-0.png"));
    let out = ok(cluster.render(&flaky, &[&scene, "-o", &retried.display().to_string(), "--tiles", "7"]));
    assert!(marker.exists(), "the task failed once");
    assert!(String::from_utf8_lossy(&out.stderr).contains("tiles 3 missing after attempt 1; resubmitting"));
    assert!(std::fs::read(&retried).unwrap() == std::fs::read(&whole).unwrap());

    // Bad input (exit 2 in every task) is never retried: the script stops with its message.
    std::fs::write(
        dir.join("bad.xml"),
        "<scene><camera type=\"PerspectiveCamera\"/><image>8 8</image><surfce/></scene>",
    )
    .unwrap();
    let bad = dir.join("bad.png");
    let out = cluster.render(
        &ray2,
        &[&dir.join("bad.xml").display().to_string(), "-o", &bad.display().to_string(), "--tiles", "3"],
    );
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("unknown element <surfce> in <scene>"), "{stderr}");
    assert!(!stderr.contains("resubmitting"), "{stderr}");
    assert!(!bad.exists());
}
