//! Broken vehicle files and tables: each is refused before flight with an error that names
//! the file, the line and the key (or column) at fault.

mod common;

use common::Scratch;
use rocketsim::{InputError, Vehicle};

const THRUST_CSV: &str =
    "# test motor\nburn_time_s,thrust_vac_N,mass_flow_kg_s\n0,200000,67.98\n200,200000,67.98\n";

/// A valid vehicle with a tabulated engine; every test breaks one thing in it.
const BASE: &str = r#"[vehicle]
name = "base"

[environment]
earth = "flat"
rotation = false
gravity = "constant"
atmosphere = "none"

[initial]
kind = "free"
latitude_deg = 0.0
longitude_deg = 0.0
attitude_ned_deg = [0.0, 90.0, 0.0]

[simulation]
dt_s = 0.1
end_s = 100.0
record_interval_s = 0.1

[segments.body]
dry_mass_kg = 1000.0
dry_cg_m = [0.0, 0.0, 0.0]
dry_inertia_kg_m2 = { xx = 100.0, yy = 500.0, zz = 500.0 }

[tanks.fuel]
segment = "body"
propellant_kg = 9000.0
density_kg_m3 = 1000.0
radius_m = 1.0
height_m = 5.0
bottom_m = [0.0, 0.0, 0.0]
level_sensor_m = 0.5

[engine_types.motor]
thrust_table = "thrust.csv"

[engines.main]
type = "motor"
segment = "body"
tank = "fuel"

[[sequence]]
name = "ignition"
at_s = 0.0
ignite = ["main"]

[[sequence]]
name = "cutoff"
when = { level_sensor = ["fuel"] }
cutoff = ["main"]
"#;

/// Loads `toml` (with `thrust.csv` = `csv`) and returns its errors; panics if it loads.
fn refuse(toml: &str, csv: &str) -> (Scratch, Vec<InputError>) {
    let s = Scratch::new();
    s.write("thrust.csv", csv);
    let p = s.write("vehicle.toml", toml);
    match Vehicle::load(&p) {
        Ok(_) => panic!("the vehicle should have been refused:\n{toml}"),
        Err(e) => (s, e.0),
    }
}

/// 1-based line of the first line of `text` that contains `needle`.
fn line_of(text: &str, needle: &str) -> usize {
    text.lines()
        .position(|l| l.contains(needle))
        .unwrap_or_else(|| panic!("{needle:?} not in text"))
        + 1
}

/// Asserts one of `errs` is in `file` (suffix), at `line`, for `key`, saying `says`.
fn has(errs: &[InputError], file: &str, line: usize, key: &str, says: &str) {
    let ok = errs.iter().any(|e| {
        e.file.ends_with(file)
            && e.line == Some(line)
            && e.key.as_deref() == Some(key)
            && e.message.contains(says)
    });
    let list: Vec<String> = errs.iter().map(|e| e.to_string()).collect();
    assert!(
        ok,
        "expected {file}:{line}: {key}: …{says}… among:\n{}",
        list.join("\n")
    );
    // The rendered message carries the same three facts a user needs.
    let shown = errs
        .iter()
        .find(|e| e.key.as_deref() == Some(key))
        .unwrap()
        .to_string();
    assert!(
        shown.contains(&format!("{file}:{line}")) && shown.contains(key),
        "{shown}"
    );
}

fn broken(find: &str, replace: &str) -> String {
    assert!(BASE.contains(find), "{find:?} not in BASE");
    BASE.replacen(find, replace, 1)
}

#[test]
fn the_base_vehicle_loads() {
    let s = Scratch::new();
    s.write("thrust.csv", THRUST_CSV);
    let p = s.write("vehicle.toml", BASE);
    Vehicle::load(&p).unwrap_or_else(|e| panic!("{e}"));
}

#[test]
fn unknown_key() {
    let t = broken(
        "dry_mass_kg = 1000.0",
        "dry_mass_kg = 1000.0\ndry_mas = 3.0",
    );
    let (_s, e) = refuse(&t, THRUST_CSV);
    has(
        &e,
        "vehicle.toml",
        line_of(&t, "dry_mas ="),
        "segments.body.dry_mas",
        "unknown field",
    );
}

