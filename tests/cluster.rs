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

    /// The cluster's queue: one line per job, `ID STATE` (`R` running, `PD` pending).
    fn queue(&self) -> String {
        let out = Command::new("squeue")
            .args(["-h", "-o", "%i %t"])
            .env("SLURM_CONF", self.dir.join("slurm.conf"))
            .output()
            .unwrap();
        assert!(out.status.success(), "squeue: {}", String::from_utf8_lossy(&out.stderr));
        String::from_utf8_lossy(&out.stdout).trim().to_string()
    }

    /// The memory in MB (`MinMemoryNode`, e.g. `89M`) the newest job named `name` asked for.
    fn memory_of_newest(&self, name: &str) -> u64 {
        let out = Command::new("scontrol")
            .args(["show", "job", "-o"])
            .env("SLURM_CONF", self.dir.join("slurm.conf"))
            .output()
            .unwrap();
        let jobs = String::from_utf8_lossy(&out.stdout).into_owned();
        let field = |line: &str, key: &str| {
            line.split_whitespace().find_map(|f| f.strip_prefix(key)).unwrap_or_default().to_string()
        };
        let newest = jobs
            .lines()
            .filter(|l| field(l, "JobName=") == name)
            .max_by_key(|l| field(l, "JobId=").parse::<u64>().unwrap_or(0))
            .unwrap_or_else(|| panic!("no job {name} in: {jobs}"));
        let memory = field(newest, "MinMemoryNode=");
        memory.strip_suffix('M').and_then(|m| m.parse().ok()).unwrap_or_else(|| panic!("{name}: {memory}"))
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
    // Paths with spaces, quotes, `$` and `%` (a pattern in Slurm's file names) reach every
    // task intact.
    let odd = dir.join("a b 'c' \"d\" $HOME 100%a");
    std::fs::create_dir_all(&odd).unwrap();
    let copied = odd.join("glass ball.xml");
    std::fs::copy(&scenes[0], &copied).unwrap();
    for (k, scene) in scenes.iter().enumerate() {
        let (tiled, whole) = (odd.join(format!("tiled-{k}.png")), dir.join(format!("whole-{k}.png")));
        let scene = if k == 0 { &copied } else { scene };
        ok(cluster.render(
            &ray2,
            &[&scene.display().to_string(), "-o", &tiled.display().to_string(), "--tiles", "7"],
        ));
        // The tasks map the BVH file one job built: the image of the in-house BVH.
        ok(ray2_bin()
            .args([
                "render",
                &scene.display().to_string(),
                "-q",
                "--accel",
                "bvh",
                "-o",
                &whole.display().to_string(),
            ])
            .output()
            .unwrap());
        assert!(std::fs::read(&tiled).unwrap() == std::fs::read(&whole).unwrap(), "{}", scene.display());
        assert!(!odd.join(format!(".tiled-{k}.png.parts")).exists(), "the work folder is removed");
    }
    // The last scene's jobs asked for the memory the dry run estimates for the in-house
    // BVH (the build job builds it; a tile that maps its file needs that less the
    // structure), not for the scene's own accelerator: the two requests differ by the
    // BVH's structure estimate (7 MB here; Embree's 10 MB). That estimate is a function of
    // the primitives alone; the whole figure also counts the process's own memory, which
    // differs by a megabyte between runs, so only the difference is compared.
    let dry = ray2_bin()
        .args(["render", &scenes[2].display().to_string(), "--dry-run", "--tile", "0/7", "--accel", "bvh"])
        .args(["-o", &dir.join("part.exr").display().to_string()])
        .output()
        .unwrap();
    let dry = String::from_utf8_lossy(&dry.stdout).into_owned();
    let structure: u64 = dry
        .split(" MB (")
        .nth(1)
        .and_then(|rest| rest.split(' ').next()?.parse().ok())
        .unwrap_or_else(|| panic!("no structure estimate in {dry}"));
    let asked = |name: &str| cluster.memory_of_newest(name);
    assert_eq!(asked("ray2-build") - asked("ray2-tiles"), structure, "{dry}");

    // Without the file, each task builds the scene's own accelerator (Embree by default).
    let (own, whole) = (dir.join("own.png"), dir.join("own-whole.png"));
    let scene = scenes[1].display().to_string();
    ok(cluster.render(&ray2, &[&scene, "-o", &own.display().to_string(), "--tiles", "3", "--no-bvh-file"]));
    ok(ray2_bin().args(["render", &scene, "-q", "-o", &whole.display().to_string()]).output().unwrap());
    assert!(std::fs::read(&own).unwrap() == std::fs::read(&whole).unwrap());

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

    // A task that exits 2 (bad input, the same on any retry) stops the script with its
    // message, without a retry.
    let refusing = dir.join("refusing-ray2");
    let wrapper = |path: &Path, task: &str| {
        let text = format!(
            "#!/bin/sh\nif [ -n \"$SLURM_ARRAY_TASK_ID\" ]; then {task}; fi\nexec '{}' \"$@\"\n",
            ray2.display()
        );
        std::fs::write(path, text).unwrap();
        std::fs::set_permissions(path, std::os::unix::fs::PermissionsExt::from_mode(0o755)).unwrap();
    };
    wrapper(&refusing, "echo 'ray2: error: s.xml: forged bad input' >&2; exit 2");
    let out =
        cluster.render(&refusing, &[&scene, "-o", &dir.join("r.png").display().to_string(), "--tiles", "3"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("tile 0: ray2: error: s.xml: forged bad input"), "{stderr}");
    assert!(!stderr.contains("resubmitting") && !dir.join(".r.png.parts").exists(), "{stderr}");
    // A build job that fails stops the script with its message; its tiles never run.
    let unbuilt = dir.join("unbuilt-ray2");
    std::fs::write(
        &unbuilt,
        format!(
            "#!/bin/sh\nif [ \"$1\" = build ] && [ -n \"$SLURM_JOB_ID\" ]; then echo 'ray2: error: s.xml: forged build failure' >&2; exit 2; fi\nexec '{}' \"$@\"\n",
            ray2.display()
        ),
    )
    .unwrap();
    std::fs::set_permissions(&unbuilt, std::os::unix::fs::PermissionsExt::from_mode(0o755)).unwrap();
    let out =
        cluster.render(&unbuilt, &[&scene, "-o", &dir.join("u.png").display().to_string(), "--tiles", "3"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("building the BVH file: ray2: error: s.xml: forged build failure"), "{stderr}");
    assert!(!dir.join("u.png").exists() && cluster.queue().is_empty(), "{stderr}");

    // Bad input is refused before anything is submitted: a scene that does not load, more
    // tiles than rows.
    std::fs::write(
        dir.join("bad.xml"),
        "<scene><camera type=\"PerspectiveCamera\"/><image>8 8</image><surfce/></scene>",
    )
    .unwrap();
    let bad = dir.join("bad.png").display().to_string();
    for (args, expected) in [
        (
            vec![dir.join("bad.xml").display().to_string(), "--tiles".into(), "3".into()],
            "unknown element <surfce> in <scene>",
        ),
        (vec![scene.clone(), "--tiles".into(), "1000".into()], "1000 tiles are more than the image's"),
    ] {
        let out = cluster.render(&ray2, &[&args[0], "-o", &bad, &args[1], &args[2]]);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{stderr}");
        assert!(stderr.contains(expected) && stderr.lines().count() == 1, "{stderr}");
        assert!(!Path::new(&bad).exists());
    }
    assert_eq!(cluster.queue(), "", "nothing was submitted");

    // SIGTERM while the tasks run cancels the job and removes the work folder.
    let slow = dir.join("slow-ray2");
    wrapper(&slow, "sleep 60");
    let cancelled = dir.join("cancelled.png").display().to_string();
    let mut child = script("slurm-render")
        .args([&scene, "-o", &cancelled, "--tiles", "2"])
        .env("SLURM_CONF", cluster.dir.join("slurm.conf"))
        .env("RAY2", &slow)
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let started = std::time::Instant::now();
    while !cluster.queue().contains(" R") {
        assert!(started.elapsed().as_secs() < 30, "the tasks did not start: {}", cluster.queue());
        std::thread::sleep(std::time::Duration::from_millis(100));
    }
    assert!(Command::new("kill").args(["-TERM", &child.id().to_string()]).status().unwrap().success());
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(143));
    while !cluster.queue().is_empty() {
        assert!(started.elapsed().as_secs() < 50, "the job was not cancelled: {}", cluster.queue());
        std::thread::sleep(std::time::Duration::from_millis(100));
    }
    assert!(!dir.join(".cancelled.png.parts").exists(), "the work folder is removed");
}

/// Where `tool` is on the PATH.
fn which(tool: &str) -> PathBuf {
    let paths = std::env::var_os("PATH").unwrap();
    std::env::split_paths(&paths)
        .map(|d| d.join(tool))
        .find(|p| p.exists())
        .unwrap_or_else(|| panic!("no {tool}"))
}

/// What scripts/slurm-render refuses before it needs a cluster: usage errors (exit 2, one
/// line, no stray status) and a missing Slurm (exit 1 within seconds).
#[test]
fn slurm_render_checks_its_options_and_slurm_first() {
    let dir = scratch("slurm-options");
    let run = |args: &[&str], env: &[(&str, &str)]| {
        let out =
            script("slurm-render").args(args).envs(env.iter().copied()).current_dir(&dir).output().unwrap();
        (out.status.code(), String::from_utf8_lossy(&out.stderr).into_owned())
    };
    let long = "9".repeat(5000);
    for (args, expected) in [
        (vec!["s.xml", "-o", "x.png", "--tiles"], "slurm-render: --tiles needs a value; usage:"),
        (
            vec!["s.xml", "-o", "x.png", "--tiles", "0"],
            "slurm-render: --tiles must be a whole number from 1, found \"0\"",
        ),
        (
            vec!["s.xml", "-o", "x.png", "--tiles", &long],
            "found \"9999999999999999999999999999999999999999…\"",
        ),
        (
            vec!["s.xml", "-o", "x.jpg", "--tiles", "2"],
            "x.jpg: unknown output format (expected .png, .exr or .pfm)",
        ),
        (vec!["s.xml", "-o", "nowhere/x.png", "--tiles", "2"], "nowhere: the output folder does not exist"),
        (vec!["s.xml", "--frobnicate"], "slurm-render: unknown option --frobnicate; usage:"),
    ] {
        let (code, stderr) = run(&args, &[]);
        assert_eq!(code, Some(2), "{args:?}: {stderr}");
        assert!(stderr.contains(expected) && stderr.lines().count() == 1, "{args:?}: {stderr}");
        assert!(!stderr.trim_end().ends_with(" 2"), "no stray status: {stderr}");
    }
    std::fs::write(dir.join("s.xml"), "<scene/>").unwrap();
    let ray2 = env!("CARGO_BIN_EXE_ray2");
    let started = std::time::Instant::now();
    let args = ["s.xml", "-o", "x.png", "--tiles", "2"];
    let (code, stderr) = run(&args, &[("RAY2", ray2), ("SLURM_CONF", "/nonexistent/slurm.conf")]);
    assert_eq!(code, Some(1), "{stderr}");
    assert!(
        stderr.contains("SLURM_CONF=/nonexistent/slurm.conf names no file")
            || stderr.contains("not found: this needs a Slurm client"),
        "{stderr}"
    );
    // A PATH with the shell and the tools the script uses before it looks for Slurm.
    let bin = dir.join("bin");
    std::fs::create_dir_all(&bin).unwrap();
    for tool in ["bash", "basename", "dirname", "realpath"] {
        let _ = std::fs::remove_file(bin.join(tool));
        std::os::unix::fs::symlink(which(tool), bin.join(tool)).unwrap();
    }
    let (code, stderr) = run(&args, &[("RAY2", ray2), ("PATH", bin.to_str().unwrap())]);
    assert_eq!(code, Some(1), "{stderr}");
    assert!(stderr.contains("sbatch not found: this needs a Slurm client"), "{stderr}");
    assert!(started.elapsed().as_secs() < 30, "no Slurm is found out in seconds");
    assert!(!dir.join(".x.png.parts").exists());

    // scripts/slurm-local: root up front, never removing a folder it did not make, and a
    // taken port named.
    let local = |state: &Path, port: &str| {
        let out = script("slurm-local")
            .arg("up")
            .env("SLURM_LOCAL_DIR", state)
            .env("SLURM_LOCAL_PORT", port)
            .output()
            .unwrap();
        (out.status.code(), String::from_utf8_lossy(&out.stderr).into_owned())
    };
    let foreign = dir.join("foreign");
    std::fs::create_dir_all(&foreign).unwrap();
    std::fs::write(foreign.join("keep.txt"), "mine").unwrap();
    let (code, stderr) = local(&foreign, "6817");
    assert_eq!(code, Some(1), "{stderr}");
    if !nix::unistd::Uid::effective().is_root() {
        assert!(stderr.contains("needs root"), "{stderr}");
        return;
    }
    assert!(stderr.contains("was not made by slurm-local") && foreign.join("keep.txt").exists(), "{stderr}");
    let taken = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let port = taken.local_addr().unwrap().port().to_string();
    let (code, stderr) = local(&dir.join("fresh"), &port);
    assert_eq!(code, Some(1), "{stderr}");
    assert!(stderr.contains(&format!("port {port} is taken by another process")), "{stderr}");
}
