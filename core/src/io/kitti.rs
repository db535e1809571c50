//! SemanticKITTI scans: `velodyne/NNNNNN.bin` (f32 x, y, z, remission per
//! point) and `labels/NNNNNN.label` (u32 per point, lower 16 bits the
//! semantic class id, upper 16 the instance id).

use std::io::Write;
use std::path::{Path, PathBuf};

use super::FormatError;
use super::ply::MAX_POINTS;
use crate::classmap::semantic_kitti_name;
use crate::scene::Scene;

const POINT_BYTES: usize = 16;

/// Reads a `.bin` scan: positions and remission (as intensity).
pub fn read_scan(bytes: &[u8]) -> Result<Scene, FormatError> {
    if bytes.is_empty() {
        return Err(FormatError::new("empty scene: the scan has no points"));
    }
    if !bytes.len().is_multiple_of(POINT_BYTES) {
        return Err(FormatError::new(format!(
            "truncated: {} bytes is not a whole number of 16-byte points (x, y, z, remission as f32)",
            bytes.len()
        )));
    }
    let n = bytes.len() / POINT_BYTES;
    if n > MAX_POINTS {
        return Err(FormatError::new(format!(
            "{n} points is more than a scene may hold"
        )));
    }
    let mut positions = Vec::with_capacity(n);
    let mut intensity = Vec::with_capacity(n);
    for (i, p) in bytes.chunks_exact(POINT_BYTES).enumerate() {
        let f = |k: usize| f32::from_le_bytes(p[4 * k..4 * k + 4].try_into().expect("4 bytes"));
        let (x, y, z, r) = (f(0), f(1), f(2), f(3));
        if !(x.is_finite() && y.is_finite() && z.is_finite()) {
            return Err(FormatError::new(format!(
                "point {i}: coordinates ({x}, {y}, {z}) are not finite"
            )));
        }
        if !r.is_finite() {
            return Err(FormatError::new(format!("point {i}: remission is {r}")));
        }
        positions.push([x, y, z]);
        intensity.push(r);
    }
    let mut scene = Scene::from_positions(positions);
    scene.intensity = Some(intensity);
    Ok(scene)
}

/// Reads a `.label` file for a scan of `points` points: the semantic class
/// id of each point, each checked against SemanticKITTI's classes.
pub fn read_labels(bytes: &[u8], points: usize) -> Result<Vec<u16>, FormatError> {
    let ids = read_label_ids(bytes, points)?;
    check_semantic_kitti(&ids)?;
    Ok(ids)
}

/// Whether every id is one of SemanticKITTI's classes (a scan read without
/// a class map of its own is labelled by SemanticKITTI's).
pub fn check_semantic_kitti(ids: &[u16]) -> Result<(), FormatError> {
    let mut known = [false; 1 << 16];
    for (i, &id) in ids.iter().enumerate() {
        if !known[id as usize] {
            if semantic_kitti_name(id).is_none() {
                return Err(FormatError::new(format!(
                    "point {i}: unknown SemanticKITTI class id {id}"
                )));
            }
            known[id as usize] = true;
        }
    }
    Ok(())
}

/// Reads a `.label` file in SemanticKITTI's layout whatever the dataset's
/// ids (RELLIS-3D keeps its own there): the lower 16 bits of each u32.
pub fn read_label_ids(bytes: &[u8], points: usize) -> Result<Vec<u16>, FormatError> {
    if !bytes.len().is_multiple_of(4) {
        return Err(FormatError::new(format!(
            "truncated: {} bytes is not a whole number of u32 labels",
            bytes.len()
        )));
    }
    let n = bytes.len() / 4;
    if n != points {
        return Err(FormatError::new(format!(
            "label length mismatch: {n} labels for a scan of {points} points"
        )));
    }
    Ok(bytes
        .chunks_exact(4)
        .map(|b| (u32::from_le_bytes(b.try_into().expect("4 bytes")) & 0xffff) as u16)
        .collect())
}

/// The `.label` file of a scan: `../labels/NNNNNN.label` in the dataset's
/// layout, else `NNNNNN.label` beside the scan; `None` when neither exists.
pub fn label_path_for(scan: &Path) -> Option<PathBuf> {
    label_paths_for(scan).into_iter().find(|p| p.is_file())
}

