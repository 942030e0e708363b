//! Each rule the project adds to the paper's law (`controller/src/rules/`,
//! docs/deviations.md) against a terrain where it matters: with every rule
//! on the run passes every bar and the rule's flag in the status record
//! shows it acting; with its switch off (`[controller.rules] NAME = false`)
//! the same run misses a bar and the flag never shows. The terrains are
//! runs of the families the rules were made for.

use std::path::PathBuf;
use std::process::Command;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// A 7.3 cm step down whose lower plane is rolled 0.123 rad and pitched
/// 0.111 rad, with the edge yawed -0.28 rad (run 35 of
/// families/paper_down.toml). Each time a wheel is lowered onto the lower
/// plane the minimal-norm motion lowers the wheel behind it too: without
/// the corner floor link 6 went 3.9 mm into the rear plane's corner. With
/// it the run passes every bar (clearance within -1 mm), and the log shows
/// the floor's row at work.
#[test]
fn the_corner_floor_keeps_the_links_over_a_step_down_off_its_corner() {
    let log = rule_regression(
        &["corner_floor"],
        "corner",
        "scenarios/paper_any.toml",
        "height = -0.0730\nroll = 0.1233\npitch = 0.1107\nedge_yaw = -0.2795\n\
         distance = 0.675\nheading = 0.4044\n",
    );
    let acted = cycles_flagged(&log, "rule_corner_floor", "straddle");
    assert!(acted > 0, "the corner floor never acted");
}

/// A 3.1 cm step down whose lower plane rises away from the edge (pitched
/// -0.066 rad, rolled 0.15 rad; run 194 of families/paper_down.toml). The
/// approach carries the head past the edge at the rear plane's height until
/// wheel 2 is at it, and the lower plane comes up to meet the front links:
/// without the overhang's floor link 1 went 15.7 mm into it just before
/// the head adaptive motion. With it the run passes every bar, and the log
/// shows the floor lifting during the approach.
#[test]
fn the_overhang_floor_keeps_the_head_over_a_rising_lower_plane() {
    let log = rule_regression(
        &["overhang_floor"],
        "overhang",
        "scenarios/paper_any.toml",
        "height = -0.0313\nroll = 0.1498\npitch = -0.0655\nedge_yaw = 0.0095\n\
         distance = 1.400\nheading = -0.0084\n",
    );
    let acted = cycles_flagged(&log, "rule_overhang_floor", "approach");
    assert!(acted > 0, "the overhang's floor never acted");
}

/// A 7.8 cm step down for the seven-wheel robot (run 76 of
/// families/n7.toml). Lowering the front onto it while the lifting term
/// raises wheel 2 folds the front part: without the head adaptive motion's
/// joint guard pitch joint 4 reached its limit, the command was scaled to
/// nothing from then on, and the robot stayed at the edge for the rest of
/// the run (4774 cycles angle-limited). With it the run crosses and passes
/// every bar, no joint limit bound.
#[test]
fn the_joint_guard_keeps_the_head_adaptive_motion_moving_onto_a_deep_step() {
    rule_regression(
        &["joint_guard"],
        "guard",
        "scenarios/n7_any.toml",
        "height = -0.0782\nroll = -0.1337\npitch = -0.0455\nedge_yaw = 0.0201\n\
         distance = 1.151\nheading = 0.4950\n",
    );
}

/// A 5.7 cm step up, rolled 0.133 rad and pitched -0.061 rad, the edge
/// yawed 0.255 rad, for the seven-wheel robot (run 30 of families/n7.toml
/// with seed 5). The head adaptive motion rests the robot on wheels 3.. and
/// turning the front part to its target carried the centre of mass toward
/// that narrow support's edge: without the support's null-space term the
/// margin fell to 5.4 mm. With it the run passes every bar (margin at least
/// 10 mm), and the predicted margin ends the motion higher than it began,
/// toward `margin_stop`.
#[test]
fn the_head_adaptive_motion_keeps_the_centre_of_mass_inside_the_rear_support() {
    let log = rule_regression(
        &["support_governor", "no_lift_while_hanging"],
        "ham-support",
        "scenarios/n7_any.toml",
        "height = 0.0573\nroll = 0.1334\npitch = -0.0614\nedge_yaw = 0.2549\n\
         distance = 0.696\nheading = -0.1620\n",
    );
    let margins = column_in_phase(&log, "support_margin_m", "head_adaptive");
    assert!(margins.len() > 20, "no head adaptive motion logged");
    let (first, last) = (margins[0], margins[margins.len() - 1]);
    assert!(first < 0.03, "the support was wide from the start: {first}");
    assert!(last > first + 0.003, "margin {first} -> {last}");
}

