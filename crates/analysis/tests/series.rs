//! Reading `series.csv`: good files, and a clear error (file, line, column) for each bad one.

use softdyn_analysis::{AnalysisError, DeltaOptions, Series, analyze};
use std::path::PathBuf;

fn dir() -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("series-tests");
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn write(name: &str, text: &str) -> PathBuf {
    let p = dir().join(name);
    std::fs::write(&p, text).unwrap();
    p
}

const HEADER: &str = "t,gamma,gamma_dot,height,tau_applied,sigma_xy,p_yy,pairs,kinetic_energy";

fn good_text(rows: usize) -> String {
    let mut s = format!("{HEADER}\n");
    for i in 0..rows {
        let t = 0.5 * i as f64;
        s.push_str(&format!(
            "{t},{},{},{},{},{},{},{},{}\n",
            0.001 * t,
            0.001,
            10.0 - 1e-3 * t,
            0.5,
            0.49,
            1.0,
            600 + i,
            1e-6
        ));
    }
    s
}

#[test]
fn a_full_series_reads_every_known_column() {
    let p = write("full.csv", &good_text(50));
    let s = Series::from_path(&p).unwrap();
    assert_eq!(s.len(), 50);
    assert_eq!(s.t[3], 1.5);
    assert_eq!(s.gamma[4], 0.002);
    assert_eq!(s.pairs.as_ref().unwrap()[2], 602.0);
    assert_eq!(s.height.as_ref().unwrap()[0], 10.0);
    for c in [
        &s.gamma_dot,
        &s.tau_applied,
        &s.sigma_xy,
        &s.p_yy,
        &s.kinetic_energy,
    ] {
        assert_eq!(c.as_ref().unwrap().len(), 50);
    }
    assert_eq!(s.source, p.display().to_string());
}

#[test]
fn only_t_and_gamma_are_required_in_any_order_with_extra_columns() {
    let text = "label, gamma , t\nx,0.0,0.0\ny,0.5,1.0\nz,1.5,2.0\n";
    let s = Series::from_bytes("mem", text.as_bytes()).unwrap();
    assert_eq!(s.t, vec![0.0, 1.0, 2.0]);
    assert_eq!(s.gamma, vec![0.0, 0.5, 1.5]);
    assert!(s.height.is_none() && s.pairs.is_none());
}

#[test]
fn missing_gamma_column_is_named() {
    let p = write("no-gamma.csv", "t,height\n0,1\n1,1\n");
    let e = Series::from_path(&p).unwrap_err();
    match &e {
        AnalysisError::MissingColumn { column, header, .. } => {
            assert_eq!(column, "gamma");
            assert_eq!(header, &vec!["t".to_string(), "height".to_string()]);
        }
        other => panic!("{other:?}"),
    }
    let msg = e.to_string();
    assert!(
        msg.contains("no-gamma.csv") && msg.contains("gamma"),
        "{msg}"
    );
}

#[test]
fn nan_row_is_refused_with_line_and_column() {
    let mut text = good_text(10);
    text.push_str("5.0,NaN,0,0,0,0,0,0,0\n");
    text.push_str("6.0,0.006,0,0,0,0,0,0,0\n");
    let p = write("nan.csv", &text);
    match Series::from_path(&p).unwrap_err() {
        AnalysisError::NonFinite {
            line, column, name, ..
        } => {
            assert_eq!((line, column, name.as_str()), (12, 2, "gamma"));
        }
        other => panic!("{other:?}"),
    }
    // inf in an optional column, too.
    let text = format!("{HEADER}\n0,0,0,inf,0,0,0,0,0\n");
    match Series::from_bytes("inf.csv", text.as_bytes()).unwrap_err() {
        AnalysisError::NonFinite {
            line, column, name, ..
        } => assert_eq!((line, column, name.as_str()), (2, 4, "height")),
        other => panic!("{other:?}"),
    }
}

#[test]
fn non_numeric_field_is_refused_with_line_and_column() {
    let text = "t,gamma\n0,0\n1,abc\n2,0.3\n";
    let e = Series::from_bytes("words.csv", text.as_bytes()).unwrap_err();
    assert_eq!(
        e,
        AnalysisError::NotANumber {
            file: "words.csv".into(),
            line: 3,
            column: 2,
            name: "gamma".into(),
            value: "abc".into()
        }
    );
    assert_eq!(
        e.to_string(),
        "words.csv:3: column 2 (`gamma`): `abc` is not a number"
    );
    // An empty field is not a number either.
    let e = Series::from_bytes("hole.csv", b"t,gamma\n0,0\n1,\n").unwrap_err();
    assert!(
        matches!(e, AnalysisError::NotANumber { line: 3, .. }),
        "{e:?}"
    );
}

