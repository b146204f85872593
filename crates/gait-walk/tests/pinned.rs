//! The `normal` and `fast` presets are the paper's comparison (Table 4) and the joint
//! walk's teacher: their joint targets are pinned to the bit, so that new modes and
//! feedback leave them as they were.

use gait_robot::RobotModel;
use gait_walk::{Phase, WalkCommand, WalkEngine, WalkSettings};

fn robot() -> RobotModel {
    RobotModel::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../robots/nao/nao.toml"
    ))
    .expect("robot loads")
}

/// FNV-1a over the bits of every joint target and planned CoM of a whole walk (and
/// half a second standing after it), with the tick count.
fn digest(settings: WalkSettings, cmd: WalkCommand) -> (u64, usize) {
    let mut e = WalkEngine::new(settings, &robot()).unwrap();
    e.command(cmd).unwrap();
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut eat = |v: f64| {
        for b in v.to_bits().to_le_bytes() {
            h = (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3);
        }
    };
    let mut ticks = 0;
    let mut after = 0;
    while after < 50 {
        let t = e.tick(None);
        for j in t.joints.ids() {
            eat(t.joints[j]);
        }
        t.com.into_iter().for_each(&mut eat);
        ticks += 1;
        if t.phase == Phase::Stopped {
            after += 1;
        }
        assert!(ticks < 100_000, "never stops");
    }
    (h, ticks)
}

#[test]
fn normal_and_fast_targets_are_pinned_to_the_bit() {
    let got = [
        digest(WalkSettings::normal(), WalkCommand::Distance(2.0)),
        digest(WalkSettings::fast(), WalkCommand::Distance(2.0)),
        digest(WalkSettings::normal(), WalkCommand::Duration(5.0)),
        digest(WalkSettings::fast(), WalkCommand::Duration(5.0)),
    ];
    // Recorded before the omnidirectional plan and the feedback were added.
    let want: [(u64, usize); 4] = [
        (0x0671_cf15_aacc_5bc1, 2172),
        (0x0d09_d6de_b091_167d, 1531),
        (0x92dc_5595_cda8_d5fc, 531),
        (0x3afe_4f91_daa8_5d03, 531),
    ];
    assert_eq!(got, want);
}