/// An 11.6 cm step up, rolled 0.125 rad and pitched 0.116 rad (run 65 of
/// families/paper.toml with seed 4). The landing row made `H3-tilde` near
/// singular there (its smallest singular value 0.039 with the row), and the
/// damping that shared by every row let `r` drift: link 10 went 2.26 mm
/// into the front plane. With (31) in two priorities the paper's rows stay
/// well conditioned while the landing row acts, and the run passes.
#[test]
fn the_landing_row_takes_nothing_from_the_papers_rows() {
    let log = rule_regression(
        &["landing_row"],
        "priority",
        "scenarios/paper_any.toml",
        "height = 0.1164\nroll = 0.1248\npitch = 0.1162\nedge_yaw = 0.0408\n\
         distance = 1.470\nheading = 0.3778\n",
    );
    let landing = cells_in_phase(&log, "rule_landing_row", "straddle");
    let sigma = column_in_phase(&log, "sigma_min", "straddle");
    assert_eq!(landing.len(), sigma.len());
    let while_landing: Vec<f64> = landing
        .iter()
        .zip(&sigma)
        .filter(|(l, _)| **l == "1")
        .map(|(_, s)| *s)
        .collect();
    assert!(while_landing.len() > 100, "the landing row never acted");
    let lowest = while_landing.iter().copied().fold(f64::INFINITY, f64::min);
    assert!(lowest > 0.05, "the paper's rows near singular: {lowest}");
}

/// A 4.6 cm step up at the edge's point ahead of the start, rolled -0.143
/// rad and yawed 0.223 rad, met 23° off its normal (run 23 of
/// families/paper_up.toml with seed 2). Where the robot crosses, the roll
/// has turned the step into a 4-15 mm step down: each front-end transition
/// lowers the next wheel onto the front plane's extension while it is still
/// behind the edge, below the rear plane. The tail went 9.7 mm into the rear
/// plane and the robot tipped. The corner floor takes the `c_psi_1` row's
/// place there as before a step down, so the wheel waits above the rear
/// plane until it is past the edge, and the run passes every bar.
#[test]
fn the_corner_floor_holds_a_wheel_over_the_rear_plane_where_a_rolled_step_turns_down() {
    let log = rule_regression(
        &["rolled_edge"],
        "twisted-edge",
        "scenarios/paper_any.toml",
        "height = 0.0463\nroll = -0.1430\npitch = 0.1412\nedge_yaw = 0.2234\n\
         distance = 0.647\nheading = 0.3984\n",
    );
    let transition = cells_in_phase(&log, "front_transition", "straddle");
    let floor = cells_in_phase(&log, "rule_corner_floor", "straddle");
    let held = transition
        .iter()
        .zip(&floor)
        .filter(|(t, f)| **t == "1" && **f == "1")
        .count();
    assert!(
        held > 100,
        "the floor held {held} cycles of a front-end transition"
    );
}

/// A 7.2 cm step down rolled 0.145 rad and pitched -0.135 rad, its edge
/// yawed by -0.28 rad, the seven-wheel robot 1.28 m before it and heading
/// -0.48 rad off its normal (run 132 of families/n7.toml with seed 2). As a
/// front-end transition lowers wheel 2, the corner floor holds the link
/// behind it off the corner. When its row took `c_psi_1`'s place,
/// `H3-tilde`'s smallest singular value fell to 0.03, the damping left `r`
/// unmet, link 8 went 3.4 mm into the corner and the robot tipped for a
/// cycle. Met through `c_psi_1`'s rate, the floor leaves the task's rows as
/// they are: no floored cycle of a front-end transition is damped, and the
/// run passes every bar, the support margin among them.
#[test]
fn the_corner_floor_acts_through_c_psi_1s_rate_without_damping_the_task() {
    let log = passing_run(
        "floor-rate",
        "scenarios/n7_any.toml",
        "height = -0.0716\nroll = 0.1453\npitch = -0.1349\nedge_yaw = -0.2758\n\
         distance = 1.281\nheading = -0.4775\n",
    );
    let transition = cells_in_phase(&log, "front_transition", "straddle");
    let floor = cells_in_phase(&log, "rule_corner_floor", "straddle");
    let damping = column_in_phase(&log, "damping", "straddle");
    let floored: Vec<f64> = (0..transition.len())
        .filter(|&i| transition[i] == "1" && floor[i] == "1")
        .map(|i| damping[i])
        .collect();
    assert!(
        floored.len() > 20,
        "the floor acted {} cycles",
        floored.len()
    );
    assert!(
        floored.iter().all(|&d| d == 0.0),
        "damped floored cycles: {}",
        floored.iter().filter(|&&d| d > 0.0).count()
    );
}

