//! One root seed per run; every random stream derived from it by label.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// SplitMix64's finaliser (Steele et al. 2014): a bijective mix, so distinct
/// inputs give distinct, well-spread seeds.
fn mix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// The seed of the stream called `label` under `root`: FNV-1a of the label,
/// mixed with the root. Stable across platforms and releases (pinned below).
///
/// ```
/// use gait_env::derive_seed;
/// assert_eq!(derive_seed(42, "replay"), derive_seed(42, "replay"));
/// assert_ne!(derive_seed(42, "replay"), derive_seed(42, "explore"));
/// assert_ne!(derive_seed(42, "replay"), derive_seed(43, "replay"));
/// assert_eq!(derive_seed(0, ""), 0x21fa_69a5_8f3d_62f5);
/// ```
pub fn derive_seed(root: u64, label: &str) -> u64 {
    let mut hash: u64 = 0xcbf2_9ce4_8422_2325;
    for byte in label.bytes() {
        hash ^= u64::from(byte);
        hash = hash.wrapping_mul(0x0100_0000_01b3);
    }
    mix(root ^ mix(hash))
}

/// The `index`-th seed of the stream `label` (e.g. the reset seed of episode
/// `index`).
///
/// ```
/// use gait_env::derive_seed_indexed;
/// assert_ne!(derive_seed_indexed(1, "env", 0), derive_seed_indexed(1, "env", 1));
/// ```
pub fn derive_seed_indexed(root: u64, label: &str, index: u64) -> u64 {
    mix(derive_seed(root, label) ^ mix(index))
}

/// A ChaCha8 generator for the stream `label` under `root`.
pub fn derive_rng(root: u64, label: &str) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(derive_seed(root, label))
}