#[test]
fn toml_syntax_error() {
    let t = broken("radius_m = 1.0", "radius_m = = 1.0");
    let (_s, e) = refuse(&t, THRUST_CSV);
    assert_eq!(e[0].line, Some(line_of(&t, "radius_m = =")), "{}", e[0]);
    assert!(e[0].file.ends_with("vehicle.toml"));
}

#[test]
fn wrong_type() {
    let t = broken("propellant_kg = 9000.0", "propellant_kg = \"lots\"");
    let (_s, e) = refuse(&t, THRUST_CSV);
    has(
        &e,
        "vehicle.toml",
        line_of(&t, "propellant_kg"),
        "tanks.fuel.propellant_kg",
        "invalid type",
    );
}

#[test]
fn negative_mass() {
    let t = broken("dry_mass_kg = 1000.0", "dry_mass_kg = -1000.0");
    let (_s, e) = refuse(&t, THRUST_CSV);
    has(
        &e,
        "vehicle.toml",
        line_of(&t, "dry_mass_kg"),
        "segments.body.dry_mass_kg",
        "positive",
    );
}

#[test]
fn inertia_breaking_the_triangle_inequality() {
    let t = broken(
        "xx = 100.0, yy = 500.0, zz = 500.0",
        "xx = 100.0, yy = 100.0, zz = 500.0",
    );
    let (_s, e) = refuse(&t, THRUST_CSV);
    has(
        &e,
        "vehicle.toml",
        line_of(&t, "dry_inertia"),
        "segments.body.dry_inertia_kg_m2",
        "triangle",
    );
}

#[test]
fn step_that_is_not_positive() {
    let t = broken("dt_s = 0.1", "dt_s = 0.0");
    let (_s, e) = refuse(&t, THRUST_CSV);
    has(
        &e,
        "vehicle.toml",
        line_of(&t, "dt_s"),
        "simulation.dt_s",
        "positive",
    );
}

#[test]
fn record_interval_not_a_multiple_of_the_step() {
    let t = broken("record_interval_s = 0.1", "record_interval_s = 0.15");
    let (_s, e) = refuse(&t, THRUST_CSV);
    has(
        &e,
        "vehicle.toml",
        line_of(&t, "record_interval_s"),
        "simulation.record_interval_s",
        "multiple",
    );
}

#[test]
fn tank_holding_more_than_it_can() {
    let t = broken("propellant_kg = 9000.0", "propellant_kg = 90000.0");
    let (_s, e) = refuse(&t, THRUST_CSV);
    has(
        &e,
        "vehicle.toml",
        line_of(&t, "propellant_kg"),
        "tanks.fuel.propellant_kg",
        "holds",
    );
}

#[test]
fn level_sensor_above_the_tank() {
    let t = broken("level_sensor_m = 0.5", "level_sensor_m = 7.0");
    let (_s, e) = refuse(&t, THRUST_CSV);
    has(
        &e,
        "vehicle.toml",
        line_of(&t, "level_sensor_m"),
        "tanks.fuel.level_sensor_m",
        "within the tank",
    );
}

#[test]
fn engine_on_an_unknown_segment() {
    let t = broken(
        "segment = \"body\"\ntank = \"fuel\"",
        "segment = \"bdy\"\ntank = \"fuel\"",
    );
    let (_s, e) = refuse(&t, THRUST_CSV);
    has(
        &e,
        "vehicle.toml",
        line_of(&t, "segment = \"bdy\""),
        "engines.main.segment",
        "bdy",
    );
}

#[test]
fn sequence_naming_an_unknown_event() {
    let t = format!("{BASE}\n[[sequence]]\nname = \"late\"\nafter = \"ignitoin\"\n");
    let (_s, e) = refuse(&t, THRUST_CSV);
    has(
        &e,
        "vehicle.toml",
        line_of(&t, "after = \"ignitoin\""),
        "sequence[2].after",
        "ignitoin",
    );
}

#[test]
fn sequence_naming_an_unknown_engine() {
    let t = broken("ignite = [\"main\"]", "ignite = [\"mian\"]");
    let (_s, e) = refuse(&t, THRUST_CSV);
    has(
        &e,
        "vehicle.toml",
        line_of(&t, "mian"),
        "sequence[0].ignite",
        "mian",
    );
}

