//! Parameter files: defaults, round trip, partial overrides, validation errors, no panics.

use env_core::{Error, Params, Vehicle};
use proptest::prelude::*;

#[test]
fn shipped_default_files_equal_the_built_in_defaults() {
    let shipped = include_str!("../params/default.json");
    assert_eq!(Params::from_json(shipped).unwrap(), Params::auv());
    let buoy = include_str!("../params/buoy.json");
    assert_eq!(Params::from_json(buoy).unwrap(), Params::buoy());
}

#[test]
fn json_round_trip_is_exact() {
    for p in [Params::auv(), Params::buoy(), Params::buoy_sea()] {
        let back = Params::from_json(&p.to_json()).unwrap();
        assert_eq!(back, p);
    }
    let mut odd = Params::auv();
    odd.mass.cg_z = 0.01 + 0.002; // not representable in short decimal form
    odd.episode.target_depth_range = Some([10.0, 60.0]);
    assert_eq!(Params::from_json(&odd.to_json()).unwrap(), odd);
}

#[test]
fn a_partial_file_overrides_only_what_it_names() {
    let p = Params::from_json(r#"{"mass": {"cg_z": 0.02}, "episode": {"target_depth": 40}}"#).unwrap();
    let mut expect = Params::auv();
    expect.mass.cg_z = 0.02;
    expect.episode.target_depth = 40.0;
    assert_eq!(p, expect);
    assert_eq!(Params::from_json("{}").unwrap(), Params::auv());
}

#[test]
fn a_file_naming_the_buoy_starts_from_the_buoy_defaults() {
    let p = Params::from_json(r#"{"vehicle": "buoy"}"#).unwrap();
    assert_eq!(p, Params::buoy());
    assert_eq!(p.vehicle, Vehicle::Buoy);
}

fn field_of(e: Error) -> String {
    match e {
        Error::InvalidParameter { field, .. } => field,
        Error::ParameterFormat { path, .. } => path,
        other => panic!("unexpected error {other:?}"),
    }
}

#[test]
fn unknown_fields_are_rejected_by_name() {
    let e = Params::from_json(r#"{"hull": {"lenght": 3.0}}"#).unwrap_err();
    let msg = e.to_string();
    assert!(msg.contains("lenght"), "{msg}");
    assert!(msg.contains("hull"), "{msg}");
    let e = Params::from_json(r#"{"colour": "red"}"#).unwrap_err();
    assert!(e.to_string().contains("colour"), "{e}");
}

#[test]
fn wrong_types_name_the_path() {
    let e = Params::from_json(r#"{"vbs": {"max_flow": "fast"}}"#).unwrap_err();
    assert_eq!(field_of(e.clone()), "vbs.max_flow", "{e}");
    let e = Params::from_json(r#"{"hydrodynamics": {"preset": "cfd"}}"#).unwrap_err();
    assert!(e.to_string().contains("preset"), "{e}");
    let e = Params::from_json("[1, 2]").unwrap_err();
    assert!(matches!(e, Error::ParameterFormat { .. }));
    let e = Params::from_json("{not json").unwrap_err();
    assert!(matches!(e, Error::ParameterFormat { .. }));
}

#[test]
fn each_kind_of_invalid_value_names_field_value_and_rule() {
    let cases: &[(&str, &str, &str)] = &[
        (r#"{"hull": {"max_diameter": -0.35}}"#, "hull.max_diameter", "positive"),
        (r#"{"hull": {"length": 4.0}}"#, "hull.length", "must equal"),
        (r#"{"vbs": {"tank_capacity": 0}}"#, "vbs.tank_capacity", "positive"),
        (r#"{"vbs": {"efficiency": 1.5}}"#, "vbs.efficiency", "(0, 1]"),
        (r#"{"vbs": {"pressure_knee": 1.0}}"#, "vbs.pressure_knee", "[0, 1)"),
        (
            r#"{"hydrodynamics": {"z_w": 0.5}}"#,
            "hydrodynamics.z_w",
            "must not be positive",
        ),
        (
            r#"{"hydrodynamics": {"drag_table_intervals": 1}}"#,
            "hydrodynamics.drag_table_intervals",
            "between",
        ),
        (
            r#"{"sensors": {"depth": {"noise": -1}}}"#,
            "sensors.depth.noise",
            "negative",
        ),
        (
            r#"{"timing": {"physics_step": 0.3}}"#,
            "timing.physics_step",
            "whole number",
        ),
        (
            r#"{"episode": {"target_depth": 150}}"#,
            "episode.target_depth",
            "[0, 100]",
        ),
        (
            r#"{"episode": {"target_depth_range": [50, 20]}}"#,
            "episode.target_depth_range",
            "low <= high",
        ),
        (
            r#"{"episode": {"start_depth_range": [40, 20]}}"#,
            "episode.start_depth_range",
            "low <= high",
        ),
        (
            r#"{"episode": {"start_depth_range": [20, 100]}}"#,
            "episode.start_depth_range[1]",
            "[0, 100)",
        ),
        (
            r#"{"water": {"current": {"period": [900, 300]}}}"#,
            "water.current.period",
            "low <= high",
        ),
        (
            r#"{"randomization": {"water_density": [1020, 3000]}}"#,
            "randomization.water_density[1]",
            "[500, 2000]",
        ),
        (
            r#"{"episode": {"max_time": 0.5}}"#,
            "episode.max_time",
            "control_period",
        ),
    ];
    for (json, field, rule) in cases {
        let e = Params::from_json(json).unwrap_err();
        let msg = e.to_string();
        match &e {
            Error::InvalidParameter {
                field: f,
                rule: r,
                value,
            } => {
                assert_eq!(f, field, "{json}: {msg}");
                assert!(r.contains(rule), "{json}: rule {r:?} lacks {rule:?}");
                assert!(!value.is_empty());
            }
            other => panic!("{json}: expected InvalidParameter, got {other:?}"),
        }
    }
}

#[test]
fn non_finite_values_are_rejected() {
    let mut p = Params::auv();
    p.mass.cg_x = f64::NAN;
    assert_eq!(field_of(p.validate().unwrap_err()), "mass.cg_x");
    let mut p = Params::auv();
    p.water.density = f64::INFINITY;
    assert_eq!(field_of(p.validate().unwrap_err()), "water.density");
    // JSON has no NaN literal: serde rejects it at parse time.
    assert!(Params::from_json(r#"{"water": {"density": NaN}}"#).is_err());
}

fn arb_json() -> impl Strategy<Value = serde_json::Value> {
    use serde_json::Value;
    let leaf = prop_oneof![
        Just(Value::Null),
        any::<bool>().prop_map(Value::Bool),
        any::<f64>()
            .prop_filter("finite", |x| x.is_finite())
            .prop_map(|x| serde_json::json!(x)),
        any::<i64>().prop_map(|x| serde_json::json!(x)),
        "[a-z_]{0,12}".prop_map(Value::String),
    ];
    leaf.prop_recursive(4, 64, 8, |inner| {
        let keys = prop_oneof![
            Just("hull".to_string()),
            Just("vbs".to_string()),
            Just("timing".to_string()),
            Just("episode".to_string()),
            Just("sensors".to_string()),
            Just("max_flow".to_string()),
            Just("physics_step".to_string()),
            Just("target_depth_range".to_string()),
            Just("vehicle".to_string()),
            "[a-z_]{1,10}",
        ];
        prop_oneof![
            prop::collection::vec(inner.clone(), 0..4).prop_map(serde_json::Value::Array),
            prop::collection::btree_map(keys, inner, 0..5)
                .prop_map(|m| serde_json::Value::Object(m.into_iter().collect())),
        ]
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    #[test]
    fn random_bytes_never_panic(bytes in prop::collection::vec(any::<u8>(), 0..256)) {
        let text = String::from_utf8_lossy(&bytes);
        let _ = Params::from_json(&text);
    }

    #[test]
    fn random_json_never_panics_and_accepted_files_validate(v in arb_json()) {
        if let Ok(p) = Params::from_json(&v.to_string()) {
            prop_assert!(p.validate().is_ok());
        }
    }

    #[test]
    fn random_values_in_known_fields_never_panic(x in any::<f64>(), field in 0usize..6) {
        let paths = ["hull.length", "vbs.max_flow", "timing.physics_step", "episode.target_depth", "water.density", "mass.cg_z"];
        let (section, key) = paths[field].split_once('.').unwrap();
        let json = format!("{{\"{section}\": {{\"{key}\": {}}}}}", if x.is_finite() { x.to_string() } else { "1e999".into() });
        let _ = Params::from_json(&json);
    }
}
