//! The embedded form round-trips and the page references nothing outside itself (REPLAY-1,
//! REPLAY-2).

use super::*;
use proptest::prelude::*;

proptest! {
    /// REPLAY-1: zigzag varints in base64 give back every value.
    #[test]
    fn replay1_varints_round_trip(v in proptest::collection::vec(any::<u64>(), 0..200)) {
        let bytes = encode_varints(&v);
        let text = to_base64(&bytes);
        prop_assert_eq!(from_base64(&text), Some(bytes.clone()));
        prop_assert_eq!(decode_varints(&bytes), Some(v));
    }

    #[test]
    fn replay1_zigzag_round_trips(v in any::<i64>()) {
        prop_assert_eq!(unzigzag(zigzag(v)), v);
    }

    /// REPLAY-1: quantized, delta-coded poses decode to the trace's poses to the millimetre
    /// and milliradian.
    #[test]
    fn replay1_poses_round_trip(
        poses in proptest::collection::vec(
            proptest::collection::vec((-50.0f64..50.0, -50.0f64..50.0, -4.0f64..4.0), 2),
            1..40,
        )
    ) {
        let mut t = String::from(HEADER2);
        for (i, f) in poses.iter().enumerate() {
            let ps: Vec<Json> = f.iter().map(|&(x, y, h)| json!([x, y, h])).collect();
            t.push_str(&json!({"t_ms": i * 100, "event": "Poses", "poses": ps}).to_string());
            t.push('\n');
        }
        let d = encode_trace(&t, ReplayOptions::default()).map_err(|e| TestCaseError::fail(e.to_string()))?;
        let got = decoded_poses(&d);
        prop_assert_eq!(got.len(), 2 * poses.len());
        for (r, frames) in got.chunks(poses.len()).enumerate() {
            for (f, p) in frames.iter().enumerate() {
                let (x, y, h) = poses[f][r];
                prop_assert_eq!(*p, [quantize(x), quantize(y), quantize(h)]);
            }
        }
    }
}

const HEADER2: &str = concat!(
    r#"{"record":"header","format":"mindartc-trace","version":1,"minor":1,"robots":2,"#,
    r#""dt_ms":100,"states":["S"],"behaviors":[["A","B"]],"program":{"name":"P"}}"#,
    "\n"
);

/// Absolute poses per robot, frame after frame, as the page decodes them.
fn decoded_poses(d: &Json) -> Vec<[i64; 3]> {
    let bytes = from_base64(d["poses"]["data"].as_str().unwrap_or("")).unwrap_or_default();
    let v = decode_varints(&bytes).unwrap_or_default();
    let frames = d["poses"]["frames"].as_u64().unwrap_or(0) as usize;
    let mut out = Vec::new();
    let mut last = [0i64; 3];
    for (i, c) in v.chunks(3).enumerate() {
        if i % frames.max(1) == 0 {
            last = [0; 3];
        }
        for j in 0..3 {
            last[j] += unzigzag(c[j]);
        }
        out.push(last);
    }
    out
}

/// REPLAY-1: a run with more poses than the budget keeps every k-th record and the last, and
/// says so.
#[test]
fn replay1_decimation_keeps_the_budget_and_states_the_rate() {
    assert_eq!(decimation(100, 10, 2_000), 1);
    let k = decimation(36_001, 100, 2_000_000);
    assert_eq!(k, 2);
    assert!(kept_records(36_001, k).len() * 100 <= 2_000_000);
    let k = decimation(36_001, 1000, 2_000_000);
    assert!(kept_records(36_001, k).len() * 1000 <= 2_000_000, "k = {k}");
    assert_eq!(kept_records(10, 4), vec![0, 4, 8, 9]);
    let mut t = String::from(HEADER2);
    for i in 0..50 {
        t.push_str(&format!(
            "{{\"t_ms\":{},\"event\":\"Poses\",\"poses\":[[{i},0,0],[0,{i},0]]}}\n",
            i * 100
        ));
    }
    let d = encode_trace(&t, ReplayOptions { max_poses: 20 }).unwrap_or_default();
    assert_eq!(d["poses"]["decimation"], 6);
    assert_eq!(d["poses"]["frames"], 10);
    assert_eq!(d["poses"]["pose_records"], 50);
}

