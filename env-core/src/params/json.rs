//! The JSON form: a whole or partial parameter file laid over a vehicle's defaults (a deep
//! merge, unknown fields refused by name), and the tree written back.

use super::*;
use crate::error::{Error, Result};
use serde_json::Value;

impl Params {
    /// Read a whole or partial parameter file. Fields it leaves out keep the defaults of the
    /// vehicle it names (or of `base`'s vehicle when it names none, or `base` itself).
    pub fn from_json_over(base: &Params, json: &str) -> Result<Params> {
        let value: Value = serde_json::from_str(json).map_err(|e| Error::ParameterFormat {
            path: format!("line {}, column {}", e.line(), e.column()),
            message: e.to_string(),
        })?;
        Params::from_value_over(base, value)
    }

    /// Read a whole or partial parameter file over the AUV defaults.
    pub fn from_json(json: &str) -> Result<Params> {
        Params::from_json_over(&Params::auv(), json)
    }

    /// As [`Params::from_json_over`], from a parsed JSON value.
    pub fn from_value_over(base: &Params, overrides: Value) -> Result<Params> {
        if !overrides.is_object() {
            return Err(Error::ParameterFormat {
                path: ".".into(),
                message: format!("a parameter file is a JSON object, got {}", kind_of(&overrides)),
            });
        }
        // A file that names another vehicle starts from that vehicle's defaults.
        let base = match overrides.get("vehicle") {
            Some(v) => match serde_json::from_value::<Vehicle>(v.clone()) {
                Ok(vehicle) if vehicle != base.vehicle => Params::defaults(vehicle),
                Ok(_) => base.clone(),
                Err(e) => {
                    return Err(Error::ParameterFormat {
                        path: "vehicle".into(),
                        message: e.to_string(),
                    })
                }
            },
            None => base.clone(),
        };
        let mut merged = serde_json::to_value(&base).expect("parameters serialise");
        merge(&mut merged, overrides);
        let params: Params = serde_path_to_error::deserialize(merged).map_err(|e| Error::ParameterFormat {
            path: e.path().to_string(),
            message: e.inner().to_string(),
        })?;
        params.validate()?;
        Ok(params)
    }

    /// The whole tree as pretty JSON.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("parameters serialise")
    }
}

pub(super) fn kind_of(v: &Value) -> &'static str {
    match v {
        Value::Null => "null",
        Value::Bool(_) => "a boolean",
        Value::Number(_) => "a number",
        Value::String(_) => "a string",
        Value::Array(_) => "an array",
        Value::Object(_) => "an object",
    }
}

/// Deep merge: objects merge key by key, anything else replaces.
fn merge(base: &mut Value, overrides: Value) {
    match (base, overrides) {
        (Value::Object(b), Value::Object(o)) => {
            for (k, v) in o {
                match b.get_mut(&k) {
                    Some(slot) if slot.is_object() && v.is_object() => merge(slot, v),
                    // Unknown keys are inserted so that deserialisation rejects them by name.
                    _ => {
                        b.insert(k, v);
                    }
                }
            }
        }
        (slot, v) => *slot = v,
    }
}
