//! Adversarial STEP files, each generated here from a real one (the classes parser-robustness
//! work and importer CVEs cover): each is read correctly or refused with exit 2 and a one-line
//! message; never a panic, a stack overflow, a hang (10 s) or memory beyond 10 × the file's
//! size plus a constant.

mod common;
use common::*;
use std::path::Path;
use std::time::{Duration, Instant};

/// How one run ended.
struct Run {
    code: i32,
    stderr: String,
    seconds: f64,
    peak_mb: f64,
}

/// `weldmap mesh FILE --size 8` with a 10 s limit, its peak memory from the kernel (wait4).
// the child is reaped by wait4 below, which std's Child cannot know
#[allow(clippy::zombie_processes)]
fn run(file: &Path) -> Run {
    let d = tempfile::tempdir().unwrap();
    let (out, err) = (d.path().join("m.obj"), d.path().join("err.txt"));
    let t = Instant::now();
    let child = std::process::Command::new(bin())
        .args([
            "mesh",
            file.to_str().unwrap(),
            "--size",
            "8",
            "-o",
            out.to_str().unwrap(),
        ])
        .stdout(std::process::Stdio::null())
        .stderr(std::fs::File::create(&err).unwrap())
        .spawn()
        .unwrap();
    let pid = child.id() as libc::pid_t;
    let (mut status, mut usage) = (0, unsafe { std::mem::zeroed::<libc::rusage>() });
    loop {
        // SAFETY: wait4 on our own child, with valid pointers to locals
        let r = unsafe { libc::wait4(pid, &mut status, libc::WNOHANG, &mut usage) };
        if r == pid {
            break;
        }
        if t.elapsed() > Duration::from_secs(10) {
            unsafe { libc::kill(pid, libc::SIGKILL) };
            panic!("{}: no answer within 10 s", file.display());
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    let code = if libc::WIFEXITED(status) {
        libc::WEXITSTATUS(status)
    } else {
        panic!(
            "{}: killed by signal {}",
            file.display(),
            libc::WTERMSIG(status)
        );
    };
    Run {
        code,
        stderr: std::fs::read_to_string(&err).unwrap(),
        seconds: t.elapsed().as_secs_f64(),
        peak_mb: usage.ru_maxrss as f64 / 1024.0,
    }
}

fn base() -> String {
    std::fs::read_to_string(model("semi_annulus.step")).unwrap()
}

/// The DATA section of `text` with `entities` added before its ENDSEC.
fn with_entities(text: &str, entities: &str) -> String {
    let k = text.rfind("ENDSEC;").unwrap();
    format!("{}{entities}\n{}", &text[..k], &text[k..])
}

/// Every class: its file, and what the run must show (exit code, a piece of stderr).
fn classes() -> Vec<(&'static str, Vec<u8>, i32, &'static str)> {
    let s = base();
    let point = "#25 = CARTESIAN_POINT('',(31.,0.,0.));";
    assert!(s.contains(point));
    let bspline = "B_SPLINE_CURVE(2,(#87,#88,#89,#90,#91,#92,#93),";
    assert!(s.contains(bspline));
    let million: String = (0..1_000_000)
        .map(|k| format!("#{}=A({k});\n", 1000 + k))
        .collect();
    let schema = |name: &str| {
        let a = s.find("FILE_SCHEMA((").unwrap();
        let b = a + s[a..].find(";").unwrap();
        format!("{}FILE_SCHEMA(('{name}')){}", &s[..a], &s[b..])
    };
    let header_only = s[..s.find("DATA;").unwrap()].to_string() + "END-ISO-10303-21;\n";
    vec![
        (
            "long_string",
            with_entities(
                &s,
                &format!("#900=PRODUCT_CATEGORY('{}','');", "x".repeat(40_000)),
            )
            .into_bytes(),
            0,
            "",
        ),
        (
            "deep_lists",
            with_entities(
                &s,
                &format!("#900=A({}1{});", "(".repeat(10_000), ")".repeat(10_000)),
            )
            .into_bytes(),
            0,
            "entity #900 left out: lists nested more than 64 deep",
        ),
        (
            "reference_cycle",
            with_entities(&s, "#900=A(#901);\n#901=B(#900);").into_bytes(),
            0,
            "2 entities (#900, #901) refer back to themselves through references",
        ),
        (
            "dangling_reference",
            s.replace(point, "#25 = CARTESIAN_POINT('',#9999);")
                .into_bytes(),
            2,
            "no face could be converted",
        ),
        (
            "id_beyond_2_63",
            with_entities(&s, "#99999999999999999999=A(1);").into_bytes(),
            2,
            "is beyond 2^63",
        ),
        (
            "coordinate_1e400",
            s.replace(point, "#25 = CARTESIAN_POINT('',(1.E400,0.,0.));")
                .into_bytes(),
            2,
            "entity #25 left out: the real 1.E400 is out of range",
        ),
        (
            "coordinate_nan",
            s.replace(point, "#25 = CARTESIAN_POINT('',(NaN,0.,0.));")
                .into_bytes(),
            2,
            "entity #25 left out",
        ),
        (
            "coordinate_inf",
            s.replace(point, "#25 = CARTESIAN_POINT('',(inf,0.,0.));")
                .into_bytes(),
            2,
            "entity #25 left out",
        ),
        ("utf8_bom", format!("\u{feff}{s}").into_bytes(), 0, ""),
        ("crlf", s.replace('\n', "\r\n").into_bytes(), 0, ""),
        (
            "nul_bytes",
            s.replacen("FILE_NAME", "FILE\0NAME", 1).into_bytes(),
            0,
            "NUL byte(s) in the text, read as blanks",
        ),
        (
            "x2_escapes",
            s.replacen("FILE_NAME('", "FILE_NAME('\\X2\\00E400FC\\X0\\", 1)
                .into_bytes(),
            0,
            "",
        ),
        (
            "duplicate_ids",
            with_entities(&s, "#25=A(1);").into_bytes(),
            0,
            "is defined again (first at line",
        ),
        (
            "missing_endsec",
            s.as_bytes()[..s.rfind("ENDSEC;").unwrap()].to_vec(),
            0,
            "has no ENDSEC",
        ),
        (
            "missing_end_iso",
            s.replace("END-ISO-10303-21;", "").into_bytes(),
            0,
            "no END-ISO-10303-21",
        ),
        (
            "header_only",
            header_only.into_bytes(),
            2,
            "no DATA section",
        ),
        (
            "ap203_schema",
            schema("CONFIG_CONTROL_DESIGN").into_bytes(),
            0,
            "",
        ),
        (
            "ap242_schema",
            schema("AP242_MANAGED_MODEL_BASED_3D_ENGINEERING_MIM_LF { 1 0 10303 442 1 1 4 }")
                .into_bytes(),
            0,
            "",
        ),
        (
            "million_entities",
            with_entities(&s, &million).into_bytes(),
            0,
            "",
        ),
        (
            "bspline_degree_1e6",
            s.replace(
                bspline,
                "B_SPLINE_CURVE(1000000,(#87,#88,#89,#90,#91,#92,#93),",
            )
            .into_bytes(),
            // a PCURVE's 2-D curve: edges are read on their 3-D curves, so the face still is
            0,
            "entity #86 left out: B-spline curve of degree 1000000",
        ),
        (
            "bspline_knots_claimed",
            s.replace(
                "B_SPLINE_CURVE_WITH_KNOTS((1,2,2,2,2,1)",
                "B_SPLINE_CURVE_WITH_KNOTS((1,2,2,2,2,1000000)",
            )
            .into_bytes(),
            // the PCURVE's 2-D curve again: the face is read on its 3-D curves
            0,
            "they do not agree",
        ),
        // tolerant reading: what OpenCASCADE reads past
        (
            "comment_before_header",
            format!("/* written by hand */\n{s}").into_bytes(),
            0,
            "",
        ),
        (
            "malformed_unit_context",
            s.replace(
                "#97 = ( NAMED_UNIT(*) PLANE_ANGLE_UNIT() SI_UNIT($,.RADIAN.) );",
                "#97 = ( NAMED_UNIT(*) PLANE_ANGLE_UNIT() SI_UNIT($,.RADIAN.) ;",
            )
            .into_bytes(),
            0,
            "entity #97 left out",
        ),
        (
            "dollar_in_list",
            s.replace(
                "#100 = PRODUCT_RELATED_PRODUCT_CATEGORY('part',$,(#7));",
                "#100 = PRODUCT_RELATED_PRODUCT_CATEGORY('part',$,(#7,$));",
            )
            .into_bytes(),
            0,
            "",
        ),
    ]
}

#[test]
fn adversarial_step_files_are_read_or_refused_in_one_line() {
    let d = tempfile::tempdir().unwrap();
    let mut table = vec![];
    for (name, bytes, code, says) in classes() {
        let f = d.path().join(format!("{name}.step"));
        std::fs::write(&f, &bytes).unwrap();
        let r = run(&f);
        assert!(
            !r.stderr.contains("internal error") && !r.stderr.contains("panicked"),
            "{name}: {}",
            r.stderr
        );
        assert_eq!(r.code, code, "{name}: {}", r.stderr);
        assert!(
            r.stderr.contains(says),
            "{name}: expected '{says}' in: {}",
            r.stderr
        );
        if code == 2 {
            // the error is one line naming the file; warnings (naming lines) may come before it
            let last = r.stderr.lines().last().unwrap_or("");
            assert!(
                last.starts_with("weldmap: ") && last.contains(&format!("{name}.step")),
                "{name}: {}",
                r.stderr
            );
            assert!(!d.path().join("m.obj").exists());
        }
        let mb = bytes.len() as f64 / 1e6;
        assert!(
            r.seconds <= 2.0 * mb + 2.0,
            "{name}: {:.1} s for a {mb:.1} MB file",
            r.seconds
        );
        assert!(
            r.peak_mb <= 10.0 * mb + 150.0,
            "{name}: {:.0} MB peak for a {mb:.1} MB file",
            r.peak_mb
        );
        table.push(format!(
            "{name}: exit {}, {:.2} s, {:.0} MB: {}",
            r.code,
            r.seconds,
            r.peak_mb,
            r.stderr
                .lines()
                .last()
                .unwrap_or("")
                .chars()
                .take(160)
                .collect::<String>()
        ));
    }
    // the table the closing note quotes: cargo test --release --test adversarial -- --nocapture
    println!("{}", table.join("\n"));
}