/// REPLAY-2: the page loads nothing: no http(s) or protocol-relative address anywhere in
/// its markup, styles or scripts, whatever the program's source says.
#[test]
fn replay2_the_page_references_nothing_outside_itself() {
    let mut t = String::from(HEADER2);
    t.push_str(r#"{"t_ms":0,"robot":0,"event":"Start","b":[0,1]}"#);
    t.push('\n');
    let html = html_from_trace(&t, ReplayOptions::default()).unwrap_or_default();
    assert!(html.starts_with("<!DOCTYPE html>"));
    let lower = html.to_lowercase();
    for bad in [
        "http://",
        "https://",
        "src=\"//",
        "href=\"//",
        "@import",
        "url(",
    ] {
        assert!(!lower.contains(bad), "{bad}");
    }
    for asset in JS.iter().chain([&CSS, &PAGE]) {
        assert!(
            !asset.to_lowercase().contains("http"),
            "an asset names a network address"
        );
    }
    // A `</script>` in the data (here: a program's name) cannot end the data element.
    let t2 = HEADER2.replace("\"P\"", "\"</script><b>\"");
    let html = html_from_trace(&t2, ReplayOptions::default()).unwrap_or_default();
    assert_eq!(html.matches("</script>").count(), 2);
}

/// REPLAY-1: bad input is refused with its line and a hint, never a panic.
#[test]
fn replay1_bad_traces_are_located_errors() {
    let e = encode_trace("", ReplayOptions::default()).err();
    assert_eq!(e.map(|e| e.line), Some(0));
    let e = encode_trace("{\"record\":\"x\"}\n", ReplayOptions::default()).err();
    assert_eq!(e.as_ref().map(|e| e.line), Some(1));
    let v2 = HEADER2.replace("\"version\":1", "\"version\":2");
    let e = encode_trace(&v2, ReplayOptions::default()).err();
    assert!(e.is_some_and(|e| e.message.contains("version 2")));
    let t =
        format!("{HEADER2}{{\"t_ms\":0,\"robot\":7,\"event\":\"Start\",\"b\":[0,0]}}\nnot json\n");
    let e = encode_trace(&t, ReplayOptions::default()).err();
    assert_eq!(e.as_ref().map(|e| e.line), Some(2));
    let t = format!("{HEADER2}not json\n");
    let e = encode_trace(&t, ReplayOptions::default()).err();
    assert!(e.is_some_and(|e| e.line == 2 && !e.hint.is_empty()));
}

/// REPLAY-1: a collision is in both robots' event lists and once in the team's marks.
#[test]
fn replay1_a_collision_is_marked_once_and_listed_for_both_robots() {
    let mut t = String::from(HEADER2);
    t.push_str("{\"t_ms\":300,\"robot\":0,\"event\":\"Collision\",\"with\":1}\n");
    let d = encode_trace(&t, ReplayOptions::default()).unwrap_or_default();
    let stream = |v: &Json| {
        decode_varints(&from_base64(v.as_str().unwrap_or("")).unwrap_or_default())
            .unwrap_or_default()
    };
    let kind = EVENT_KINDS
        .iter()
        .position(|k| *k == "Collision")
        .unwrap_or(0) as u64;
    // (dt, robot, kind, 1 arg, with)
    assert_eq!(stream(&d["marks"]), vec![300, 0, kind, 1, 1]);
    assert_eq!(d["collision_marks"], true);
    // (dt, kind, 1 arg, the other robot)
    assert_eq!(stream(&d["events"][0]), vec![300, kind, 1, 1]);
    assert_eq!(stream(&d["events"][1]), vec![300, kind, 1, 0]);
}

/// REPLAY-1: the turret angle (the fourth pose entry, trace minor 2) is embedded as its
/// changes and decodes, frame by frame, to the trace's; a pose without it (minor 1) is 0.
#[test]
fn replay1_turret_changes_round_trip() {
    let turrets = [0.0, 0.0, 0.5, 0.5, -1.25, -1.25, -1.25, 0.0];
    let mut t = String::from(HEADER2);
    for (i, a) in turrets.iter().enumerate() {
        let ps = json!([[1.0, 2.0, 0.1, a], [3.0, 4.0, 0.2]]);
        t.push_str(&json!({"t_ms": i * 100, "event": "Poses", "poses": ps}).to_string());
        t.push('\n');
    }
    let d = match encode_trace(&t, ReplayOptions::default()) {
        Ok(d) => d,
        Err(e) => panic!("{e}"),
    };
    let per_frame = |r: usize| {
        let s = d["poses"]["turret"][r].as_str().unwrap_or("");
        let v = decode_varints(&from_base64(s).unwrap_or_default()).unwrap_or_default();
        let (mut out, mut f, mut a) = (vec![0i64; turrets.len()], 0usize, 0i64);
        for pair in v.chunks(2) {
            let f2 = f + pair[0] as usize;
            out[f..f2].fill(a);
            (f, a) = (f2, a + unzigzag(pair[1]));
        }
        out[f..].fill(a);
        out
    };
    let want: Vec<i64> = turrets.iter().map(|&a| quantize(a)).collect();
    assert_eq!(per_frame(0), want);
    assert_eq!(per_frame(1), vec![0; turrets.len()]);
}