/// A 7.8 cm step down rolled -0.134 rad, met 28° off its normal (run 76 of
/// families/paper.toml with seed 1). In the first front-end transition the
/// connection part's motion drags the rear end sideways, and the
/// rear-plane part's yaw joint 11, which (32) alone moves, swung to its
/// limit; the uniform scaling then stopped the robot there for good. The
/// straddle's joint guard holds it at 0.9 `psi_lim` (1.414 rad) and the run
/// passes every bar.
#[test]
fn the_straddle_joint_guard_keeps_a_rear_yaw_joint_off_its_limit() {
    let log = rule_regression(
        &["joint_guard"],
        "straddle-guard",
        "scenarios/paper_any.toml",
        "height = -0.0782\nroll = -0.1337\npitch = -0.0455\nedge_yaw = 0.0201\n\
         distance = 1.151\nheading = 0.4950\n",
    );
    let joint_11 = column_in_phase(&log, "psi_11_rad", "straddle");
    let largest = joint_11.iter().fold(0.0_f64, |a, q| a.max(q.abs()));
    let guard = 0.9 * std::f64::consts::FRAC_PI_2;
    assert!(
        largest > guard - 0.01 && largest < guard + 1e-3,
        "joint 11 reached {largest} rad"
    );
}

/// A 3.2 cm step up rolled -0.128 rad and pitched -0.144 rad, its edge
/// yawed 0.33 rad, for the seven-wheel robot (run 47 of families/n7.toml
/// with seed 10). The head adaptive motion ends with the head 5.7 cm
/// behind the edge, and the front hangs from wheel 3 for 24 s while the
/// head carries wheel 1 to the edge. Governed on the present margin, the
/// swing slowed only once that margin was small; running it back then
/// whipped the rear part's yaw joints, the margin fell to 8.3 mm just
/// before wheel 1 landed, and joint 11 then bound its limit. Governed on
/// the margin predicted for the landing, the run passes every bar (margin
/// at least 10 mm).
#[test]
fn the_governor_slows_the_swing_for_the_margin_predicted_at_the_landing() {
    let log = passing_run(
        "lookahead",
        "scenarios/n7_any.toml",
        "height = 0.03169223060888537\nroll = -0.1281935336093221\n\
         pitch = -0.1443169622623422\nedge_yaw = 0.33218188308717544\n\
         distance = 0.7445746629124247\nheading = -0.1882384891443673\n",
    );
    let present = column_in_phase(&log, "support_margin_m", "straddle");
    let governed = column_in_phase(&log, "governed_margin_m", "straddle");
    assert_eq!(present.len(), governed.len());
    let ahead = present
        .iter()
        .zip(&governed)
        .filter(|&(p, g)| *g < *p - 0.005)
        .count();
    assert!(
        ahead > 20,
        "the look ahead lowered the margin in {ahead} cycles"
    );
}