#[test]
fn cycle_of_events() {
    let t = format!(
        "{BASE}\n[[sequence]]\nname = \"a\"\nafter = \"b\"\ndelay_s = 1.0\n\n[[sequence]]\nname = \"b\"\nafter = \"a\"\ndelay_s = 1.0\n"
    );
    let (_s, e) = refuse(&t, THRUST_CSV);
    has(
        &e,
        "vehicle.toml",
        line_of(&t, "after = \"b\""),
        "sequence[2].after",
        "cycle",
    );
}

#[test]
fn event_with_two_triggers() {
    let t = broken(
        "name = \"ignition\"\nat_s = 0.0",
        "name = \"ignition\"\nat_s = 0.0\nafter = \"cutoff\"",
    );
    let (_s, e) = refuse(&t, THRUST_CSV);
    has(
        &e,
        "vehicle.toml",
        line_of(&t, "[[sequence]]"),
        "sequence[0]",
        "exactly one",
    );
}

#[test]
fn flat_earth_that_rotates() {
    let t = broken("rotation = false", "rotation = true");
    let (_s, e) = refuse(&t, THRUST_CSV);
    has(
        &e,
        "vehicle.toml",
        line_of(&t, "rotation = true"),
        "environment.rotation",
        "flat",
    );
}

#[test]
fn missing_table_file() {
    let t = broken(
        "thrust_table = \"thrust.csv\"",
        "thrust_table = \"thrust2.csv\"",
    );
    let (_s, e) = refuse(&t, THRUST_CSV);
    assert!(
        e.iter().any(|e| e.file.ends_with("thrust2.csv")
            && e.message.contains("engine_types.motor.thrust_table")),
        "{e:?}"
    );
}

#[test]
fn table_with_a_non_monotonic_axis() {
    let csv = "burn_time_s,thrust_vac_N,mass_flow_kg_s\n0,200000,67.98\n200,200000,67.98\n100,200000,67.98\n";
    let (_s, e) = refuse(BASE, csv);
    has(&e, "thrust.csv", 4, "burn_time_s", "increas");
}

#[test]
fn table_with_nan() {
    let csv = "burn_time_s,thrust_vac_N,mass_flow_kg_s\n0,200000,67.98\n200,nan,67.98\n";
    let (_s, e) = refuse(BASE, csv);
    has(&e, "thrust.csv", 3, "thrust_vac_N", "number");
}

#[test]
fn table_with_a_short_row() {
    let csv = "burn_time_s,thrust_vac_N,mass_flow_kg_s\n0,200000,67.98\n200,200000\n";
    let (_s, e) = refuse(BASE, csv);
    assert!(
        e.iter()
            .any(|e| e.file.ends_with("thrust.csv") && e.line == Some(3)),
        "{e:?}"
    );
}

#[test]
fn table_missing_a_column() {
    let csv = "burn_time_s,thrust_vac_N\n0,200000\n200,200000\n";
    let (_s, e) = refuse(BASE, csv);
    assert!(
        e.iter()
            .any(|e| e.file.ends_with("thrust.csv") && e.message.contains("mass_flow_kg_s")),
        "{e:?}"
    );
}

#[test]
fn negative_mass_flow_in_a_table() {
    let csv = "burn_time_s,thrust_vac_N,mass_flow_kg_s\n0,200000,67.98\n200,200000,-1\n";
    let (_s, e) = refuse(BASE, csv);
    has(&e, "thrust.csv", 3, "mass_flow_kg_s", "negative");
}

#[test]
fn thrust_table_that_runs_out_before_the_burn_ends() {
    // 9000 kg at 67.98 kg/s burns for ~125 s (to the sensor); the table stops at 60 s.
    let csv = "burn_time_s,thrust_vac_N,mass_flow_kg_s\n0,200000,67.98\n60,200000,67.98\n";
    let (_s, e) = refuse(BASE, csv);
    has(
        &e,
        "vehicle.toml",
        line_of(BASE, "type = \"motor\""),
        "engines.main.type",
        "extend the table",
    );
}

