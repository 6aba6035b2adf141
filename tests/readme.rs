//! Every command of the README's `sh` blocks runs as written: each is `cargo run --release --`
//! and the binary's arguments, run here with the built binary in a fresh directory that holds
//! `models/`, and must exit 0 and write every file it names with `-o`, `--report` or `--svg`.

use std::path::{Path, PathBuf};
use std::process::Command;

const PREFIX: &str = "cargo run --release -- ";

/// The commands of the README's fenced `sh` blocks, one per line.
fn readme_commands(readme: &str) -> Vec<String> {
    let mut cmds = Vec::new();
    let mut in_sh = false;
    for line in readme.lines() {
        let fence = line.trim_start();
        if fence.starts_with("```") {
            in_sh = !in_sh && fence == "```sh";
            continue;
        }
        if in_sh && !line.trim().is_empty() {
            cmds.push(line.trim().to_string());
        }
    }
    cmds
}

/// The files a command says it writes (the outputs and the batch's directory).
fn outputs(args: &[&str]) -> Vec<PathBuf> {
    args.windows(2)
        .filter(|w| matches!(w[0], "-o" | "--output" | "--report" | "--svg"))
        .map(|w| PathBuf::from(w[1]))
        .collect()
}

#[test]
fn every_readme_command_runs_as_written() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let readme = std::fs::read_to_string(root.join("README.md")).unwrap();
    let cmds = readme_commands(&readme);
    // the main job on a bundled model comes first, and there are a handful more
    assert!(
        cmds.len() >= 6,
        "only {} sh commands in the README",
        cmds.len()
    );
    assert!(
        cmds[0].contains("mesh models/"),
        "first command: {}",
        cmds[0]
    );
    assert!(readme.contains("\ncargo test --release\n"));
    for cmd in &cmds {
        let rest = cmd
            .strip_prefix(PREFIX)
            .unwrap_or_else(|| panic!("an sh command that is not `{PREFIX}…`: {cmd}"));
        assert!(
            !rest.contains(['"', '\'', '\\', '|', '&', ';', '$']),
            "no shell syntax in a README command: {cmd}"
        );
        let args: Vec<&str> = rest.split_whitespace().collect();
        let dir = tempfile::tempdir().unwrap();
        std::os::unix::fs::symlink(root.join("models"), dir.path().join("models")).unwrap();
        let out = Command::new(env!("CARGO_BIN_EXE_weldmap"))
            .args(&args)
            .current_dir(dir.path())
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(
            out.status.success(),
            "{cmd}\nexit {:?}\n{stderr}",
            out.status
        );
        for f in outputs(&args) {
            let p = dir.path().join(&f);
            let len = std::fs::metadata(&p).map(|m| m.len()).unwrap_or(0);
            assert!(len > 0, "{cmd}: wrote no {}", f.display());
        }
        if args[0] == "batch" {
            assert!(dir.path().join("batch_out/summary.json").exists(), "{cmd}");
        }
    }
}

#[test]
fn a_block_that_is_not_sh_is_not_taken() {
    let text = "```\ncargo test --release\n```\n```sh\ncargo run --release -- inspect models/x.step\n```\n```rust\nlet a = 1;\n```\n";
    assert_eq!(
        readme_commands(text),
        ["cargo run --release -- inspect models/x.step"]
    );
}
