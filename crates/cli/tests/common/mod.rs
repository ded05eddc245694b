//! Helpers shared by the command-line tests.
#![allow(dead_code)]

use std::process::Command;

/// The `slosh` binary under test.
pub fn slosh() -> Command {
    Command::new(env!("CARGO_BIN_EXE_slosh"))
}

/// Runs `slosh args` and asserts it fails with one line on stderr, no
/// panic, containing every string of `expect`; returns that line.
pub fn assert_refused(args: &[&str], expect: &[&str]) -> String {
    let out = slosh().args(args).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr).to_string();
    assert!(!out.status.success(), "{args:?} should fail");
    assert!(!err.contains("panicked"), "{args:?} panicked: {err}");
    assert_eq!(
        err.trim_end().lines().count(),
        1,
        "{args:?}: not one line: {err}"
    );
    for e in expect {
        assert!(err.contains(e), "{args:?}: `{e}` not in `{err}`");
    }
    err
}

/// Asserts `path` is a PNG of `size` pixels that decodes whole, of a
/// plausible file size for a chart with text (more than 10 kB: a blank
/// image of that size compresses to a few hundred bytes; under 5 MB).
pub fn assert_png(path: &std::path::Path, size: (u32, u32)) {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert_eq!(
        &bytes[..8],
        b"\x89PNG\r\n\x1a\n",
        "{}: not a PNG",
        path.display()
    );
    assert!(
        (10_000..5_000_000).contains(&bytes.len()),
        "{}: {} bytes",
        path.display(),
        bytes.len()
    );
    let mut r = png::Decoder::new(std::io::Cursor::new(&bytes))
        .read_info()
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut buf = vec![0; r.output_buffer_size()];
    let info = r
        .next_frame(&mut buf)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert_eq!((info.width, info.height), size, "{}", path.display());
    // Not one flat colour: the chart drew something.
    let px = &buf[..info.buffer_size()];
    let first = &px[..3];
    assert!(
        px.chunks(3).any(|p| p != first),
        "{}: a blank image",
        path.display()
    );
}

/// Asserts `path` is SVG (XML with an `<svg>` root, more than 2 kB, under
/// 5 MB); returns its text.
pub fn assert_svg(path: &std::path::Path) -> String {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert!(
        (2_000..5_000_000).contains(&text.len()),
        "{}: {} bytes",
        path.display(),
        text.len()
    );
    let doc = roxmltree::Document::parse(&text)
        .unwrap_or_else(|e| panic!("{}: not XML: {e}", path.display()));
    assert_eq!(
        doc.root_element().tag_name().name(),
        "svg",
        "{}",
        path.display()
    );
    text
}

/// `slosh run scene -o out` with `extra` arguments; its output.
pub fn run_scene(
    scene: &std::path::Path,
    out: &std::path::Path,
    extra: &[&str],
) -> std::process::Output {
    slosh()
        .args(["run", scene.to_str().unwrap(), "-o", out.to_str().unwrap()])
        .args(extra)
        .output()
        .unwrap()
}

/// [`run_scene`], asserting that it succeeded (stderr on failure).
pub fn run_scene_ok(scene: &std::path::Path, out: &std::path::Path, extra: &[&str]) {
    let res = run_scene(scene, out, extra);
    assert!(
        res.status.success(),
        "{}",
        String::from_utf8_lossy(&res.stderr)
    );
}
