//! LAS and LAZ, the ASPRS formats of survey and aerial LiDAR, through the
//! `las` crate (LAZ by its `laz` feature).
//!
//! Coordinates come at the file's scale and offset and are kept relative
//! to the first point's whole metres, as PLY's doubles are. Intensity is
//! read as a fraction of its 16-bit range (`value / 65535`, the range of
//! SemanticKITTI's remission). The classification field is read as class
//! ids, so a class map labels it ([`asprs_class_map`] unless the scene set
//! names one). Labels are written back as classification: a point read
//! from LAS keeps its code where the code means its label; otherwise
//! positive is ground (2), negative a code of the caller's
//! ([`NEGATIVE_CLASS`] by default) and unlabelled unclassified (1).
//!
//! ```
//! use travlab_core::io::las::{read_las, write_las, LasOptions};
//! use travlab_core::scene::{Label, Scene};
//! let mut scene = Scene::from_positions(vec![[1.0, 2.0, 3.0], [4.0, 5.0, 6.5]]);
//! scene.labels[0] = Label::Positive;
//! let bytes = write_las(&scene, &LasOptions::default()).unwrap();
//! let (back, info) = read_las(bytes).unwrap();
//! // Kept relative to the first point's whole metres.
//! assert_eq!(back.origin_m, [1.0, 2.0, 3.0]);
//! assert_eq!(back.positions_m, vec![[0.0, 0.0, 0.0], [3.0, 3.0, 3.5]]);
//! assert_eq!(back.class_ids, Some(vec![2, 1]));
//! assert!(!info.compressed);
//! ```

use std::io::Cursor;

use las::point::Classification;
use las::{Builder, Point, Reader, Transform, Vector, Writer};

use super::decode_guard::guarded;
use super::ply::MAX_POINTS;
use super::{FormatError, one_line};
use crate::classmap::ClassMap;
use crate::scene::{Label, Role, Scene};

/// The code negative points are written with unless told otherwise: the
/// first of LAS 1.4's user-definable classes.
pub const NEGATIVE_CLASS: u8 = 64;

/// Points decoded at a time: a file whose header claims more points than
/// it holds fails at its end, not by allocating for the claim.
const BATCH: u64 = 1 << 20;

/// The most bytes of point records decoded at a time.
const BATCH_BYTES: u64 = 32 << 20;

/// Millimetres, the resolution every travlab scene keeps.
const SCALE: f64 = 0.001;

/// The ASPRS classes as travlab labels: ground and road surface are
/// traversable; never classified, unclassified and the two noise classes
/// are ignored; every other class is negative.
pub fn asprs_class_map() -> ClassMap {
    ClassMap {
        positive: vec![2, 11],
        ignore: vec![0, 1, 7, 18],
        query_positive: None,
    }
}

/// The ASPRS name of a classification code (LAS 1.4, table 17).
pub fn asprs_class_name(id: u16) -> Option<&'static str> {
    const NAMES: [&str; 19] = [
        "never classified",
        "unclassified",
        "ground",
        "low vegetation",
        "medium vegetation",
        "high vegetation",
        "building",
        "low point (noise)",
        "model key point",
        "water",
        "rail",
        "road surface",
        "overlap",
        "wire guard",
        "wire conductor",
        "transmission tower",
        "wire connector",
        "bridge deck",
        "high noise",
    ];
    match id {
        0..=18 => Some(NAMES[id as usize]),
        64..=255 => Some("user definable"),
        _ => None,
    }
}

/// What a LAS or LAZ file held.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct LasInfo {
    pub compressed: bool,
    /// `major.minor`.
    pub version: String,
    pub point_format: u8,
}

/// How labels are written.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LasOptions {
    /// The classification of negative points (not 2, not 12: LAS keeps
    /// 12, overlap, as a flag).
    pub negative_class: u8,
    /// LAZ rather than LAS.
    pub compressed: bool,
    /// Whether the scene's class ids are ASPRS codes (it was read from LAS
    /// or LAZ): a point whose code means its label keeps it.
    pub asprs_class_ids: bool,
}

