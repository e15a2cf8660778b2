//! A bounded, stable-toolchain fuzz harness over the same targets as `fuzz/` (cargo-fuzz):
//! the seed corpus, then random mutations of it for `FUZZ_SECONDS` per target (default 3;
//! `make test` runs 30 in release). Long runs: see `fuzz/README.md`.

#[path = "../fuzz/targets.rs"]
mod targets;

use env_core::rng::{stream, Stream};
use rand_core::RngCore;
use std::time::{Duration, Instant};

fn corpus(target: &str) -> Vec<Vec<u8>> {
    let dir = format!("{}/fuzz/corpus/{target}", env!("CARGO_MANIFEST_DIR"));
    let mut out: Vec<Vec<u8>> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{dir}: {e}"))
        .map(|e| std::fs::read(e.unwrap().path()).unwrap())
        .collect();
    out.sort();
    out
}

const INTERESTING: [&[u8]; 12] = [
    b"NaN",
    b"1e999",
    b"-0",
    b"null",
    b"[]",
    b"{}",
    b"\"x\"",
    b"true",
    b"1e-320",
    b"-1",
    b"0",
    b"99999999999999999999",
];

fn mutate(rng: &mut Stream, input: &[u8], corpus: &[Vec<u8>]) -> Vec<u8> {
    let mut v = input.to_vec();
    let rounds = 1 + rng.next_u32() % 4;
    for _ in 0..rounds {
        let pos = if v.is_empty() {
            0
        } else {
            rng.next_u32() as usize % v.len()
        };
        match rng.next_u32() % 7 {
            0 if !v.is_empty() => v[pos] ^= 1 << (rng.next_u32() % 8),
            1 if !v.is_empty() => v[pos] = rng.next_u32() as u8,
            2 => v.insert(pos, rng.next_u32() as u8),
            3 if !v.is_empty() => {
                let end = (pos + 1 + rng.next_u32() as usize % 16).min(v.len());
                v.drain(pos..end);
            }
            4 => {
                let token = INTERESTING[rng.next_u32() as usize % INTERESTING.len()];
                let end = (pos + rng.next_u32() as usize % 6).min(v.len());
                v.splice(pos..end, token.iter().copied());
            }
            5 => {
                let other = &corpus[rng.next_u32() as usize % corpus.len()];
                if !other.is_empty() {
                    let from = rng.next_u32() as usize % other.len();
                    let len = (rng.next_u32() as usize % 64).min(other.len() - from);
                    v.splice(pos..pos, other[from..from + len].iter().copied());
                }
            }
            _ => {
                // Overwrite eight bytes with an extreme f64 (actions are read as f64 bits).
                let specials = [
                    f64::NAN,
                    f64::INFINITY,
                    -f64::INFINITY,
                    f64::MAX,
                    f64::MIN_POSITIVE / 4.0,
                    -0.0,
                    1e300,
                ];
                let bytes = specials[rng.next_u32() as usize % specials.len()].to_le_bytes();
                for (k, b) in bytes.iter().enumerate() {
                    if let Some(slot) = v.get_mut(pos + k) {
                        *slot = *b;
                    }
                }
            }
        }
    }
    v.truncate(4096);
    v
}

fn run(target: &str, f: fn(&[u8])) {
    let seconds: f64 = std::env::var("FUZZ_SECONDS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(3.0);
    let seeds = corpus(target);
    for s in &seeds {
        f(s);
    }
    let mut rng = stream(0xF022);
    let deadline = Instant::now() + Duration::from_secs_f64(seconds);
    let mut executions = seeds.len();
    while Instant::now() < deadline {
        let base = &seeds[rng.next_u32() as usize % seeds.len()];
        let input = mutate(&mut rng, base, &seeds);
        let result = std::panic::catch_unwind(|| f(&input));
        if result.is_err() {
            let path = std::env::temp_dir().join(format!("vbs-fuzz-{target}-crash"));
            std::fs::write(&path, &input).unwrap();
            panic!("{target}: crash on input saved to {}", path.display());
        }
        executions += 1;
    }
    eprintln!("fuzz {target}: {executions} executions in {seconds} s, no crash");
}

#[test]
fn fuzz_parameter_parser() {
    run("params", targets::params);
}

#[test]
fn fuzz_step_commands() {
    run("step", targets::step);
}
