//! Arbitrary bytes → the scene parser and validator ([`Scene::from_str`]).
//!
//! Checks: no panic, only errors, and each error displays on one line; a scene that parses
//! survives a round trip (`to_toml`, parsed again: the same `SceneSpec`, the same TOML text),
//! also with the command line's overrides applied (`--seed`, `--plant`, `--method`). Image
//! obstacles name files relative to a folder that does not exist, so they fail to load (the
//! image reader is not this target's subject).
#![no_main]

use libfuzzer_sys::fuzz_target;
use twolink::prm::Method;
use twolink::sim::PlantPreset;
use twolink::{Overrides, Scene};

const FILE: &str = "fuzz.toml";
const BASE: &str = "/nonexistent/twolink-fuzz";

fn round_trip(scene: &Scene, what: &str) {
    let toml = scene.to_toml();
    let again = match Scene::from_str(&toml, FILE.as_ref(), BASE.as_ref()) {
        Ok(s) => s,
        Err(e) => panic!("{what}: the written scene does not parse again: {e}\n{toml}"),
    };
    assert_eq!(again.spec, scene.spec, "{what}: the round trip changes the scene\n{toml}");
    assert_eq!(again.to_toml(), toml, "{what}: writing is not idempotent");
}

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    match Scene::from_str(text, FILE.as_ref(), BASE.as_ref()) {
        Err(e) => {
            let message = e.to_string();
            assert!(!message.contains('\n'), "a multi-line error: {message:?}");
        }
        Ok(scene) => {
            round_trip(&scene, "as parsed");
            // the overrides the command line can give, drawn from the input
            let h = data
                .iter()
                .fold(0xcbf2_9ce4_8422_2325u64, |h, &b| (h ^ u64::from(b)).wrapping_mul(0x1000_0000_01b3));
            let overrides = Overrides {
                seed: Some(if h & 1 == 0 { h >> 1 } else { h }),
                plant: Some(if h & 2 == 0 { PlantPreset::Ideal } else { PlantPreset::Lab }),
                method: Some([Method::Astar, Method::RandomWalk, Method::Grid][(h >> 2) as usize % 3]),
            };
            match scene.with_overrides(&overrides) {
                Ok(s) => round_trip(&s, "with overrides"),
                Err(e) => assert!(!e.to_string().contains('\n')),
            }
        }
    }
});
