//! Finds the replay viewer that `scripts/web.sh` bundles (three.js and
//! `web/src/viewer.js`) at set-up, for `replay.rs` to embed: a replay page then opens
//! with no network. `GAITLAB_VIEWER_JS` names another bundle.

use std::path::PathBuf;

fn main() {
    println!("cargo::rerun-if-env-changed=GAITLAB_VIEWER_JS");
    let path = match std::env::var_os("GAITLAB_VIEWER_JS") {
        Some(p) => PathBuf::from(p),
        None => {
            let manifest = PathBuf::from(std::env::var_os("CARGO_MANIFEST_DIR").unwrap());
            manifest.join("../../.deps/web/viewer.js")
        }
    };
    if !path.is_file() {
        panic!(
            "the replay viewer {} is missing: `make setup` (scripts/web.sh) bundles it \
             from web/ with npm",
            path.display()
        );
    }
    let path = path.canonicalize().expect("the viewer's path resolves");
    println!("cargo::rerun-if-changed={}", path.display());
    println!("cargo::rustc-env=GAITLAB_VIEWER_JS={}", path.display());
}