impl Default for LasOptions {
    fn default() -> LasOptions {
        LasOptions {
            negative_class: NEGATIVE_CLASS,
            compressed: false,
            asprs_class_ids: false,
        }
    }
}

fn las_error(e: las::Error) -> FormatError {
    FormatError::new(one_line(&e.to_string()))
}

/// The point count a LAS header declares (the legacy field, else LAS 1.4's
/// 64-bit one), read before the las crate sees the header: it multiplies
/// the count by the record length unchecked (found by fuzzing).
fn declared_points(bytes: &[u8]) -> Option<u64> {
    let legacy = u64::from(u32::from_le_bytes(at(bytes, 107)?));
    if legacy > 0 || bytes.get(25).is_none_or(|&minor| minor < 4) {
        return Some(legacy);
    }
    Some(u64::from_le_bytes(at(bytes, 247)?))
}

/// The `N` bytes of the file at `offset`, if it has them (the header
/// fields read before the las crate reads them).
fn at<const N: usize>(bytes: &[u8], offset: usize) -> Option<[u8; N]> {
    bytes.get(offset..offset.checked_add(N)?)?.try_into().ok()
}

/// Checks a LAZ 1.4 file's layered chunks against the file before laz-rs
/// decodes them: each chunk holds a raw first point, its count, then the
/// byte size of every layer, and laz-rs sizes a buffer by each before it
/// reads it (found by fuzzing: 4 GiB for a file of 600 bytes), and panics
/// on a laszip record without items.
fn check_laz_layers(bytes: &[u8], header: &las::Header) -> Result<(), FormatError> {
    use laz::LazItemType;
    let vlr = header.laz_vlr().map_err(las_error)?;
    // laz-rs panics on a laszip record that lists nothing (found by fuzzing).
    if vlr.items().is_empty() {
        return Err(FormatError::new(
            "LAZ: the laszip record lists no point items",
        ));
    }
    // laz-rs splits each point into its items by their declared sizes and
    // decodes each by its type's (found by fuzzing: a panic where the two
    // differ).
    for item in vlr.items() {
        let expected = match item.item_type() {
            LazItemType::Byte(n) | LazItemType::Byte14(n) => n,
            LazItemType::Point10 => 20,
            LazItemType::GpsTime => 8,
            LazItemType::RGB12 | LazItemType::RGB14 => 6,
            LazItemType::RGBNIR14 => 8,
            LazItemType::WavePacket13 | LazItemType::WavePacket14 => 29,
            LazItemType::Point14 => 30,
        };
        if item.size() != expected {
            return Err(FormatError::new(format!(
                "LAZ: a {:?} item of {} bytes, not {expected}",
                item.item_type(),
                item.size()
            )));
        }
    }
    // Summed here: laz-rs sums the sizes in 16 bits.
    let items: u64 = vlr.items().iter().map(|i| u64::from(i.size())).sum();
    let record = header.point_format().len();
    if items != u64::from(record) {
        return Err(FormatError::new(format!(
            "LAZ: the laszip items make {items}-byte points, the header {record}"
        )));
    }
    // The chunk table: laz-rs reserves its declared number of entries
    // before reading them (found by fuzzing: 52 GiB). Every chunk takes at
    // least its raw first point in the file.
    let first_point = (items as usize).max(1);
    // The header's own field: the las crate's raw header may not rebuild
    // from a header it read (found by fuzzing).
    let Some(start) = at(bytes, 96).map(|b| u32::from_le_bytes(b) as usize) else {
        return Ok(());
    };
    let table = chunk_table_offset(bytes, start);
    if let Some(offset) = table
        && let Some(declared) = offset
            .checked_add(4)
            .and_then(|o| at(bytes, o))
            .map(u32::from_le_bytes)
        && declared as usize > bytes.len() / first_point
    {
        return Err(FormatError::new(format!(
            "LAZ: the chunk table declares {declared} chunks, more than the file's {} bytes hold",
            bytes.len()
        )));
    }
    // Variable-size chunks: laz-rs indexes the table by chunk for as many
    // points as the header declares (found by fuzzing: a panic past the end
    // of a table holding fewer).
    if vlr.uses_variable_size_chunks() {
        let mut source = Cursor::new(bytes);
        source.set_position(start as u64);
        if let Ok(table) = laz::laszip::ChunkTable::read_from(&mut source, &vlr) {
            let held = table
                .as_ref()
                .iter()
                .fold(0u64, |n, e| n.saturating_add(e.point_count));
            let declared = header.number_of_points();
            if held < declared {
                return Err(FormatError::new(format!(
                    "LAZ: the chunk table holds {held} points, fewer than the {declared} the header declares"
                )));
            }
        }
    }
    let layers: usize = vlr
        .items()
        .iter()
        .map(|item| match item.item_type() {
            LazItemType::Point14 => 9,
            LazItemType::RGBNIR14 => 2,
            LazItemType::RGB14 | LazItemType::WavePacket14 => 1,
            LazItemType::Byte14(n) => usize::from(n),
            _ => 0,
        })
        .sum();
    if layers == 0 {
        return Ok(()); // LAS 1.0 to 1.3 point compression streams, no layer buffers.
    }
    // The chunks run up to the chunk table.
    let end = table
        .filter(|&t| t > start && t <= bytes.len())
        .unwrap_or(bytes.len());
    // laz-rs reads one chunk per `chunk_size` points, whatever the file
    // holds; variable-size chunks run up to the chunk table.
    let chunks = if vlr.uses_variable_size_chunks() {
        u64::MAX
    } else {
        header
            .number_of_points()
            .div_ceil(u64::from(vlr.chunk_size().max(1)))
    };
    let mut pos = start + 8;
    let mut chunk = 0;
    while chunk < chunks && (pos < end || chunks != u64::MAX) {
        let sizes = pos + first_point + 4;
        let data = sizes + 4 * layers;
        if data > bytes.len() {
            break; // laz-rs runs out of file reading the sizes, before any buffer.
        }
        let mut total = 0usize;
        for l in 0..layers {
            let size = at(bytes, sizes + 4 * l).map_or(0, u32::from_le_bytes) as usize;
            total = total.saturating_add(size);
            if total > bytes.len() - data {
                return Err(FormatError::new(format!(
                    "LAZ chunk {chunk} declares {total} bytes of layers, more than the {} left in the file",
                    bytes.len() - data
                )));
            }
        }
        pos = data + total;
        chunk += 1;
    }
    Ok(())
}