/// A 4.4 cm step up pitched -0.111 rad and rolled 0.146 rad, its edge
/// yawed 0.31 rad, met 28° off its normal, for the seven-wheel robot (run
/// 52 of families/n7.toml with seed 6). Where the head adaptive motion
/// lays the front part on the front plane's extension, the extension lies
/// below the rear plane under wheel 1: laid on it, wheel 1 went 13.8 mm
/// into the rear plane. The front tilt lays it on the plane turned about
/// the head instead, by about 0.08 rad at the motion's end, and falls to
/// nothing while the head carries wheel 1 toward the edge: the run passes
/// every bar.
#[test]
fn the_front_tilt_keeps_wheel_1_above_the_rear_plane_where_the_extension_lies_below_it() {
    let log = rule_regression(
        &["front_tilt"],
        "front-tilt",
        "scenarios/n7_any.toml",
        "height = 0.0437\nroll = 0.1456\npitch = -0.1113\nedge_yaw = 0.3095\n\
         distance = 1.156\nheading = -0.4887\n",
    );
    let ham = column_in_phase(&log, "front_tilt_rad", "head_adaptive");
    let largest = ham.iter().copied().fold(0.0, f64::max);
    assert!((0.05..0.2).contains(&largest), "largest tilt {largest}");
    let straddle = column_in_phase(&log, "front_tilt_rad", "straddle");
    let cantilevered = column_in_phase(&log, "cantilevered", "straddle");
    let first_landing = cantilevered.iter().position(|&c| c == 0.0).unwrap();
    assert!(
        straddle[first_landing] == 0.0,
        "tilt {} when wheel 1 lands",
        straddle[first_landing]
    );
}

/// A 4.5 cm step up at `p_front`, rolled -0.14 rad, met 23° off its normal
/// (run 91 of families/paper_up.toml with seed 2). The head adaptive motion
/// lands the head 6.6 cm behind the edge on the front plane's extension,
/// 11 mm above the rear plane; (46) swung toward `+y_f` would then carry it
/// 17 cm along the edge, to where the roll has taken the extension below
/// the rear plane: the head went 21 mm into it. The swing starts toward
/// `-y_f` instead, where the step is higher, and the run passes every bar.
#[test]
fn the_swing_starts_toward_the_higher_step_where_the_other_side_takes_the_head_into_the_rear_plane()
{
    let log = rule_regression(
        &["rolled_edge", "head_floor"],
        "swing-side",
        "scenarios/paper_any.toml",
        "height = 0.0451\nroll = -0.1405\npitch = 0.0825\nedge_yaw = 0.1582\n\
         distance = 0.991\nheading = 0.3993\n",
    );
    let y = column_in_phase(&log, "y_hd_m", "straddle");
    // 10 s of straddling: (46) has swung by A sin(2 pi 10 / T) = 0.16 m
    assert!(
        y[200] < y[0] - 0.1,
        "the swing went from {} to {}",
        y[0],
        y[200]
    );
}

/// A 5.0 cm step up pitched -0.125 rad and rolled -0.130 rad, its edge
/// yawed 0.24 rad, met 16° off its normal, for the seven-wheel robot (run
/// 10 of families/n7_up.toml with seed 1). Right after the front-end
/// transition to wheel 3 the landing row drives `c_psi_1` from 0.09 rad
/// to zero while the paper's rows are solved damped (`sigma_min` 0.039).
/// Projected through the damped `I - H^+ H`, the landing row's motion
/// moved `r`: the rear-end wheel's height fell 4.3 mm below `r_w` in the
/// model, the plant pitched the front part to make up for it, the next
/// wheel hung 2.4 mm over the front plane, and the rear-end transition
/// that followed left the robot on a support 2.9 mm around its centre of
/// mass. Through the exact projector the support keeps the bar and `r` is
/// met at every switch. The run still misses the clearance bar (the head
/// link 1.5-1.9 mm into the front plane), so only these bars are asserted.
#[test]
fn the_landing_row_leaves_r_met_while_the_papers_rows_are_damped() {
    let (_, summary, log) = judged_run(
        "damped-priority",
        "scenarios/n7_any.toml",
        "height = 0.05031170058967099\nroll = -0.12979613028930015\n\
         pitch = -0.12537637673904115\nedge_yaw = 0.24066437121754358\n\
         distance = 1.428232401974141\nheading = 0.28606228469716155\n",
        None,
    );
    for bar in ["support", "r_at_switch", "crossed"] {
        assert!(
            summary.contains(&format!("PASS {bar}:")),
            "{bar} missed:\n{summary}"
        );
    }
    let damped = column_in_phase(&log, "damping", "straddle");
    let landing = column_in_phase(&log, "rule_landing_row", "straddle");
    let both = damped
        .iter()
        .zip(&landing)
        .filter(|&(d, l)| *d > 0.0 && *l == 1.0)
        .count();
    assert!(both > 100, "the landing row acted damped in {both} cycles");
}

