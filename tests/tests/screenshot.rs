//! The app in a real window: tests/screenshot.sh starts `travlab SCENE`
//! under Xvfb (installing it when missing) and screenshots it; the picture
//! must show the labelled scene in the viewport, not a blank window.

use std::path::Path;
use std::process::Command;

use travlab_tests::{repo_root, travlab_bin};

/// The screenshot as raw RGB bytes, through ImageMagick.
fn rgb(png: &Path) -> (usize, usize, Vec<u8>) {
    let out = Command::new("convert")
        .arg(png)
        .args(["-depth", "8", "-format", "%w %h", "info:"])
        .output()
        .expect("ImageMagick's convert");
    let dims = String::from_utf8_lossy(&out.stdout).to_string();
    let mut it = dims.split_whitespace().map(|v| v.parse::<usize>().unwrap());
    let (w, h) = (it.next().unwrap(), it.next().unwrap());
    let raw = Command::new("convert")
        .arg(png)
        .args(["-depth", "8", "rgb:-"])
        .output()
        .unwrap()
        .stdout;
    assert_eq!(raw.len(), w * h * 3);
    (w, h, raw)
}

#[test]
fn the_app_draws_a_labelled_scene_under_xvfb() {
    let dir = tempfile::tempdir().unwrap();
    let png = dir.path().join("shot.png");
    let scene = repo_root().join("sample_scenes/support/support_000.ply");
    let status = Command::new("bash")
        .arg(repo_root().join("tests/screenshot.sh"))
        .arg(travlab_bin())
        .arg(&png)
        .arg(&scene)
        .status()
        .expect("bash runs");
    assert!(status.success(), "tests/screenshot.sh failed");
    let (w, h, raw) = rgb(&png);
    assert_eq!((w, h), (1280, 800));
    let mut colors = std::collections::HashSet::new();
    let (mut positive, mut negative, mut viewport) = (0, 0, 0);
    for y in 0..h {
        for x in 0..w {
            let p = &raw[(y * w + x) * 3..][..3];
            colors.insert([p[0], p[1], p[2]]);
            // The viewport lies between the side panels.
            if (300..980).contains(&x) && (60..740).contains(&y) {
                viewport += 1;
                match p {
                    [40, 200, 90] => positive += 1,
                    [230, 60, 50] => negative += 1,
                    _ => {}
                }
            }
        }
    }
    assert!(
        colors.len() > 50,
        "a blank screen: {} colours",
        colors.len()
    );
    // support_000 has about 20k positive and 9k negative points of 80k.
    assert!(
        positive * 1000 > viewport && negative * 1000 > viewport,
        "labelled points not drawn: {positive} positive, {negative} negative pixels of {viewport}"
    );
}