#[test]
fn truncated_last_line_is_reported_as_truncated() {
    let mut text = good_text(20);
    // A write cut in the middle of the last row (no final newline).
    text.push_str("10.0,0.01,0.001,9.99");
    let p = write("cut.csv", &text);
    let e = Series::from_path(&p).unwrap_err();
    assert_eq!(
        e,
        AnalysisError::Truncated {
            file: p.display().to_string(),
            line: 22,
            found: 4,
            expected: 9
        }
    );
    assert!(e.to_string().contains("truncated"), "{e}");
    // Cut right after a separator.
    let e = Series::from_bytes("cut2", b"t,gamma\n0,0\n1,").unwrap_err();
    assert!(
        matches!(e, AnalysisError::NotANumber { line: 3, .. }),
        "{e:?}"
    );
    let e = Series::from_bytes("cut3", b"t,gamma\n0,0\n1").unwrap_err();
    assert!(
        matches!(
            e,
            AnalysisError::Truncated {
                line: 3,
                found: 1,
                ..
            }
        ),
        "{e:?}"
    );
}

#[test]
fn a_short_line_inside_the_file_is_ragged_not_truncated() {
    let e = Series::from_bytes("ragged", b"t,gamma\n0,0\n1\n2,0.2\n").unwrap_err();
    assert!(
        matches!(
            e,
            AnalysisError::Ragged {
                line: 3,
                found: 1,
                expected: 2,
                ..
            }
        ),
        "{e:?}"
    );
    let e = Series::from_bytes("long", b"t,gamma\n0,0,7\n").unwrap_err();
    assert!(
        matches!(
            e,
            AnalysisError::Ragged {
                line: 2,
                found: 3,
                ..
            }
        ),
        "{e:?}"
    );
}

#[test]
fn time_must_increase() {
    let e = Series::from_bytes("back", b"t,gamma\n0,0\n1,0.1\n1,0.2\n").unwrap_err();
    assert!(
        matches!(e, AnalysisError::TimeNotIncreasing { line: 4, previous, t, .. } if previous == 1.0 && t == 1.0),
        "{e:?}"
    );
    let e = Series::from_columns("cols", vec![0.0, 2.0, 1.0], vec![0.0; 3]).unwrap_err();
    assert!(
        matches!(e, AnalysisError::TimeNotIncreasing { line: 4, .. }),
        "{e:?}"
    );
    let e = Series::from_columns("cols", vec![0.0, 1.0], vec![0.0]).unwrap_err();
    assert!(matches!(e, AnalysisError::LengthMismatch { .. }), "{e:?}");
}

#[test]
fn empty_missing_and_header_only_files() {
    let p = write("empty.csv", "");
    assert!(matches!(
        Series::from_path(&p),
        Err(AnalysisError::Empty { .. })
    ));
    let missing = dir().join("does-not-exist.csv");
    let e = Series::from_path(&missing).unwrap_err();
    assert!(matches!(e, AnalysisError::Io { .. }));
    assert!(e.to_string().contains("does-not-exist.csv"));
    let e = Series::from_bytes("dup", b"t,gamma,t\n").unwrap_err();
    assert!(matches!(e, AnalysisError::DuplicateColumn { .. }), "{e:?}");
    // A header alone is a valid, empty series; analysing it says it is too short.
    let s = Series::from_bytes("header", format!("{HEADER}\n").as_bytes()).unwrap();
    assert!(s.is_empty());
    assert!(matches!(
        analyze(&s, &DeltaOptions::default()),
        Err(AnalysisError::TooShort { rows: 0, .. })
    ));
}

#[test]
fn a_three_row_file_reads_then_is_too_short() {
    let p = write("three.csv", &good_text(3));
    let s = Series::from_path(&p).unwrap();
    assert_eq!(s.len(), 3);
    let e = analyze(&s, &DeltaOptions::default()).unwrap_err();
    assert!(
        matches!(e, AnalysisError::TooShort { rows: 3, .. }),
        "{e:?}"
    );
}