/// Where a scan's `.label` file may be, first choice first (for a folder
/// known by its listing, as a browser's is).
pub fn label_paths_for(scan: &Path) -> Vec<PathBuf> {
    let Some(stem) = scan.file_stem() else {
        return Vec::new();
    };
    let file = format!("{}.label", stem.to_string_lossy());
    let dir = scan.parent().unwrap_or(Path::new(""));
    let mut candidates = Vec::new();
    if dir.file_name().is_some_and(|d| d == "velodyne") {
        candidates.push(
            dir.parent()
                .unwrap_or(Path::new(""))
                .join("labels")
                .join(&file),
        );
    }
    candidates.push(dir.join(&file));
    candidates
}

/// Where to write the `.label` file of an output scan: the dataset layout
/// when the scan goes into a `velodyne/` folder, else beside it.
pub fn label_path_for_output(scan: &Path) -> PathBuf {
    let stem = scan.file_stem().unwrap_or_default().to_string_lossy();
    let file = format!("{stem}.label");
    let dir = scan.parent().unwrap_or(Path::new(""));
    if dir.file_name().is_some_and(|d| d == "velodyne") {
        dir.parent()
            .unwrap_or(Path::new(""))
            .join("labels")
            .join(file)
    } else {
        dir.join(file)
    }
}

/// Writes a `.bin` scan: world coordinates as f32, intensity (or 0) as remission.
pub fn write_scan(scene: &Scene, out: &mut dyn Write) -> Result<(), FormatError> {
    scene.check_lengths()?;
    let mut buf = Vec::with_capacity(scene.len() * POINT_BYTES);
    let o = scene.origin_m;
    for (i, p) in scene.positions_m.iter().enumerate() {
        for a in 0..3 {
            buf.extend_from_slice(&((o[a] + p[a] as f64) as f32).to_le_bytes());
        }
        let r = scene.intensity.as_ref().map_or(0.0, |v| v[i]);
        buf.extend_from_slice(&r.to_le_bytes());
    }
    out.write_all(&buf).map_err(FormatError::io)
}

/// Writes a `.label` file of semantic ids (instance ids 0).
pub fn write_labels(ids: &[u16], out: &mut dyn Write) -> Result<(), FormatError> {
    let buf: Vec<u8> = ids
        .iter()
        .flat_map(|&id| (id as u32).to_le_bytes())
        .collect();
    out.write_all(&buf).map_err(FormatError::io)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scan_bytes(points: &[[f32; 4]]) -> Vec<u8> {
        points
            .iter()
            .flatten()
            .flat_map(|v| v.to_le_bytes())
            .collect()
    }

    #[test]
    fn reads_points_and_labels() {
        let bytes = scan_bytes(&[[1.0, 2.0, 3.0, 0.5], [4.0, 5.0, 6.0, 0.25]]);
        let scene = read_scan(&bytes).unwrap();
        assert_eq!(scene.positions_m, vec![[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]]);
        assert_eq!(scene.intensity, Some(vec![0.5, 0.25]));
        // Instance id in the upper 16 bits is dropped.
        let labels: Vec<u8> = [40u32 | (7 << 16), 50]
            .iter()
            .flat_map(|v| v.to_le_bytes())
            .collect();
        assert_eq!(read_labels(&labels, 2).unwrap(), vec![40, 50]);
    }

    #[test]
    fn refuses_bad_scans() {
        assert!(read_scan(&[]).unwrap_err().0.contains("empty"));
        assert!(read_scan(&[0; 17]).unwrap_err().0.contains("truncated"));
        let nan = scan_bytes(&[[f32::NAN, 0.0, 0.0, 0.0]]);
        assert!(read_scan(&nan).unwrap_err().0.contains("not finite"));
        let labels: Vec<u8> = [40u32].iter().flat_map(|v| v.to_le_bytes()).collect();
        assert!(read_labels(&labels, 2).unwrap_err().0.contains("mismatch"));
        let unknown: Vec<u8> = [2u32].iter().flat_map(|v| v.to_le_bytes()).collect();
        assert!(
            read_labels(&unknown, 1)
                .unwrap_err()
                .0
                .contains("unknown SemanticKITTI class id 2")
        );
    }

    #[test]
    fn output_label_path_follows_the_layout() {
        assert_eq!(
            label_path_for_output(Path::new("seq/velodyne/000001.bin")),
            PathBuf::from("seq/labels/000001.label")
        );
        assert_eq!(
            label_path_for_output(Path::new("out/a.bin")),
            PathBuf::from("out/a.label")
        );
    }
}