/// The numbers in column `name` in the cycles of `phase` in `log`.
fn column_in_phase(log: &str, name: &str, phase: &str) -> Vec<f64> {
    cells_in_phase(log, name, phase)
        .into_iter()
        .filter_map(|v| v.parse().ok())
        .collect()
}

/// The cells of column `name` in the cycles of `phase` in `log`.
fn cells_in_phase<'a>(log: &'a str, name: &str, phase: &str) -> Vec<&'a str> {
    let mut lines = log.lines().filter(|l| !l.starts_with('#'));
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |h: &str| header.iter().position(|&x| x == h).unwrap();
    let (c, ph) = (col(name), col("phase"));
    lines
        .map(|l| l.split(',').collect::<Vec<_>>())
        .filter(|v| v[ph] == phase)
        .map(|v| v[c])
        .collect()
}

/// Run `scenario` on one listed terrain, assert it passes every bar, and
/// return its log.
fn passing_run(name: &str, scenario: &str, terrain: &str) -> String {
    let (passed, summary, log) = judged_run(name, scenario, terrain, None);
    assert!(passed, "{summary}");
    log
}

/// A 4.2 cm step down, rolled -0.113 rad, pitched -0.076 rad, its edge
/// yawed -0.31 rad, met from 0.77 m with the sensor (run 64 of
/// families/paper_sensed.toml, seed 1): the approach never reaches the
/// edge, and without the limit watchdog the robot drives at the joint
/// speed limit for the rest of the run (over 100 s without a break). With
/// it the robot is stopped 5 s into that stretch, every later command is
/// zero, and the summary says when and why.
#[test]
fn the_limit_watchdog_stops_a_run_driving_at_its_limits() {
    let terrain = "height = -0.0423\nroll = -0.1133\npitch = -0.0762\nedge_yaw = -0.3123\n\
                   distance = 0.771\nheading = -0.1991\n";
    let scenario = "scenarios/paper_any_sensed.toml";
    let longest_bound = |log: &str| {
        let mut lines = log.lines().filter(|l| !l.starts_with('#'));
        let header: Vec<&str> = lines.next().unwrap().split(',').collect();
        let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
        let (speed, angle) = (col("speed_limited"), col("angle_limited"));
        let (mut best, mut now) = (0, 0);
        for l in lines {
            let cells: Vec<&str> = l.split(',').collect();
            let bound = |c: usize| matches!(cells[c], "1" | "true");
            now = if bound(speed) || bound(angle) {
                now + 1
            } else {
                0
            };
            best = best.max(now);
        }
        best
    };
    // the departure watchdog off: the head of this stuck run is off its
    // target too, and that watchdog would stop it first
    let departure = Some("departure_watchdog");
    let (_, summary, log) = judged_run("watchdog", scenario, terrain, departure);
    assert!(
        summary.contains("the limit watchdog stopped the robot at t = "),
        "{summary}"
    );
    assert!(flagged(&log, "rule_limit_watchdog") > 0);
    // at dt = 0.05 s, 5 s is 100 cycles
    assert!(longest_bound(&log) <= 101, "{}", longest_bound(&log));
    let both = Some("limit_watchdog,departure_watchdog");
    let (_, summary, off) = judged_run("watchdog", scenario, terrain, both);
    assert!(!summary.contains("limit watchdog"), "{summary}");
    assert_eq!(flagged(&off, "rule_limit_watchdog"), 0);
    assert!(longest_bound(&off) > 1000, "{}", longest_bound(&off));
}

