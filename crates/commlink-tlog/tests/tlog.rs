//! A `.tlog` written by pymavlink (`tests/data/README.md`) read as a
//! measured link: the expected outages, frames and lost sequence numbers,
//! and what a cut, corrupt or foreign log gives.

use commlink::LinkError;
use commlink_tlog::{TlogSettings, read_tlog};

fn fixture() -> Vec<u8> {
    std::fs::read(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/c2-link.tlog"
    ))
    .unwrap()
}

fn expected() -> serde_json::Value {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/c2-link.expected.json"
    ))
    .unwrap();
    serde_json::from_str(&text).unwrap()
}

const FOLLOW_UAV: TlogSettings = TlogSettings {
    timeout_s: 0.5,
    system_id: Some(1),
    component_id: None,
};

#[test]
fn the_fixture_gives_the_outages_its_writer_expected() {
    let e = expected();
    let (link, summary) = read_tlog("c2-link.tlog", &fixture(), FOLLOW_UAV).unwrap();
    assert_eq!(summary.followed, (1, 1));
    assert_eq!(summary.frames, e["frames"].as_u64().unwrap());
    assert_eq!(
        summary.lost_sequence_numbers,
        e["lost_sequence_numbers"].as_u64().unwrap()
    );
    assert_eq!((summary.skipped, summary.truncated_tail), (0, false));
    assert!(summary.all_frames > summary.frames); // the ground station's frames
    let outages: Vec<(f64, f64)> = link
        .record()
        .intervals()
        .filter(|iv| !iv.2)
        .map(|(a, b, _)| (a, b))
        .collect();
    let want: Vec<(f64, f64)> = e["outages_s"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| (p[0].as_f64().unwrap(), p[1].as_f64().unwrap()))
        .collect();
    assert_eq!(outages.len(), want.len(), "{outages:?}");
    for ((a, b), (x, y)) in outages.iter().zip(&want) {
        assert!(
            (a - x).abs() < 1e-6 && (b - y).abs() < 1e-6,
            "{outages:?} vs {want:?}"
        );
    }
    // The ground station's own heartbeats (1 Hz) are never lost.
    let gcs = TlogSettings {
        timeout_s: 1.5,
        system_id: Some(255),
        component_id: Some(190),
    };
    let (link, summary) = read_tlog("c2-link.tlog", &fixture(), gcs).unwrap();
    assert_eq!(summary.lost_sequence_numbers, 0);
    assert!(link.outages_s().is_empty(), "{:?}", link.outages_s());
    // Without a system given, the first seen is followed: the aircraft.
    let first = TlogSettings {
        system_id: None,
        ..FOLLOW_UAV
    };
    assert_eq!(
        read_tlog("c2-link.tlog", &fixture(), first)
            .unwrap()
            .1
            .followed,
        (1, 1)
    );
}

#[test]
fn cut_corrupt_and_foreign_logs_are_skipped_or_refused_as_documented() {
    let bytes = fixture();
    // Cut in the middle of the last record: skipped, counted.
    let cut = &bytes[..bytes.len() - 5];
    let (_, s) = read_tlog("cut.tlog", cut, FOLLOW_UAV).unwrap();
    assert!(s.truncated_tail);
    // A failed checksum: that frame skipped and counted. The first record
    // is the aircraft's HEARTBEAT (v2: 12 + 9 bytes); flip its last CRC byte.
    let mut bad_crc = bytes.clone();
    bad_crc[8 + 12 + 9 - 1] ^= 0xFF;
    let (_, s) = read_tlog("crc.tlog", &bad_crc, FOLLOW_UAV).unwrap();
    assert_eq!(s.skipped, 1);
    // A broken magic byte: refused with its offset.
    let mut bad_magic = bytes.clone();
    bad_magic[8] = 0x00;
    let e = read_tlog("magic.tlog", &bad_magic, FOLLOW_UAV).unwrap_err();
    assert_eq!(
        e.to_string(),
        "magic.tlog, byte 8: `magic` must be a MAVLink frame's 0xFE or 0xFD after the timestamp, got 0x00"
    );
    // Empty, or nothing of the system followed.
    let e = read_tlog("empty.tlog", &[], FOLLOW_UAV).unwrap_err();
    assert!(e.to_string().contains("no valid frame"), "{e}");
    let other = TlogSettings {
        system_id: Some(42),
        component_id: None,
        ..FOLLOW_UAV
    };
    let e = read_tlog("c2-link.tlog", &bytes, other).unwrap_err();
    assert!(e.to_string().contains("no valid frame"), "{e}");
    assert!(matches!(
        read_tlog(
            "c2-link.tlog",
            &bytes,
            TlogSettings {
                timeout_s: -1.0,
                ..FOLLOW_UAV
            }
        ),
        Err(LinkError::OutOfRange {
            field: "timeout_s",
            ..
        })
    ));
}
