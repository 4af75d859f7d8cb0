//! The row status codes: one per kind of error, each named in `STATUS`.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

use fastcable_core::error::STATUS;
use fastcable_core::CableError;

#[test]
fn every_error_has_its_own_named_status() {
    let errors = [
        CableError::InvalidInput {
            name: "x",
            value: f64::NAN,
            reason: "test",
        },
        CableError::NotConverged {
            iterations: 1,
            residual: 1.0,
        },
        CableError::SlackCable { cable: 0, tension: 0.0 },
        CableError::Singular { what: "test" },
    ];
    let codes: Vec<i8> = errors.iter().map(CableError::status).collect();
    assert_eq!(codes, [1, 2, 3, 4]);
    for code in codes {
        assert!(STATUS.iter().any(|(c, _)| *c == code));
    }
    assert_eq!(STATUS[0], (0, "ok"));
    let mut names: Vec<&str> = STATUS.iter().map(|(_, n)| *n).collect();
    names.dedup();
    assert_eq!(names.len(), STATUS.len());
}