/// The departure watchdog (docs/deviations.md): a wheel sliding sideways
/// while the robot straddles (a fault the model has no term for) pushes the
/// head off its target; the robot is stopped 2 s after the head is more
/// than 0.1 m off, the summary and the flag say why, and every later
/// command is zero. Without it the robot drives on, the head metres off.
#[test]
fn the_departure_watchdog_stops_a_robot_whose_head_left_its_target() {
    let slip = "slip_wheel = 9\nslip_start = 150.0\nslip_duration = 30.0\nslip_speed = 0.1\n";
    let run = |off: Option<&str>| {
        let rules = off.map_or(String::new(), |rule| format!("{rule} = false\n"));
        faulted_condition1("departure", off.unwrap_or("all"), slip, &rules)
    };
    let (summary, log) = run(None);
    assert!(
        summary.contains("the departure watchdog stopped the robot at t = "),
        "{summary}"
    );
    let mut lines = log.lines().filter(|l| !l.starts_with('#'));
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (flag, halted) = (col("rule_departure_watchdog"), col("halted_at_s"));
    let (x, xd, y, yd) = (col("x_h_m"), col("x_hd_m"), col("y_h_m"), col("y_hd_m"));
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    let first = rows
        .iter()
        .position(|r| r[flag] == "1")
        .expect("the watchdog acted");
    // the head had been more than 0.1 m off for the 2 s (10 cycles) before
    let off = |r: &Vec<&str>| {
        let f = |c: usize| r[c].parse::<f64>().unwrap();
        (f(x) - f(xd)).hypot(f(y) - f(yd))
    };
    assert!(rows[first - 10..=first].iter().all(|r| off(r) > 0.1));
    assert!(off(&rows[first - 11]) <= 0.1);
    // from then on: stopped, flagged, every joint rate zero
    let rates: Vec<usize> = (0..header.len())
        .filter(|&i| header[i].starts_with("psi_dot_"))
        .collect();
    assert!(rates.len() == 17);
    // until the robot resumes (rules::resume) at the earliest 2 s later
    let resumed = col("resumed_at_s");
    let stopped: Vec<_> = rows[first..]
        .iter()
        .take_while(|r| r[resumed].is_empty())
        .collect();
    assert!(
        stopped.len() >= 10,
        "resumed after {} cycles",
        stopped.len()
    );
    for r in stopped {
        assert_eq!(r[flag], "1");
        assert_eq!(r[halted], rows[first][halted]);
        assert!(rates.iter().all(|&i| r[i].parse::<f64>().unwrap() == 0.0));
    }
    let (summary, log) = run(Some("departure_watchdog"));
    assert!(!summary.contains("departure watchdog"), "{summary}");
    assert_eq!(flagged(&log, "rule_departure_watchdog"), 0);
}

/// Condition 1 with the head's wheel sliding sideways at 0.1 m/s for 3 s
/// while straddling (from 150 s): the departure watchdog stops the robot at
/// 154.4 s. Without resuming it stays at the edge to the end; with it the
/// robot moves on once it has stood still for 2 s with its support
/// predicted, its target moved through the head, and reaches the front
/// plane. It resumes at most three times.
#[test]
fn after_a_halt_the_robot_moves_on_once_it_stands_still_on_its_support() {
    let slip = "slip_wheel = 1\nslip_start = 150.0\nslip_duration = 3.0\nslip_speed = 0.1\n";
    let run = |resume: bool| {
        let rules = format!("resume = {resume}\n");
        faulted_condition1("resume", &resume.to_string(), slip, &rules)
    };
    let (summary, log) = run(false);
    assert!(summary.contains("reached the front plane: NO"), "{summary}");
    assert!(summary.contains("the departure watchdog stopped the robot at t = 154.4 s"));
    assert_eq!(flagged(&log, "rule_resume"), 0);
    let (summary, log) = run(true);
    assert!(
        summary.contains("reached the front plane: yes"),
        "{summary}"
    );
    let resumes = flagged(&log, "rule_resume");
    assert!((1..=3).contains(&resumes), "{resumes} resumes");
    // it stood still for 2 s first: the halt at 154.4 s, the resume 2 s
    // after the head stopped
    let mut lines = log.lines().filter(|l| !l.starts_with('#'));
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (t, resumed) = (col("t_s"), col("resumed_at_s"));
    let first = lines
        .map(|l| l.split(',').collect::<Vec<_>>())
        .find(|r| !r[resumed].is_empty())
        .unwrap();
    let at: f64 = first[t].parse().unwrap();
    assert!(at >= 154.4 + 2.0, "resumed at {at}");
}