#[test]
fn every_error_is_reported_at_once() {
    let t = broken("dry_mass_kg = 1000.0", "dry_mass_kg = -1.0").replacen(
        "dt_s = 0.1",
        "dt_s = -0.1",
        1,
    );
    let (_s, e) = refuse(&t, THRUST_CSV);
    assert!(e.len() >= 2, "{e:?}");
}

#[test]
fn an_engine_ignited_twice() {
    let t = format!("{BASE}\n[[sequence]]\nname = \"relight\"\nat_s = 50.0\nignite = [\"main\"]\n");
    let (_s, e) = refuse(&t, THRUST_CSV);
    // The line of the second `ignite` (the first is the base's).
    let line = t
        .lines()
        .enumerate()
        .filter(|(_, l)| l.starts_with("ignite"))
        .nth(1)
        .unwrap()
        .0
        + 1;
    has(
        &e,
        "vehicle.toml",
        line,
        "sequence[2].ignite",
        "ignites once",
    );
}

#[test]
fn an_endless_run() {
    let t = broken("end_s = 100.0", "end_s = inf");
    let (_s, e) = refuse(&t, THRUST_CSV);
    has(
        &e,
        "vehicle.toml",
        line_of(&t, "end_s"),
        "simulation.end_s",
        "must come after",
    );
}

#[test]
fn a_condition_on_nan() {
    let t = format!(
        "{BASE}\n[[sequence]]\nname = \"never\"\nwhen = {{ quantity = \"altitude_m\", above = nan }}\n"
    );
    let (_s, e) = refuse(&t, THRUST_CSV);
    has(
        &e,
        "vehicle.toml",
        line_of(&t, "above = nan"),
        "sequence[2].when",
        "finite",
    );
}

#[test]
fn a_clearance_check_without_its_window() {
    let t = format!(
        "{BASE}\n[segments.lid]\nparent = \"body\"\norigin_m = [5.0, 0.0, 0.0]\ndry_mass_kg = 1.0\ndry_cg_m = [0.0, 0.0, 0.0]\ndry_inertia_kg_m2 = {{ xx = 1.0, yy = 1.0, zz = 1.0 }}\n\n[joints.lid]\nbetween = [\"body\", \"lid\"]\nclearance_m = 0.5\n"
    );
    let (_s, e) = refuse(&t, THRUST_CSV);
    has(
        &e,
        "vehicle.toml",
        line_of(&t, "[joints.lid]"),
        "joints.lid",
        "clearance_window_s",
    );
}

#[test]
fn separation_rockets_on_a_segment_outside_the_joint() {
    let t = format!(
        "{BASE}\n[segments.lid]\nparent = \"body\"\norigin_m = [5.0, 0.0, 0.0]\ndry_mass_kg = 1.0\ndry_cg_m = [0.0, 0.0, 0.0]\ndry_inertia_kg_m2 = {{ xx = 1.0, yy = 1.0, zz = 1.0 }}\n\n[joints.lid]\nbetween = [\"body\", \"lid\"]\ndevice = \"separation-rockets\"\nrockets_on = \"hatch\"\n[[joints.lid.rockets]]\nat_m = [0.0, 0.0, 0.0]\ndirection = [1.0, 0.0, 0.0]\nthrust_table = \"thrust.csv\"\n"
    );
    let (_s, e) = refuse(&t, THRUST_CSV);
    has(
        &e,
        "vehicle.toml",
        line_of(&t, "rockets_on"),
        "joints.lid.rockets_on",
        "`body` (the parent) or `lid` (the child)",
    );
}

/// The paper vehicle with `find` replaced by `replace` in vehicle.toml: its errors.
fn paper_errors(find: &str, replace: &str) -> (String, Vec<InputError>) {
    paper_errors_all(&[(find, replace)])
}

fn paper_errors_all(edits: &[(&str, &str)]) -> (String, Vec<InputError>) {
    let edits: Vec<(&str, &str, &str)> = edits
        .iter()
        .map(|(f, r)| ("vehicle.toml", *f, *r))
        .collect();
    let (_s, p) = common::paper_copy(&edits);
    let text = std::fs::read_to_string(&p).unwrap();
    let e = Vehicle::load(&p).expect_err("must be refused").0;
    (text, e)
}

