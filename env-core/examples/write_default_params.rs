//! Writes the built-in defaults to env-core/params/default.json (and the buoy's to buoy.json).
//! A test checks that the shipped files equal the built-in defaults.

use env_core::Params;

fn main() -> std::io::Result<()> {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/params");
    std::fs::write(format!("{dir}/default.json"), Params::auv().to_json() + "\n")?;
    std::fs::write(format!("{dir}/buoy.json"), Params::buoy().to_json() + "\n")?;
    Ok(())
}