/// Where laz-rs looks for the chunk table: at the offset written before
/// the chunks, or, where that offset does not lie past them (a writer that
/// could not seek back writes -1), at the one in the file's last 8 bytes.
fn chunk_table_offset(bytes: &[u8], start: usize) -> Option<usize> {
    let past_start = |t: i64| usize::try_from(t).ok().filter(|&t| t > start);
    let first = at(bytes, start).map(i64::from_le_bytes)?;
    past_start(first).or_else(|| {
        let last = at(bytes, bytes.len().checked_sub(8)?).map(i64::from_le_bytes)?;
        past_start(last)
    })
}

/// Checks LAS 1.4's extended VLRs against the file: the las crate sizes a
/// buffer by each one's 64-bit length before reading it (found by fuzzing:
/// a length of 3.6e18 bytes aborted the process).
fn check_evlrs(bytes: &[u8]) -> Result<(), FormatError> {
    let u64_at = |offset: usize| at(bytes, offset).map(u64::from_le_bytes);
    if bytes.get(25).is_none_or(|&minor| minor < 4) {
        return Ok(());
    }
    let (Some(first), Some(count)) = (u64_at(235), at(bytes, 243).map(u32::from_le_bytes)) else {
        return Ok(()); // too short for a 1.4 header: the las crate says so
    };
    let mut pos = first;
    for k in 0..count {
        // 60 bytes of header, the record's length at its 20th.
        let length = usize::try_from(pos)
            .ok()
            .and_then(|a| u64_at(a.checked_add(20)?));
        let end = length.and_then(|l| pos.checked_add(60)?.checked_add(l));
        match end {
            Some(end) if end <= bytes.len() as u64 => pos = end,
            _ => {
                return Err(FormatError::new(format!(
                    "extended VLR {k} of {count} runs past the end of the file"
                )));
            }
        }
    }
    Ok(())
}