#[test]
fn a_bus_slot_that_does_not_fit_its_minor_frame() {
    // A 0.5 ms computer cycle cannot hold the two IMU polls (344 µs) and the stage-2 servo
    // controller's two messages (424 µs).
    let (t, e) = paper_errors_all(&[
        ("cycle_s = 0.02", "cycle_s = 0.0005"),
        ("dt_s = 0.01", "dt_s = 0.0005"),
    ]);
    has(
        &e,
        "vehicle.toml",
        line_of(&t, "[buses.main.terminals.servo2]"),
        "buses.main.terminals.servo2",
        "ends 768 µs into the minor frame, past its 500 µs",
    );
}

#[test]
fn a_remote_terminal_at_the_broadcast_address_or_twice_at_one() {
    let (t, e) = paper_errors(
        "[buses.main.terminals.imu2]\nrt = 2",
        "[buses.main.terminals.imu2]\nrt = 31",
    );
    let line = t.lines().position(|l| l == "rt = 31").unwrap() + 1;
    has(
        &e,
        "vehicle.toml",
        line,
        "buses.main.terminals.imu2.rt",
        "valid is 0..=30",
    );
    let (t, e) = paper_errors(
        "[buses.main.terminals.imu2]\nrt = 2",
        "[buses.main.terminals.imu2]\nrt = 1",
    );
    let line = t
        .match_indices("rt = 1\n")
        .nth(1)
        .map(|(i, _)| t[..i].lines().count() + 1)
        .unwrap();
    has(
        &e,
        "vehicle.toml",
        line,
        "buses.main.terminals.imu2.rt",
        "already `imu1`'s",
    );
}

#[test]
fn a_gimballed_engine_no_bus_carries() {
    let (t, e) = paper_errors(
        "engines = [\"booster_1\", \"booster_2\", \"booster_3\", \"booster_4\"]",
        "engines = [\"booster_1\", \"booster_2\", \"booster_3\"]",
    );
    has(
        &e,
        "vehicle.toml",
        line_of(&t, "[buses.main]"),
        "buses",
        "`booster_4` has a servo but no bus",
    );
}

#[test]
fn a_fault_in_the_vehicle_file_on_something_that_is_not_there() {
    let (t, e) = paper_errors(
        "[aero.full]",
        "[[faults]]\ntarget = \"imu7\"\nkind = \"no-response\"\nat_s = 10.0\n\n[aero.full]",
    );
    has(
        &e,
        "vehicle.toml",
        line_of(&t, "target = \"imu7\""),
        "faults[0].target",
        "unknown fault target `imu7`",
    );
}

#[test]
fn a_limit_that_is_not_a_positive_number() {
    let (t, e) = paper_errors("max_rate_deg_s = 10.0", "max_rate_deg_s = -10.0");
    has(
        &e,
        "vehicle.toml",
        line_of(&t, "max_rate_deg_s"),
        "limits.max_rate_deg_s",
        "positive",
    );
}

/// The base vehicle with an aerodynamic configuration `aero` (TOML lines after its header)
/// and its table `aero.csv` = `csv`; returns the errors and the file text.
fn refuse_aero(aero: &str, csv: &str) -> (Scratch, Vec<InputError>, String) {
    let toml = format!(
        "{BASE}\n[aero.body]\nstacks = [[\"body\"]]\nreference_area_m2 = 1.0\ntable = \"aero.csv\"\n{aero}\n"
    );
    let s = Scratch::new();
    s.write("thrust.csv", THRUST_CSV);
    s.write("aero.csv", csv);
    let p = s.write("vehicle.toml", &toml);
    match Vehicle::load(&p) {
        Ok(_) => panic!("the vehicle should have been refused:\n{toml}"),
        Err(e) => (s, e.0, toml),
    }
}

#[test]
fn aero_table_with_a_misspelt_term() {
    // `cy_alpha` without its unit: the column names the valid terms instead of being ignored.
    let csv = "# lift\nmach,cx0,cy_alpha\n0,0.5,3\n2,0.5,3\n";
    let (_s, e, _) = refuse_aero("kind = \"full\"\nreference_length_m = 1.0", csv);
    has(&e, "aero.csv", 2, "cy_alpha", "cy_alpha_per_rad");
    // In wind axes the body-axes names are the unknown ones, and the wind names are listed.
    let csv = "mach,cx0\n0,0.5\n2,0.5\n";
    let (_s, e, _) = refuse_aero("kind = \"full\"\nforce_axes = \"wind\"", csv);
    has(&e, "aero.csv", 1, "cx0", "cd0");
}

