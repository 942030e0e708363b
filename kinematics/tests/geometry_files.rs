//! Robot files: the checked-in ones load; bad ones are refused with file, field and reason.

use kinematics::{FileError, Geometry};

const GOOD: &str = r#"
name = "demo"
wheels = 3
link_lengths = [0.1, 0.1, 0.1, 0.1, 0.1, 0.12]
wheel_radius = 0.03
joint_limit = 1.5
joint_speed_limit = 1.0
max_connection_wheels = 3
head_adaptive_wheels = 2
"#;

fn refused(text: &str) -> FileError {
    Geometry::from_toml(text, "robots/bad.toml").expect_err("must be refused")
}

fn expect(text: &str, field: &str, reason_has: &str) {
    let e = refused(text);
    assert_eq!(e.file, "robots/bad.toml");
    assert_eq!(e.key.as_deref(), Some(field), "{e}");
    // where the key is written, the error points at its line
    if let Some(written) = text
        .lines()
        .position(|l| l.starts_with(&format!("{field} =")))
    {
        let at = e.location.expect("a location");
        assert_eq!(at.line, written + 1, "{e}");
    }
    assert!(
        e.reason.contains(reason_has),
        "reason {:?} lacks {reason_has:?}",
        e.reason
    );
    let shown = e.to_string();
    assert!(shown.starts_with("robots/bad.toml: field `"), "{shown}");
}

#[test]
fn checked_in_robot_files_load() {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../robots");
    let paper = Geometry::from_file(format!("{root}/paper.toml")).unwrap();
    assert_eq!(
        (paper.wheels, paper.joints(), paper.link_lengths.len()),
        (9, 17, 18)
    );
    assert!(paper.link_lengths.iter().all(|&l| l == 0.0905));
    assert_eq!(
        (
            paper.wheel_radius,
            paper.max_connection_wheels,
            paper.head_adaptive_wheels
        ),
        (0.029, 4, 3)
    );
    assert_eq!(paper.joint_limit, std::f64::consts::FRAC_PI_2);
    let other = Geometry::from_file(format!("{root}/n5_unequal.toml")).unwrap();
    assert_eq!(other.wheels, 5);
    assert!(other.link_lengths.windows(2).any(|w| w[0] != w[1]));
    let g = Geometry::from_toml(GOOD, "x.toml").unwrap();
    assert_eq!(g.link(6), 0.12);
}

#[test]
fn missing_field() {
    expect(
        &GOOD.replace("wheel_radius = 0.03\n", ""),
        "wheel_radius",
        "missing field",
    );
}

#[test]
fn unknown_field() {
    expect(
        &format!("{GOOD}wheel_radus = 0.03\n"),
        "wheel_radus",
        "unknown field",
    );
}

#[test]
fn too_few_wheels() {
    expect(
        &GOOD.replace("\nwheels = 3", "\nwheels = 1"),
        "wheels",
        "from 3",
    );
}

/// Issue 40.14: a two-wheel robot passed the `wheels` check and failed on
/// `head_adaptive_wheels` ("from 2 to wheels - 1 = 1"); it is refused at
/// `wheels`, the key that is wrong.
#[test]
fn a_two_wheel_robot_is_refused_at_wheels() {
    expect(
        &GOOD.replace("\nwheels = 3", "\nwheels = 2"),
        "wheels",
        "from 3 to 64, found 2",
    );
}

/// Issue 41.5: absurd finite values are refused at their key with the range.
#[test]
fn absurd_finite_sizes_are_refused_with_their_range() {
    expect(
        &GOOD.replace("0.1, 0.12]", "0.1, 1e308]"),
        "link_lengths",
        "link 6: must be in (0, 10] m, found 1e308",
    );
    expect(
        &GOOD.replace("wheel_radius = 0.03", "wheel_radius = 1e300"),
        "wheel_radius",
        "must be in (0, 1] m",
    );
}

#[test]
fn wrong_number_of_lengths() {
    expect(
        &GOOD.replace("0.1, 0.12]", "0.12]"),
        "link_lengths",
        "expected 6 values",
    );
}

#[test]
fn lengths_must_be_finite_and_positive() {
    expect(
        &GOOD.replace("0.1, 0.12]", "0.1, -0.12]"),
        "link_lengths",
        "link 6: must be in (0, 10] m, found -0.12",
    );
    expect(
        &GOOD.replace("0.1, 0.12]", "0.1, nan]"),
        "link_lengths",
        "found NaN",
    );
    expect(
        &GOOD.replace("0.1, 0.12]", "0.1, inf]"),
        "link_lengths",
        "found infinity",
    );
    expect(
        &GOOD.replace(
            "[0.1, 0.1, 0.1, 0.1, 0.1, 0.12]",
            "[0.1, 0.1, 0.1, 0.1, 0.1, 0.0]",
        ),
        "link_lengths",
        "must be in (0, 10] m, found 0",
    );
    expect(
        &GOOD.replace("wheel_radius = 0.03", "wheel_radius = 0"),
        "wheel_radius",
        "must be in (0, 1] m, found 0",
    );
}

#[test]
fn one_length_for_all_links() {
    let text = GOOD.replace(
        "link_lengths = [0.1, 0.1, 0.1, 0.1, 0.1, 0.12]",
        "link_length = 0.2",
    );
    let g = Geometry::from_toml(&text, "x.toml").unwrap();
    assert_eq!(g.link_lengths, vec![0.2; 6]);
    expect(
        &format!("{GOOD}link_length = 0.2\n"),
        "link_length",
        "not both",
    );
    expect(
        &GOOD.replace("link_lengths = [0.1, 0.1, 0.1, 0.1, 0.1, 0.12]\n", ""),
        "link_lengths",
        "missing",
    );
}

#[test]
fn wrong_type_names_the_field() {
    expect(
        &GOOD.replace("\nwheels = 3", "\nwheels = \"three\""),
        "wheels",
        "invalid type",
    );
}

#[test]
fn connection_and_head_wheels_within_the_robot() {
    expect(
        &GOOD.replace("max_connection_wheels = 3", "max_connection_wheels = 4"),
        "max_connection_wheels",
        "from 2 to wheels = 3",
    );
    expect(
        &GOOD.replace("head_adaptive_wheels = 2", "head_adaptive_wheels = 1"),
        "head_adaptive_wheels",
        "from 2",
    );
}

#[test]
fn unreadable_file() {
    let e = Geometry::from_file("robots/does-not-exist.toml").unwrap_err();
    assert_eq!(e.file, "robots/does-not-exist.toml");
    assert!(e.reason.contains("cannot read"));
}