/// Reads a LAS or LAZ file's bytes.
pub fn read_las(bytes: Vec<u8>) -> Result<(Scene, LasInfo), FormatError> {
    guarded("corrupt point data: the LAZ decoder failed", || {
        read_las_unguarded(bytes)
    })
}

fn read_las_unguarded(bytes: Vec<u8>) -> Result<(Scene, LasInfo), FormatError> {
    let len = bytes.len() as u64;
    if let Some(n) = declared_points(&bytes).filter(|&n| n > MAX_POINTS as u64) {
        return Err(FormatError::new(format!(
            "header declares {n} points, more than the {MAX_POINTS} a scene may hold"
        )));
    }
    check_evlrs(&bytes)?;
    let header = las::Header::new(Cursor::new(&bytes)).map_err(las_error)?;
    if header.point_format().is_compressed {
        check_laz_layers(&bytes, &header)?;
    }
    let stored = at(&bytes, 105).map_or(0, u16::from_le_bytes);
    let mut reader = Reader::new(Cursor::new(bytes)).map_err(las_error)?;
    let header = reader.header();
    let format = *header.point_format();
    let n = header.number_of_points();
    if n > MAX_POINTS as u64 {
        return Err(FormatError::new(format!(
            "header declares {n} points, more than the {MAX_POINTS} a scene may hold"
        )));
    }
    // The header's record length, where it is longer than the format's
    // fields (extra bytes), is what the reader sizes batches by (fuzzing
    // found 68 GiB asked for by a batch counted in the format's length).
    let record = u64::from(format.len().max(stored));
    if !format.is_compressed && n.saturating_mul(record) > len {
        return Err(FormatError::new(format!(
            "truncated: {n} points of {record} bytes need more than the file's {len} bytes"
        )));
    }
    let info = LasInfo {
        compressed: format.is_compressed,
        version: format!("{}.{}", header.version().major, header.version().minor),
        point_format: format.to_u8().unwrap_or(0),
    };
    let mut positions = Vec::new();
    let mut intensity = Vec::new();
    let mut class_ids = Vec::new();
    let mut origin = None;
    // Batches by bytes: the reader's record length, extra bytes included,
    // may be up to 64 KiB (fuzzing: 68 GiB asked for by a batch of 2^20
    // points).
    let batch = (BATCH_BYTES / u64::from(format.len()).max(1)).clamp(1, BATCH);
    let mut read = 0u64;
    while read < n {
        let data = reader
            .read_points(batch.min(n - read))
            .map_err(|e| FormatError::new(format!("point {read}: {}", one_line(&e.to_string()))))?;
        if data.is_empty() {
            return Err(FormatError::new(format!(
                "truncated: {n} points declared, {read} read"
            )));
        }
        for (i, ((x, y), z)) in data.x().zip(data.y()).zip(data.z()).enumerate() {
            let xyz = [x, y, z];
            let o = *origin.get_or_insert_with(|| xyz.map(f64::round));
            let local = [0, 1, 2].map(|a| (xyz[a] - o[a]) as f32);
            if local.iter().any(|v| !v.is_finite()) {
                return Err(FormatError::new(format!(
                    "point {}: coordinate ({x}, {y}, {z}) is not finite or lies too far from the first point",
                    read + i as u64
                )));
            }
            positions.push(local);
        }
        intensity.extend(data.intensity().map(|v| f32::from(v) / 65535.0));
        class_ids.extend(data.classification().map(u16::from));
        read += data.len() as u64;
    }
    let n = positions.len();
    let scene = Scene {
        origin_m: origin.unwrap_or_default(),
        positions_m: positions,
        intensity: Some(intensity),
        labels: vec![Label::Unlabeled; n],
        traversability: None,
        class_ids: Some(class_ids),
    };
    Ok((scene, info))
}