#[test]
fn aero_table_of_the_shorthand_missing_its_normal_force() {
    let csv = "mach,ca,x_cp_m,cmq_per_rad\n0,0.5,3,-10\n2,0.5,3,-10\n";
    let (_s, e, _) = refuse_aero("reference_length_m = 1.0", csv);
    has(&e, "aero.csv", 1, "cn_alpha_per_rad", "missing column");
}

#[test]
fn aero_table_with_two_incidence_axes() {
    let csv = "mach,alpha_deg,alpha_total_deg,cx0\n0,0,0,0.5\n";
    let (_s, e, _) = refuse_aero("kind = \"full\"", csv);
    has(&e, "aero.csv", 1, "alpha_total_deg", "not both");
}

#[test]
fn aero_moments_need_a_reference_length() {
    let csv = "mach,cx0,mz_wz_per_rad\n0,0.5,-10\n2,0.5,-10\n";
    let (_s, e, toml) = refuse_aero("kind = \"full\"", csv);
    // Named at the configuration (the key itself is not written).
    let line = line_of(&toml, "[aero.body]");
    has(
        &e,
        "vehicle.toml",
        line,
        "aero.body.reference_length_m",
        "positive length",
    );
}

#[test]
fn aero_table_with_both_names_of_its_drag() {
    // `cd` and `ca` are one coefficient's two names: a table with both is refused, not read
    // by one and silently rid of the other. The key named is the kind's second name.
    for (kind, csv, second) in [
        ("kind = \"tumbling\"", "mach,cd,ca\n0,1.0,0.5\n", "ca"),
        (
            "reference_length_m = 1.0",
            "mach,ca,cd,cn_alpha_per_rad,x_cp_m,cmq_per_rad\n0,0.5,1,3,3,-10\n",
            "cd",
        ),
    ] {
        let (_s, e, _) = refuse_aero(kind, csv);
        has(&e, "aero.csv", 1, second, "both `");
    }
}

#[test]
fn aero_reference_point_only_for_the_full_kind() {
    let csv = "mach,cd\n0,1.0\n";
    let (_s, e, toml) = refuse_aero(
        "kind = \"tumbling\"\nmoment_reference_m = [1.0, 0.0, 0.0]",
        csv,
    );
    let line = line_of(&toml, "moment_reference_m");
    has(
        &e,
        "vehicle.toml",
        line,
        "aero.body.moment_reference_m",
        "only a `full`",
    );
}

#[test]
fn aero_lengths_per_axis_must_be_positive() {
    let csv = "mach,mx_wx_per_rad\n0,-1\n";
    let (_s, e, toml) = refuse_aero(
        "kind = \"full\"\nreference_lengths_m = [1.0, 0.0, 1.0]",
        csv,
    );
    let line = line_of(&toml, "reference_lengths_m");
    has(
        &e,
        "vehicle.toml",
        line,
        "aero.body.reference_lengths_m",
        "three positive lengths",
    );
}

#[test]
fn a_sphere_radius_on_another_earth_or_not_positive() {
    let t = broken("earth = \"flat\"", "earth = \"flat\"\nradius_m = 6371000.0");
    let (_s, e) = refuse(&t, THRUST_CSV);
    has(
        &e,
        "vehicle.toml",
        line_of(&t, "radius_m"),
        "environment.radius_m",
        "only a `spherical`",
    );
    let t = broken(
        "earth = \"flat\"\nrotation = false\ngravity = \"constant\"",
        "earth = \"spherical\"\nradius_m = -1.0\nrotation = false\ngravity = \"point-mass\"",
    );
    let (_s, e) = refuse(&t, THRUST_CSV);
    has(
        &e,
        "vehicle.toml",
        line_of(&t, "radius_m"),
        "environment.radius_m",
        "positive radius",
    );
}

