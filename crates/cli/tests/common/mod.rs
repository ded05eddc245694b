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