/// The classification each point is written with: its own ASPRS code
/// where that code means its label, else the label's code.
fn classification(scene: &Scene, i: usize, options: &LasOptions, map: &ClassMap) -> u8 {
    let label = scene.labels[i];
    let own = scene
        .class_ids
        .as_ref()
        .filter(|_| options.asprs_class_ids)
        .and_then(|ids| u8::try_from(ids[i]).ok())
        .filter(|&c| c != 12 && map.label(u16::from(c), Role::Eval) == label);
    own.unwrap_or(match label {
        Label::Positive => 2,
        Label::Negative => options.negative_class,
        Label::Unlabeled => 1,
    })
}

/// Writes `scene` as LAS 1.4 (point format 6), or LAZ, at millimetres.
pub fn write_las(scene: &Scene, options: &LasOptions) -> Result<Vec<u8>, FormatError> {
    scene.check_lengths()?;
    if matches!(options.negative_class, 2 | 12) {
        return Err(FormatError::new(format!(
            "negative points cannot be written as class {}: 2 is ground (positive) and 12 is LAS's overlap flag",
            options.negative_class
        )));
    }
    let mut builder = Builder::from((1, 4));
    builder.generating_software = format!("travlab {}", env!("CARGO_PKG_VERSION"));
    builder.point_format = las::point::Format::new(6).map_err(las_error)?;
    builder.point_format.is_compressed = options.compressed;
    let offset = scene.origin_m.map(f64::round);
    builder.transforms = Vector {
        x: Transform {
            scale: SCALE,
            offset: offset[0],
        },
        y: Transform {
            scale: SCALE,
            offset: offset[1],
        },
        z: Transform {
            scale: SCALE,
            offset: offset[2],
        },
    };
    // A point the header's transform cannot hold fails in the las writer
    // after it started, and its drop then panics: refuse it first.
    if let Some((lo, hi)) = scene.bounds_m() {
        for a in 0..3 {
            for v in [lo[a], hi[a]] {
                let stored = ((scene.origin_m[a] + f64::from(v) - offset[a]) / SCALE).round();
                if !(f64::from(i32::MIN)..=f64::from(i32::MAX)).contains(&stored) {
                    return Err(FormatError::new(format!(
                        "the scene spans {:.0} m to {:.0} m on axis {a}: more than LAS holds at millimetres (2,147 km either side)",
                        scene.origin_m[a] + f64::from(lo[a]),
                        scene.origin_m[a] + f64::from(hi[a])
                    )));
                }
            }
        }
    }
    let header = builder.into_header().map_err(las_error)?;
    let mut writer = Writer::new(Cursor::new(Vec::new()), header).map_err(las_error)?;
    let map = asprs_class_map();
    for (i, p) in scene.positions_m.iter().enumerate() {
        let intensity = scene
            .intensity
            .as_ref()
            .map_or(0, |v| (v[i].clamp(0.0, 1.0) * 65535.0).round() as u16);
        let class = classification(scene, i, options, &map);
        let point = Point {
            x: scene.origin_m[0] + f64::from(p[0]),
            y: scene.origin_m[1] + f64::from(p[1]),
            z: scene.origin_m[2] + f64::from(p[2]),
            intensity,
            classification: Classification::new(class).map_err(las_error)?,
            return_number: 1,
            number_of_returns: 1,
            // Point format 6 has a GPS time; a scene has none.
            gps_time: Some(0.0),
            ..Default::default()
        };
        writer.write_point(point).map_err(las_error)?;
    }
    Ok(writer.into_inner().map_err(las_error)?.into_inner())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scene() -> Scene {
        let mut s =
            Scene::from_positions(vec![[0.0, 0.0, 0.0], [1.25, -2.5, 3.001], [7.0, 8.0, 9.0]]);
        s.origin_m = [352_000.0, 5_600_000.0, 100.0];
        s.intensity = Some(vec![0.0, 0.5, 1.0]);
        s.labels = vec![Label::Positive, Label::Negative, Label::Unlabeled];
        s.class_ids = Some(vec![40, 40, 5]);
        s
    }

    #[test]
    fn las_and_laz_keep_points_intensity_and_labels_as_classes() {
        for compressed in [false, true] {
            let s = scene();
            let options = LasOptions {
                compressed,
                ..LasOptions::default()
            };
            let (back, info) = read_las(write_las(&s, &options).unwrap()).unwrap();
            assert_eq!(info.compressed, compressed);
            assert_eq!((info.version.as_str(), info.point_format), ("1.4", 6));
            assert_eq!(back.origin_m, s.origin_m);
            for (a, b) in back.positions_m.iter().zip(&s.positions_m) {
                for k in 0..3 {
                    assert!((a[k] - b[k]).abs() <= 0.0005 + 1e-6, "{a:?} vs {b:?}");
                }
            }
            let int = back.intensity.clone().unwrap();
            for (a, b) in int.iter().zip(s.intensity.as_ref().unwrap()) {
                assert!((a - b).abs() <= 0.5 / 65535.0, "{a} vs {b}");
            }
            // SemanticKITTI ids are not ASPRS codes: positive is written as
            // ground, negative as 64, unlabelled as unclassified.
            assert_eq!(back.class_ids, Some(vec![2, NEGATIVE_CLASS as u16, 1]));
            let labels = asprs_class_map().labels(back.class_ids.as_ref().unwrap(), Role::Eval);
            assert_eq!(labels, s.labels);
        }
    }

    #[test]
    fn codes_read_from_las_stay_where_they_mean_the_label() {
        let mut s = scene();
        // Read from LAS: high vegetation brushed positive, ground brushed
        // negative, a building left negative, noise unlabelled.
        s.positions_m.push([1.0, 1.0, 1.0]);
        s.labels = vec![
            Label::Positive,
            Label::Negative,
            Label::Negative,
            Label::Unlabeled,
        ];
        s.class_ids = Some(vec![5, 2, 6, 7]);
        s.intensity = None;
        let options = LasOptions {
            asprs_class_ids: true,
            negative_class: 6,
            ..LasOptions::default()
        };
        let (back, _) = read_las(write_las(&s, &options).unwrap()).unwrap();
        assert_eq!(back.class_ids, Some(vec![2, 6, 6, 7]));
        assert_eq!(
            back.intensity,
            Some(vec![0.0; 4]),
            "no intensity is written as 0"
        );
    }

    #[test]
    fn a_negative_class_of_ground_or_overlap_is_refused() {
        for c in [2, 12] {
            let options = LasOptions {
                negative_class: c,
                ..LasOptions::default()
            };
            let e = write_las(&scene(), &options).unwrap_err();
            assert!(e.0.contains("cannot be written as class"), "{e}");
        }
    }

    #[test]
    fn truncated_and_absurd_files_are_refused_before_allocating() {
        let bytes = write_las(&scene(), &LasOptions::default()).unwrap();
        for cut in [0, 100, bytes.len() - 10] {
            assert!(read_las(bytes[..cut].to_vec()).is_err(), "cut at {cut}");
        }
        // The 1.4 count (the legacy one at 107 cleared) claims 2^40 points.
        let mut huge = bytes.clone();
        huge[107..111].copy_from_slice(&0u32.to_le_bytes());
        huge[247..255].copy_from_slice(&(1u64 << 40).to_le_bytes());
        let e = read_las(huge).unwrap_err();
        assert!(e.0.contains("points"), "{e}");
        let mut short = bytes.clone();
        short[107..111].copy_from_slice(&1000u32.to_le_bytes());
        let e = read_las(short).unwrap_err();
        assert!(e.0.contains("truncated"), "{e}");
    }

    #[test]
    fn a_scene_wider_than_las_holds_is_refused_not_a_panic() {
        // Found by fuzzing: 4,000 km from the origin at millimetres.
        let mut s = Scene::from_positions(vec![[0.0, 0.0, 0.0], [4.0e6, 0.0, 0.0]]);
        s.origin_m = [0.0; 3];
        let e = write_las(&s, &LasOptions::default()).unwrap_err();
        assert!(e.0.contains("more than LAS holds"), "{e}");
    }

    #[test]
    fn a_laz_of_several_chunks_passes_the_layer_check_and_a_bad_size_does_not() {
        // laz-rs writes 50,000 points a chunk: three chunks.
        let n = 120_000;
        let s = Scene::from_positions((0..n).map(|i| [i as f32 * 0.01, 0.0, 1.0]).collect());
        let options = LasOptions {
            compressed: true,
            ..LasOptions::default()
        };
        let bytes = write_las(&s, &options).unwrap();
        let (back, _) = read_las(bytes.clone()).unwrap();
        assert_eq!(back.len(), n);
        // The first chunk's first layer size, after the chunk table offset,
        // the raw first point (30 bytes) and the point count, made huge.
        let header = las::Header::new(Cursor::new(&bytes)).unwrap();
        let start = header.clone().into_raw().unwrap().offset_to_point_data as usize;
        let mut bad = bytes.clone();
        let at = start + 8 + 30 + 4;
        bad[at..at + 4].copy_from_slice(&u32::MAX.to_le_bytes());
        let e = read_las(bad).unwrap_err();
        assert!(e.0.contains("LAZ chunk 0 declares"), "{e}");
    }

    #[test]
    fn an_extended_vlr_longer_than_the_file_is_refused() {
        let mut bytes = write_las(&scene(), &LasOptions::default()).unwrap();
        // One EVLR at the end of the file, claiming 2^62 bytes.
        let at = bytes.len() as u64;
        bytes[235..243].copy_from_slice(&at.to_le_bytes());
        bytes[243..247].copy_from_slice(&1u32.to_le_bytes());
        let mut evlr = vec![0u8; 60];
        evlr[20..28].copy_from_slice(&(1u64 << 62).to_le_bytes());
        bytes.extend_from_slice(&evlr);
        let e = read_las(bytes).unwrap_err();
        assert!(e.0.contains("extended VLR 0 of 1 runs past the end"), "{e}");
    }

    #[test]
    fn an_extended_vlr_offset_near_the_end_of_memory_is_refused() {
        // Found by fuzzing: the offset plus the record's header overflowed.
        let bytes = include_bytes!("testdata/evlr_at_the_end_of_memory.las").to_vec();
        assert!(read_las(bytes).is_err());
    }

    #[test]
    fn laz_layers_past_the_end_of_a_header_las_cannot_rebuild_are_refused() {
        // Found by fuzzing: the layer check took the point data's offset
        // from a raw header the las crate could not rebuild, and skipped.
        let bytes = include_bytes!("testdata/laz_layers_past_the_end.laz").to_vec();
        let e = read_las(bytes).unwrap_err();
        assert!(e.0.contains("LAZ chunk 0 declares"), "{e}");
    }

    #[test]
    fn a_laz_chunk_table_longer_than_the_file_is_refused() {
        // Found by fuzzing: laz-rs reserved 52 GiB for the declared chunks.
        let bytes = include_bytes!("testdata/laz_huge_chunk_table.laz").to_vec();
        let e = read_las(bytes).unwrap_err();
        assert!(e.0.contains("chunk table declares"), "{e}");
    }

    #[test]
    fn a_chunk_table_found_from_the_end_of_the_file_is_read_and_checked() {
        // A writer that cannot seek back writes -1 before the chunks and
        // the table's offset in the file's last 8 bytes.
        let options = LasOptions {
            compressed: true,
            ..LasOptions::default()
        };
        let bytes = write_las(&scene(), &options).unwrap();
        let header = las::Header::new(Cursor::new(&bytes)).unwrap();
        let start = header.clone().into_raw().unwrap().offset_to_point_data as usize;
        let table = i64::from_le_bytes(bytes[start..start + 8].try_into().unwrap());
        let mut streamed = bytes.clone();
        streamed[start..start + 8].copy_from_slice(&(-1i64).to_le_bytes());
        streamed.extend_from_slice(&table.to_le_bytes());
        let (back, _) = read_las(streamed.clone()).unwrap();
        assert_eq!(back.len(), scene().len());
        // The table found there declaring 2^31 chunks is refused.
        let at = table as usize + 4;
        streamed[at..at + 4].copy_from_slice(&(1u32 << 31).to_le_bytes());
        let e = read_las(streamed).unwrap_err();
        assert!(e.0.contains("chunk table declares"), "{e}");
    }

    #[test]
    fn records_of_64_kib_are_read_in_batches_of_bounded_bytes() {
        // Found by fuzzing: 2^20 points of a 65,535-byte record asked for
        // 68 GiB. Extra bytes widen every record to the most LAS allows.
        let mut builder = Builder::from((1, 4));
        builder.point_format = las::point::Format::new(6).unwrap();
        builder.point_format.extra_bytes = u16::MAX - 30;
        let mut writer =
            Writer::new(Cursor::new(Vec::new()), builder.into_header().unwrap()).unwrap();
        for i in 0..600 {
            let p = Point {
                x: f64::from(i),
                gps_time: Some(0.0),
                extra_bytes: vec![0; usize::from(u16::MAX - 30)],
                ..Point::default()
            };
            writer.write_point(p).unwrap();
        }
        let bytes = writer.into_inner().unwrap().into_inner();
        let (back, _) = read_las(bytes).unwrap();
        assert_eq!(back.len(), 600);
        assert!(
            BATCH_BYTES / u64::from(u16::MAX) < 600,
            "more than one batch"
        );
    }

    #[test]
    fn a_variable_chunk_table_holding_fewer_points_than_declared_is_refused() {
        // Found by fuzzing: laz-rs indexed past the end of the table.
        let bytes = include_bytes!("testdata/laz_chunk_table_short.laz").to_vec();
        let e = read_las(bytes).unwrap_err();
        assert!(e.0.contains("chunk table holds"), "{e}");
    }

    #[test]
    fn chunk_point_counts_summing_past_u64_are_not_a_panic() {
        // Found by fuzzing: the sum of the table's counts overflowed.
        let bytes = include_bytes!("testdata/laz_chunk_counts_overflow.laz").to_vec();
        assert!(read_las(bytes).is_err());
    }

    #[test]
    fn laz_items_whose_sizes_disagree_are_refused() {
        // Found by fuzzing: laz-rs split a point past its end.
        let bytes = include_bytes!("testdata/laz_item_sizes_disagree.laz").to_vec();
        let e = read_las(bytes).unwrap_err();
        assert!(e.0.contains("a Point14 item of 14 bytes"), "{e}");
    }

    #[test]
    fn a_corrupt_compressed_chunk_table_is_an_error() {
        // Found by fuzzing: laz-rs's arithmetic decoder indexed past a
        // symbol table while decoding the chunk table.
        let bytes = include_bytes!("testdata/laz_chunk_table_corrupt.laz").to_vec();
        let e = read_las(bytes).unwrap_err();
        assert!(e.0.starts_with("corrupt point data"), "{e}");
    }

    #[test]
    fn an_empty_scene_round_trips() {
        let s = Scene::from_positions(vec![]);
        let (back, _) = read_las(write_las(&s, &LasOptions::default()).unwrap()).unwrap();
        assert_eq!(back.len(), 0);
    }
}