/// Condition 1 with `faults` as its `[faults]` table and `rules` as its
/// `[controller.rules]`, run through the command line (`name`-`tag` names
/// its folder): its summary and its log.
fn faulted_condition1(name: &str, tag: &str, faults: &str, rules: &str) -> (String, String) {
    let dir = std::env::temp_dir().join(format!("snakecross-{name}-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut text = std::fs::read_to_string(root().join("scenarios/condition1.toml")).unwrap();
    text.push_str(&format!("\n[faults]\n{faults}"));
    if !rules.is_empty() {
        text.push_str(&format!("\n[controller.rules]\n{rules}"));
    }
    let scenario = dir.join("faulted.toml");
    std::fs::write(&scenario, text).unwrap();
    let out = dir.join("out");
    let o = Command::new(env!("CARGO_BIN_EXE_snakecross"))
        .args(["run", scenario.to_str().unwrap(), "--report-only", "--out"])
        .arg(&out)
        .current_dir(root())
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let read = |f: &str| std::fs::read_to_string(out.join(f)).unwrap();
    (read("summary.txt"), read("log.csv"))
}

/// The regression test of `rules` on one terrain: with every rule on the
/// run passes and each rule's flag is set in some cycle; with any one of
/// them off it misses a bar and that rule's flag is never set. Returns the
/// passing run's log.
fn rule_regression(rules: &[&str], name: &str, scenario: &str, terrain: &str) -> String {
    let log = passing_run(name, scenario, terrain);
    for rule in rules {
        let flag = format!("rule_{rule}");
        assert!(
            flagged(&log, &flag) > 0,
            "{rule} never acted in the passing run"
        );
        let (passed, summary, off) = judged_run(name, scenario, terrain, Some(rule));
        assert!(!passed, "the run passes with {rule} off:\n{summary}");
        assert!(summary.contains("FAIL"), "{summary}");
        assert_eq!(flagged(&off, &flag), 0, "{rule} acted while off");
    }
    log
}

/// Run `scenario` on one listed terrain, with the rule `off` switched off:
/// whether it passed every bar, its summary (with the verdict) and its log.
fn judged_run(
    name: &str,
    scenario: &str,
    terrain: &str,
    off: Option<&str>,
) -> (bool, String, String) {
    // `off`: the rules switched off, comma-separated
    let tag = off.unwrap_or("all").replace(',', "-");
    let dir = std::env::temp_dir().join(format!(
        "snakecross-rules-{name}-{tag}-{}",
        std::process::id()
    ));
    std::fs::create_dir_all(&dir).unwrap();
    let mut text = std::fs::read_to_string(root().join(scenario)).unwrap();
    if let Some(rules) = off {
        text.push_str("\n[controller.rules]\n");
        for rule in rules.split(',') {
            text.push_str(&format!("{rule} = false\n"));
        }
    }
    let copy = dir.join("scenario.toml");
    std::fs::write(&copy, text).unwrap();
    let family = dir.join("family.toml");
    std::fs::write(
        &family,
        format!(
            "scenario = {:?}\noutput = \"unused\"\npass_rate = 1.0\n\
             [[terrain]]\n{terrain}",
            copy.to_str().unwrap()
        ),
    )
    .unwrap();
    let out = dir.join("out");
    let o = Command::new(env!("CARGO_BIN_EXE_snakecross"))
        .args(["sweep", family.to_str().unwrap(), "--only", "1", "--out"])
        .arg(&out)
        .current_dir(root())
        .output()
        .unwrap();
    let read = |file: &str| std::fs::read_to_string(out.join("run001").join(file));
    let (Ok(summary), Ok(log)) = (read("summary.txt"), read("log.csv")) else {
        panic!(
            "{}{}",
            String::from_utf8_lossy(&o.stdout),
            String::from_utf8_lossy(&o.stderr)
        );
    };
    std::fs::remove_dir_all(&dir).ok();
    (o.status.success(), summary, log)
}

/// The cycles in `log` whose column `flag` is 1.
fn flagged(log: &str, flag: &str) -> usize {
    ["approach", "head_adaptive", "straddle", "on_front"]
        .iter()
        .map(|phase| cycles_flagged(log, flag, phase))
        .sum()
}

/// The cycles of `phase` in `log` whose column `flag` is 1.
fn cycles_flagged(log: &str, flag: &str, phase: &str) -> usize {
    cells_in_phase(log, flag, phase)
        .into_iter()
        .filter(|&v| v == "1")
        .count()
}