#[cfg(unix)]
#[test]
fn a_device_a_directory_or_a_huge_file_is_refused_not_read() {
    // `/dev/zero` as a table never ends: it is refused before a byte is read.
    let (_s, errs) = refuse(&broken("\"thrust.csv\"", "\"/dev/zero\""), THRUST_CSV);
    assert!(
        errs.iter()
            .any(|e| e.file == "/dev/zero" && e.message.contains("not a regular file")),
        "{errs:?}"
    );
    let e = Vehicle::load("/dev/zero").unwrap_err();
    assert!(e.to_string().contains("not a regular file"), "{e}");
    let s = Scratch::new();
    let dir = tempfile::tempdir().unwrap();
    let (_s, errs) = refuse(
        &broken(
            "\"thrust.csv\"",
            &format!("{:?}", dir.path().display().to_string()),
        ),
        THRUST_CSV,
    );
    assert!(
        errs.iter().any(|e| e.message.contains("a directory")),
        "{errs:?}"
    );
    // A file past the bound (sparse: nothing is written) is refused by its size.
    let big = s.write("big.csv", "");
    std::fs::File::options()
        .write(true)
        .open(&big)
        .unwrap()
        .set_len(rocketsim::model::source::MAX_FILE_BYTES + 1)
        .unwrap();
    let (_s, errs) = refuse(
        &broken(
            "\"thrust.csv\"",
            &format!("{:?}", big.display().to_string()),
        ),
        THRUST_CSV,
    );
    assert!(errs.iter().any(|e| e.message.contains("MiB")), "{errs:?}");
}

/// The first IMU message of the paper's ICD, as the file declares it up to its fields.
const IMU1_MESSAGE: &str = "name = \"imu1_increments\"\npayload = \"imu-increments\"\nterminal = \"imu1\"\nsubaddress = 1\ndirection = \"rt-to-bc\"\nrate_hz = 50.0";
const DV_X: &str = "{ name = \"dv_x\", word = 0, lsb = 1.0e-4, signed = true, unit = \"m/s\" }";

#[test]
fn an_icd_field_that_does_not_fit_its_word_or_its_message() {
    for (field, key, says) in [
        (
            "{ name = \"dv_x\", word = 0, bits = [16, 1], lsb = 1.0e-4, signed = true, unit = \"m/s\" }",
            "bits",
            "[16, 1] does not fit a 16-bit word",
        ),
        (
            "{ name = \"dv_x\", word = 40, lsb = 1.0e-4, signed = true, unit = \"m/s\" }",
            "word",
            "word 40 is past the largest message of 32 data words",
        ),
        (
            "{ name = \"dv_x\", word = 3, bits = [3, 0], lsb = 1.0e-4, signed = true, unit = \"m/s\" }",
            "bits",
            "overlaps field `dv_x` in word 3",
        ),
        (
            "{ name = \"dv_x\", word = 0, lsb = 1.0e-4, signed = true, unit = \"km/h\" }",
            "unit",
            "`km/h` is not a unit of `dv_x` (valid: m/s, ft/s)",
        ),
        (
            "{ name = \"dv_w\", word = 0, lsb = 1.0e-4, signed = true, unit = \"m/s\" }",
            "name",
            "`dv_w` is not a value of a `imu-increments` message (its values: dv_x, dv_y, dv_z",
        ),
    ] {
        let (t, e) = paper_errors(
            &format!("{IMU1_MESSAGE}\nfields = [\n  {DV_X}"),
            &format!("{IMU1_MESSAGE}\nfields = [\n  {field}"),
        );
        // The overlap is found at the later field; the others at the field itself.
        let (line, k) = if key == "bits" && says.starts_with("overlaps") {
            (
                line_of(&t, "{ name = \"dtheta_x\", word = 3"),
                "buses.main.messages[0].fields[3].bits".to_string(),
            )
        } else {
            (
                line_of(&t, field),
                format!("buses.main.messages[0].fields[0].{key}"),
            )
        };
        has(&e, "vehicle.toml", line, &k, says);
    }
    // A value left out is named.
    let (t, e) = paper_errors(
        &format!("{IMU1_MESSAGE}\nfields = [\n  {DV_X},\n"),
        &format!("{IMU1_MESSAGE}\nfields = [\n"),
    );
    has(
        &e,
        "vehicle.toml",
        line_of(&t, "fields = ["),
        "buses.main.messages[0].fields",
        "missing dv_x",
    );
}

