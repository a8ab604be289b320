//! Writes the Husky variants `compare` scores its "unseen-variant AE" on (the
//! [`UNSEEN_VARIANTS`] operating conditions drawn from seed [`UNSEEN_VARIANT_SEED`]) as
//! `--plant-config` files, so each can be tuned and scored on its own:
//!
//! ```sh
//! cargo run --release -p tuner-host --example unseen_variants -- runs/variants
//! ```
//!
//! writes `runs/variants/variant-00.toml` … `variant-15.toml`. `scripts/robust-bound.sh`
//! tunes ep-plus on each variant alone and scores it on that variant's test route: the
//! AE one set of gains per variant reaches, against which a single robust set of gains
//! (`compare --robust`) and SIMC are measured.

use plant_model::{AnyPlant, Husky, HuskyParams};
use std::path::PathBuf;
use tuner_host::commands::compare::UNSEEN_VARIANTS;
use tuner_host::evaluation::objective::{variant, UNSEEN_VARIANT_SEED};

fn main() -> Result<(), String> {
    let dir = PathBuf::from(
        std::env::args()
            .nth(1)
            .unwrap_or_else(|| "runs/variants".into()),
    );
    std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let nominal = AnyPlant::Husky(Husky::new(HuskyParams::default()).map_err(|e| e.to_string())?);
    for i in 0..UNSEEN_VARIANTS as u64 {
        let Some(AnyPlant::Husky(husky)) = variant(&nominal, UNSEEN_VARIANT_SEED + i) else {
            return Err(format!("variant {i} is not a Husky"));
        };
        let text = toml::to_string(husky.params()).map_err(|e| e.to_string())?;
        let path = dir.join(format!("variant-{i:02}.toml"));
        std::fs::write(&path, text).map_err(|e| format!("{}: {e}", path.display()))?;
        println!("{}", path.display());
    }
    Ok(())
}