#[test]
fn two_icd_messages_on_one_subaddress_or_a_rate_that_does_not_divide_the_frame() {
    // imu2's increments declared on imu1's terminal: RT 1, subaddress 1, RT→BC twice.
    let (t, e) = paper_errors(
        "name = \"imu2_increments\"\npayload = \"imu-increments\"\nterminal = \"imu2\"",
        "name = \"imu2_increments\"\npayload = \"imu-increments\"\nterminal = \"imu1\"",
    );
    let second = t.find("name = \"imu2_increments\"").unwrap();
    let sa_line = t[..second].lines().count() + 4;
    has(
        &e,
        "vehicle.toml",
        sa_line,
        "buses.main.messages[1].subaddress",
        "RT 1 subaddress 1 rt-to-bc is already message `imu1_increments`",
    );
    // And imu2 is left without its message.
    has(
        &e,
        "vehicle.toml",
        line_of(&t, "[[buses.main.messages]]"),
        "buses.main.messages",
        "terminal `imu2` has no `imu-increments` message",
    );
    // 30 Hz is not 50 Hz over a whole number of 20 ms minor frames.
    let (t, e) = paper_errors(IMU1_MESSAGE, &IMU1_MESSAGE.replace("50.0", "30.0"));
    let first = t.find("name = \"imu1_increments\"").unwrap();
    has(
        &e,
        "vehicle.toml",
        t[..first].lines().count() + 6,
        "buses.main.messages[0].rate_hz",
        "30 Hz is not the computer's 50.000000 Hz over a whole number of minor frames",
    );
    // A subaddress of the mode codes, and a direction the payload does not have.
    let (t, e) = paper_errors(
        IMU1_MESSAGE,
        &IMU1_MESSAGE
            .replace("subaddress = 1", "subaddress = 31")
            .replace("rt-to-bc", "bc-to-rt"),
    );
    has(
        &e,
        "vehicle.toml",
        t[..first].lines().count() + 4,
        "buses.main.messages[0].subaddress",
        "subaddress 31: valid is 1..=30 (0 and 31 are mode codes)",
    );
    has(
        &e,
        "vehicle.toml",
        t[..first].lines().count() + 5,
        "buses.main.messages[0].direction",
        "a `imu-increments` message is rt-to-bc, not bc-to-rt",
    );
}

#[test]
fn a_thrust_table_short_of_the_burn_is_reported_for_every_tank_it_feeds() {
    // The paper's stage-1 table cut at 40 s of burn: the core (two engines) and each of the
    // four boosters (one each) would drain their tanks after it ends. The check flows the
    // core's twins as one and integrates the boosters' identical tanks once; each tank is
    // still reported, with its own time.
    let src = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("data/paper/thrust_stage1.csv");
    let text = std::fs::read_to_string(src).unwrap();
    let cut_from = text.find("\n41.00,").expect("a row at 41 s");
    let (_s, p) = common::paper_copy(&[("thrust_stage1.csv", &text[cut_from..], "\n")]);
    let errs = match Vehicle::load(&p) {
        Ok(_) => panic!("a stage-1 table ending at 40 s should be refused"),
        Err(e) => e.0,
    };
    let short: Vec<&InputError> = errs
        .iter()
        .filter(|e| e.message.contains("extend the table"))
        .collect();
    let keys: Vec<&str> = short.iter().filter_map(|e| e.key.as_deref()).collect();
    assert_eq!(
        keys,
        [
            "engines.core_1.type",
            "engines.booster_1.type",
            "engines.booster_2.type",
            "engines.booster_3.type",
            "engines.booster_4.type"
        ],
        "{errs:?}"
    );
    // Each tank empties when the flight's exhausted cut-off comes (62.73 s, the paper's and
    // `tests/paper_flight.rs`'s), to the check's 10 ms steps and one of slack: the core's tank,
    // sized for two engines, with both of them counted.
    for e in &short {
        let about: f64 = e
            .message
            .split("until about ")
            .nth(1)
            .and_then(|r| r.split(' ').next())
            .and_then(|x| x.parse().ok())
            .unwrap_or_else(|| panic!("no time in {:?}", e.message));
        assert!((about - 62.73).abs() < 0.021, "{about} s: {:?}", e.message);
    }
}
