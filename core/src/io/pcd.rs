//! PCD, the Point Cloud Library's format, through pcd-rs: ASCII, binary and
//! binary_compressed read, binary written.
//!
//! Fields `x y z` (float), `intensity` (or `i`), `label`, `class` and
//! `traversability` are read; any others are skipped. `label` holds
//! travlab's labels (0 unlabelled, 1 positive, 2 negative) as PLY's does;
//! a `label` with larger values is a PCL segment or class id, and is read
//! as class ids so that a class map applies. Points with a NaN coordinate
//! (the holes of an organised cloud) are dropped and counted.
//!
//! ```
//! use travlab_core::io::pcd::{read_pcd, write_pcd};
//! use travlab_core::scene::{Label, Scene};
//! let mut scene = Scene::from_positions(vec![[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]]);
//! scene.labels[1] = Label::Negative;
//! let mut bytes = Vec::new();
//! write_pcd(&scene, &[], &[], &mut bytes).unwrap();
//! let (back, info) = read_pcd(&bytes).unwrap();
//! assert_eq!(back, scene);
//! assert_eq!(info.encoding, "binary");
//! ```

use std::io::{Cursor, Write};

use pcd_rs::{DataKind, DynReader, DynRecord, Field, FieldDef, PcdMeta, ValueKind};

use super::ply::{Column, ColumnData, MAX_POINTS};
use super::property::Known;
use super::{FormatError, one_line};
use crate::scene::{Label, Scene};

/// What a PCD file held.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct PcdInfo {
    /// `ascii`, `binary` or `binary_compressed`.
    pub encoding: &'static str,
    /// Fields and their types as stored (`F4`, `U1`, ...).
    pub properties: Vec<(String, String)>,
    /// Whether `label` held travlab's labels.
    pub has_labels: bool,
    /// Whether `label` held larger ids, read as class ids.
    pub labels_as_classes: bool,
    /// Points dropped for a NaN coordinate.
    pub dropped_nan: usize,
}

impl Known {
    /// Coordinates and traversability must be floats; labels and classes
    /// may be either (pypcd4 writes floats), as long as each is whole.
    fn wants_float(self) -> Option<bool> {
        match self {
            Known::X | Known::Y | Known::Z | Known::Traversability => Some(true),
            Known::Label | Known::Class | Known::Intensity => None,
        }
    }
}

fn type_name(kind: ValueKind) -> &'static str {
    match kind {
        ValueKind::U8 => "U1",
        ValueKind::U16 => "U2",
        ValueKind::U32 => "U4",
        ValueKind::U64 => "U8",
        ValueKind::I8 => "I1",
        ValueKind::I16 => "I2",
        ValueKind::I32 => "I4",
        ValueKind::I64 => "I8",
        ValueKind::F32 => "F4",
        ValueKind::F64 => "F8",
    }
}

fn is_float(kind: ValueKind) -> bool {
    matches!(kind, ValueKind::F32 | ValueKind::F64)
}

/// Where each known field sits: its byte offset in a binary record and
/// its index among a parsed record's fields (pcd-rs drops `_` padding).
#[derive(Clone, Copy, Debug)]
struct Slot {
    offset: usize,
    index: usize,
    kind: ValueKind,
}

struct Layout {
    slots: [Option<Slot>; 7],
    record_bytes: usize,
    values_per_record: usize,
}

impl Layout {
    fn of(fields: &[FieldDef]) -> Result<Layout, FormatError> {
        let mut slots = [None; 7];
        let (mut offset, mut index, mut values) = (0usize, 0usize, 0usize);
        for def in fields {
            let count = usize::try_from(def.count)
                .ok()
                .filter(|&c| c > 0 && c <= 1 << 16)
                .ok_or_else(|| {
                    FormatError::new(format!("field {} has COUNT {}", def.name, def.count))
                })?;
            if let Some(known) = Known::from_name(&def.name) {
                if count != 1 {
                    return Err(FormatError::new(format!(
                        "field {} has COUNT {count}; travlab reads it as one value a point",
                        def.name
                    )));
                }
                if let Some(float) = known.wants_float()
                    && float != is_float(def.kind)
                {
                    return Err(FormatError::new(format!(
                        "field {} is {}; expected {}",
                        def.name,
                        type_name(def.kind),
                        if float {
                            "a float (F4 or F8)"
                        } else {
                            "an integer"
                        }
                    )));
                }
                slots[known as usize] = Some(Slot {
                    offset,
                    index,
                    kind: def.kind,
                });
            }
            offset += def.kind.byte_size() * count;
            values += count;
            if def.name != "_" {
                index += 1;
            }
        }
        for (k, name) in [(Known::X, "x"), (Known::Y, "y"), (Known::Z, "z")] {
            if slots[k as usize].is_none() {
                return Err(FormatError::new(format!("no {name} field")));
            }
        }
        Ok(Layout {
            slots,
            record_bytes: offset,
            values_per_record: values,
        })
    }

    fn slot(&self, k: Known) -> Option<Slot> {
        self.slots[k as usize]
    }
}

/// A value of a binary record (PCD's binary data is little-endian).
fn value_at(row: &[u8], slot: Slot) -> f64 {
    let b = &row[slot.offset..slot.offset + slot.kind.byte_size()];
    let a = |n: usize| -> [u8; 8] {
        let mut out = [0u8; 8];
        out[..n].copy_from_slice(&b[..n]);
        out
    };
    match slot.kind {
        ValueKind::U8 => b[0] as f64,
        ValueKind::I8 => b[0] as i8 as f64,
        ValueKind::U16 => u16::from_le_bytes([b[0], b[1]]) as f64,
        ValueKind::I16 => i16::from_le_bytes([b[0], b[1]]) as f64,
        ValueKind::U32 => u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
        ValueKind::I32 => i32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
        ValueKind::F32 => f32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
        ValueKind::U64 => u64::from_le_bytes(a(8)) as f64,
        ValueKind::I64 => i64::from_le_bytes(a(8)) as f64,
        ValueKind::F64 => f64::from_le_bytes(a(8)),
    }
}

/// The first value of a parsed record's field.
fn value_of(field: &Field) -> f64 {
    fn first<T: Copy + Into<f64>>(v: &[T]) -> f64 {
        v.first().map_or(f64::NAN, |&x| x.into())
    }
    match field {
        Field::I8(v) => first(v),
        Field::I16(v) => first(v),
        Field::I32(v) => first(v),
        Field::I64(v) => v.first().map_or(f64::NAN, |&x| x as f64),
        Field::U8(v) => first(v),
        Field::U16(v) => first(v),
        Field::U32(v) => first(v),
        Field::U64(v) => v.first().map_or(f64::NAN, |&x| x as f64),
        Field::F32(v) => first(v),
        Field::F64(v) => first(v),
    }
}

/// The scene's columns, filled a point at a time.
struct Columns {
    double: bool,
    origin: Option<[f64; 3]>,
    positions: Vec<[f32; 3]>,
    intensity: Option<Vec<f32>>,
    label: Option<Vec<u32>>,
    class: Option<Vec<u16>>,
    traversability: Option<Vec<f32>>,
    dropped_nan: usize,
}

impl Columns {
    fn new(layout: &Layout, capacity: usize) -> Columns {
        let has = |k| layout.slot(k).is_some();
        let double = [Known::X, Known::Y, Known::Z]
            .iter()
            .any(|&k| layout.slot(k).is_some_and(|s| s.kind == ValueKind::F64));
        Columns {
            double,
            origin: None,
            positions: Vec::with_capacity(capacity),
            intensity: has(Known::Intensity).then(|| Vec::with_capacity(capacity)),
            label: has(Known::Label).then(|| Vec::with_capacity(capacity)),
            class: has(Known::Class).then(|| Vec::with_capacity(capacity)),
            traversability: has(Known::Traversability).then(|| Vec::with_capacity(capacity)),
            dropped_nan: 0,
        }
    }

    /// Point `i` (counted in the file), its values by [`Known`].
    fn push(&mut self, i: usize, get: impl Fn(Known) -> f64) -> Result<(), FormatError> {
        let xyz = [get(Known::X), get(Known::Y), get(Known::Z)];
        if xyz.iter().any(|v| v.is_nan()) {
            self.dropped_nan += 1;
            return Ok(());
        }
        if xyz.iter().any(|v| v.is_infinite()) {
            return Err(FormatError::new(format!(
                "point {i}: coordinate ({}, {}, {}) is not finite",
                xyz[0], xyz[1], xyz[2]
            )));
        }
        // Doubles are georeferenced coordinates: keep them relative to the
        // first point's whole metres, as PLY's are.
        let double = self.double;
        let origin = *self.origin.get_or_insert_with(|| {
            if double {
                xyz.map(f64::round)
            } else {
                [0.0; 3]
            }
        });
        let local = [0, 1, 2].map(|a| (xyz[a] - origin[a]) as f32);
        if local.iter().any(|v| !v.is_finite()) {
            return Err(FormatError::new(format!(
                "point {i}: coordinate ({}, {}, {}) lies too far from the first point",
                xyz[0], xyz[1], xyz[2]
            )));
        }
        self.positions.push(local);
        if let Some(v) = &mut self.intensity {
            let x = get(Known::Intensity) as f32;
            if !x.is_finite() {
                return Err(FormatError::new(format!("point {i}: intensity {x}")));
            }
            v.push(x);
        }
        if let Some(v) = &mut self.label {
            let x = get(Known::Label);
            if !(0.0..=u32::MAX as f64).contains(&x) || x.fract() != 0.0 {
                return Err(FormatError::new(format!("point {i}: label {x}")));
            }
            v.push(x as u32);
        }
        if let Some(v) = &mut self.class {
            let x = get(Known::Class);
            if !(0.0..=65535.0).contains(&x) || x.fract() != 0.0 {
                return Err(FormatError::new(format!(
                    "point {i}: class {x} (0 to 65535)"
                )));
            }
            v.push(x as u16);
        }
        if let Some(v) = &mut self.traversability {
            let x = get(Known::Traversability) as f32;
            if !(x.is_nan() || (0.0..=1.0).contains(&x)) {
                return Err(FormatError::new(format!(
                    "point {i}: traversability {x} (0 to 1, or NaN)"
                )));
            }
            v.push(x);
        }
        Ok(())
    }

    /// Appends the columns of the points after these.
    fn append(&mut self, mut next: Columns) {
        fn join<T>(a: &mut Option<Vec<T>>, b: &mut Option<Vec<T>>) {
            if let (Some(a), Some(b)) = (a, b) {
                a.append(b);
            }
        }
        self.positions.append(&mut next.positions);
        join(&mut self.intensity, &mut next.intensity);
        join(&mut self.label, &mut next.label);
        join(&mut self.class, &mut next.class);
        join(&mut self.traversability, &mut next.traversability);
        self.dropped_nan += next.dropped_nan;
    }

    /// The scene, and whether `label` held labels or class ids.
    fn finish(self) -> Result<(Scene, bool, bool), FormatError> {
        let n = self.positions.len();
        let (labels, has_labels, as_classes, class_ids) = match (self.label, self.class) {
            (Some(raw), class) if raw.iter().all(|&v| v <= 2) => {
                let labels = raw
                    .iter()
                    .map(|&v| Label::from_u8(v as u8).unwrap_or_default())
                    .collect();
                (labels, true, false, class)
            }
            (Some(_), Some(_)) => {
                return Err(FormatError::new(
                    "label holds values above 2 (travlab's labels are 0, 1 and 2) beside a class field",
                ));
            }
            (Some(raw), None) => {
                let ids = raw
                    .iter()
                    .map(|&v| u16::try_from(v))
                    .collect::<Result<Vec<u16>, _>>()
                    .map_err(|_| {
                        FormatError::new("label holds ids above 65535, read as class ids")
                    })?;
                (vec![Label::Unlabeled; n], false, true, Some(ids))
            }
            (None, class) => (vec![Label::Unlabeled; n], false, false, class),
        };
        let scene = Scene {
            origin_m: self.origin.unwrap_or_default(),
            positions_m: self.positions,
            intensity: self.intensity,
            labels,
            traversability: self.traversability,
            class_ids,
        };
        Ok((scene, has_labels, as_classes))
    }
}

fn header_error(e: pcd_rs::Error) -> FormatError {
    FormatError::new(format!("PCD header: {}", one_line(&e.to_string())))
}

/// Reads a PCD file's bytes. Counts are checked against the bytes there
/// are before anything is allocated.
pub fn read_pcd(bytes: &[u8]) -> Result<(Scene, PcdInfo), FormatError> {
    let mut cursor = Cursor::new(bytes);
    let meta = PcdMeta::from_reader(&mut cursor).map_err(header_error)?;
    let data = &bytes[(cursor.position() as usize).min(bytes.len())..];
    let layout = Layout::of(&meta.field_defs.fields)?;
    let n = usize::try_from(meta.num_points)
        .ok()
        .filter(|&n| n <= MAX_POINTS)
        .ok_or_else(|| {
            FormatError::new(format!(
                "header declares {} points, more than the {MAX_POINTS} a scene may hold",
                meta.num_points
            ))
        })?;
    let record = layout.record_bytes;
    let need = n.saturating_mul(record);
    let mut columns;
    let encoding = match meta.data {
        DataKind::Binary => {
            if data.len() < need {
                return Err(FormatError::new(format!(
                    "truncated: {n} points of {record} bytes need {need} bytes of data, the file holds {}",
                    data.len()
                )));
            }
            columns = decode_binary(&data[..need], &layout)?;
            "binary"
        }
        DataKind::BinaryCompressed => {
            let sizes = |at: usize| {
                data.get(at..at + 4)
                    .map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as usize)
            };
            let (Some(packed), Some(unpacked)) = (sizes(0), sizes(4)) else {
                return Err(FormatError::new(
                    "truncated: no compressed sizes after DATA",
                ));
            };
            if packed > data.len() - 8 {
                return Err(FormatError::new(format!(
                    "truncated: {packed} compressed bytes declared, the file holds {}",
                    data.len() - 8
                )));
            }
            // LZF expands at most 132 times (a 2-byte back reference of 264 bytes).
            if unpacked != need || unpacked > packed.saturating_mul(132) + 32 {
                return Err(FormatError::new(format!(
                    "compressed data unpacks to {unpacked} bytes; {n} points of {record} bytes are {need}"
                )));
            }
            columns = Columns::new(&layout, n);
            read_records(bytes, &layout, &mut columns)?;
            "binary_compressed"
        }
        DataKind::Ascii => {
            // Each value takes at least a digit and a separator.
            if n.saturating_mul(2 * layout.values_per_record) > data.len() + 1 {
                return Err(FormatError::new(format!(
                    "truncated: {n} points declared, {} bytes of text cannot hold them",
                    data.len()
                )));
            }
            columns = Columns::new(&layout, n);
            read_records(bytes, &layout, &mut columns)?;
            "ascii"
        }
    };
    if columns.positions.len() + columns.dropped_nan != n {
        return Err(FormatError::new(format!(
            "truncated: {n} points declared, {} read",
            columns.positions.len() + columns.dropped_nan
        )));
    }
    let dropped_nan = columns.dropped_nan;
    let (scene, has_labels, labels_as_classes) = columns.finish()?;
    let properties = meta
        .field_defs
        .fields
        .iter()
        .filter(|f| f.name != "_")
        .map(|f| (f.name.clone(), type_name(f.kind).to_string()))
        .collect();
    Ok((
        scene,
        PcdInfo {
            encoding,
            properties,
            has_labels,
            labels_as_classes,
            dropped_nan,
        },
    ))
}

/// Decodes binary records in parallel chunks, each into columns of its
/// own, joined in order (the first fault in the file is the one named).
fn decode_binary(data: &[u8], layout: &Layout) -> Result<Columns, FormatError> {
    use rayon::prelude::*;
    const ROWS: usize = 1 << 16;
    let record = layout.record_bytes.max(1);
    let get = |row: &[u8], k: Known| layout.slot(k).map_or(f64::NAN, |s| value_at(row, s));
    // The origin comes from the first point with coordinates, as a
    // sequential read would take it.
    let mut first = Columns::new(layout, 0);
    first.origin = data.chunks_exact(record).find_map(|row| {
        let xyz = [Known::X, Known::Y, Known::Z].map(|k| get(row, k));
        (!xyz.iter().any(|v| v.is_nan())).then(|| {
            if first.double {
                xyz.map(f64::round)
            } else {
                [0.0; 3]
            }
        })
    });
    let parts: Vec<Result<Columns, FormatError>> = data
        .par_chunks(ROWS * record)
        .enumerate()
        .map(|(c, bytes)| {
            let mut part = Columns::new(layout, bytes.len() / record);
            part.origin = first.origin;
            for (j, row) in bytes.chunks_exact(record).enumerate() {
                part.push(c * ROWS + j, |k| get(row, k))?;
            }
            Ok(part)
        })
        .collect();
    let mut all = Columns::new(layout, data.len() / record);
    all.origin = first.origin;
    for part in parts {
        all.append(part?);
    }
    Ok(all)
}

/// Parses records with pcd-rs (ASCII and compressed data).
fn read_records(bytes: &[u8], layout: &Layout, columns: &mut Columns) -> Result<(), FormatError> {
    let reader = DynReader::from_bytes(bytes).map_err(header_error)?;
    for (i, record) in reader.enumerate() {
        let DynRecord(fields) = record
            .map_err(|e| FormatError::new(format!("point {i}: {}", one_line(&e.to_string()))))?;
        columns.push(i, |k| {
            layout
                .slot(k)
                .and_then(|s| fields.get(s.index))
                .map_or(f64::NAN, value_of)
        })?;
    }
    Ok(())
}

/// Writes `scene` as binary PCD: `x y z` (doubles when the scene has an
/// origin, so georeferenced coordinates keep their precision), then
/// `intensity`, `label`, `class` and `traversability` where the scene has
/// them, then `extra`; `comments` go in the header.
pub fn write_pcd<W: Write + ?Sized>(
    scene: &Scene,
    extra: &[Column],
    comments: &[String],
    out: &mut W,
) -> Result<(), FormatError> {
    scene.check_lengths()?;
    let n = scene.len();
    for c in extra {
        let len = match c.data {
            ColumnData::F32(v) => v.len(),
            ColumnData::U8(v) => v.len(),
            ColumnData::I32(v) => v.len(),
        };
        if len != n {
            return Err(FormatError::new(format!(
                "{} has {len} values for {n} points",
                c.name
            )));
        }
    }
    let double = scene.origin_m != [0.0; 3];
    let mut fields: Vec<(&str, &str, usize)> = vec![];
    let axis = if double { ("F", 8) } else { ("F", 4) };
    for name in ["x", "y", "z"] {
        fields.push((name, axis.0, axis.1));
    }
    if scene.intensity.is_some() {
        fields.push(("intensity", "F", 4));
    }
    fields.push(("label", "U", 1));
    if scene.class_ids.is_some() {
        fields.push(("class", "U", 2));
    }
    if scene.traversability.is_some() {
        fields.push(("traversability", "F", 4));
    }
    for c in extra {
        let (t, s) = match c.data {
            ColumnData::F32(_) => ("F", 4),
            ColumnData::U8(_) => ("U", 1),
            ColumnData::I32(_) => ("I", 4),
        };
        fields.push((c.name, t, s));
    }
    let mut header =
        String::from("# .PCD v0.7 - Point Cloud Data file format, written by travlab\n");
    for c in comments {
        header.push_str(&format!("# {}\n", one_line(c)));
    }
    let join = |f: &dyn Fn(&(&str, &str, usize)) -> String| {
        fields.iter().map(f).collect::<Vec<_>>().join(" ")
    };
    header.push_str("VERSION 0.7\n");
    header.push_str(&format!("FIELDS {}\n", join(&|f| f.0.to_string())));
    header.push_str(&format!("SIZE {}\n", join(&|f| f.2.to_string())));
    header.push_str(&format!("TYPE {}\n", join(&|f| f.1.to_string())));
    header.push_str(&format!("COUNT {}\n", join(&|_| "1".to_string())));
    header.push_str(&format!(
        "WIDTH {n}\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS {n}\nDATA binary\n"
    ));
    out.write_all(header.as_bytes()).map_err(FormatError::io)?;
    let stride: usize = fields.iter().map(|f| f.2).sum();
    let mut buf = Vec::with_capacity(stride * 65_536);
    for start in (0..n).step_by(65_536) {
        buf.clear();
        for i in start..(start + 65_536).min(n) {
            for (&v, &o) in scene.positions_m[i].iter().zip(&scene.origin_m) {
                if double {
                    buf.extend_from_slice(&(o + f64::from(v)).to_le_bytes());
                } else {
                    buf.extend_from_slice(&v.to_le_bytes());
                }
            }
            if let Some(v) = &scene.intensity {
                buf.extend_from_slice(&v[i].to_le_bytes());
            }
            buf.push(scene.labels[i] as u8);
            if let Some(v) = &scene.class_ids {
                buf.extend_from_slice(&v[i].to_le_bytes());
            }
            if let Some(v) = &scene.traversability {
                buf.extend_from_slice(&v[i].to_le_bytes());
            }
            for c in extra {
                match c.data {
                    ColumnData::F32(v) => buf.extend_from_slice(&v[i].to_le_bytes()),
                    ColumnData::U8(v) => buf.push(v[i]),
                    ColumnData::I32(v) => buf.extend_from_slice(&v[i].to_le_bytes()),
                }
            }
        }
        out.write_all(&buf).map_err(FormatError::io)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use pcd_rs::{DynWriter, Schema, WriterInit};

    fn scene() -> Scene {
        let mut s =
            Scene::from_positions(vec![[0.0, 0.0, 0.0], [1.5, -2.25, 3.0], [7.0, 8.0, 9.0]]);
        s.origin_m = [352_000.0, 5_600_000.0, 100.0];
        s.intensity = Some(vec![0.1, 0.5, 1.0]);
        s.labels = vec![Label::Positive, Label::Negative, Label::Unlabeled];
        s.class_ids = Some(vec![40, 50, 0]);
        s.traversability = Some(vec![0.25, f32::NAN, 1.0]);
        s
    }

    fn header(fields: &str, size: &str, ty: &str, n: usize, data: &str) -> String {
        let count = vec!["1"; fields.split(' ').count()].join(" ");
        format!(
            "VERSION 0.7\nFIELDS {fields}\nSIZE {size}\nTYPE {ty}\nCOUNT {count}\nWIDTH {n}\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS {n}\nDATA {data}\n"
        )
    }

    #[test]
    fn binary_round_trips_every_column_with_georeferenced_doubles() {
        let s = scene();
        let mut bytes = Vec::new();
        write_pcd(&s, &[], &["made by a test".into()], &mut bytes).unwrap();
        let text = String::from_utf8_lossy(&bytes[..200]);
        assert!(text.contains("# made by a test"), "{text}");
        assert!(text.contains("SIZE 8 8 8 4 1 2 4"), "{text}");
        let (back, info) = read_pcd(&bytes).unwrap();
        assert_eq!(back, s);
        assert!(info.has_labels && !info.labels_as_classes);
        assert_eq!(info.dropped_nan, 0);
        assert_eq!(info.properties[3], ("intensity".into(), "F4".into()));
    }

    #[test]
    fn ascii_with_comments_fields_in_any_order_nan_holes_and_skipped_fields() {
        // PCL's own comment line, `i` for intensity, an rgb field to skip,
        // z before x, and a NaN point (an organised cloud's hole).
        let text = format!(
            "# .PCD v0.7 - Point Cloud Data file format\n{}\
             3 0.5 1 16711680 2\nnan 0 nan 0 nan\n6 0.25 4 255 5\n",
            // A comment between entries too (CVAT's reader broke on one).
            header("z i x rgb y", "4 4 4 4 4", "F F F U F", 3, "ascii")
                .replace("FIELDS", "# between entries\nFIELDS")
        );
        let (s, info) = read_pcd(text.as_bytes()).unwrap();
        assert_eq!(info.encoding, "ascii");
        assert_eq!(info.dropped_nan, 1);
        assert_eq!(s.positions_m, vec![[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]]);
        assert_eq!(s.intensity, Some(vec![0.5, 0.25]));
        assert!(!info.has_labels);
    }

    #[test]
    fn a_label_above_two_is_read_as_class_ids() {
        let text = format!(
            "{}0 0 0 40\n1 1 1 2\n",
            header("x y z label", "4 4 4 4", "F F F U", 2, "ascii")
        );
        let (s, info) = read_pcd(text.as_bytes()).unwrap();
        assert!(info.labels_as_classes && !info.has_labels);
        assert_eq!(s.class_ids, Some(vec![40, 2]));
        assert_eq!(s.labels, vec![Label::Unlabeled; 2]);
        let text = format!(
            "{}0 0 0 1\n1 1 1 2\n",
            header("x y z label", "4 4 4 1", "F F F U", 2, "ascii")
        );
        let (s, info) = read_pcd(text.as_bytes()).unwrap();
        assert!(info.has_labels);
        assert_eq!(s.labels, vec![Label::Positive, Label::Negative]);
    }

    #[test]
    fn binary_compressed_written_by_pcd_rs_is_read() {
        let schema = Schema {
            fields: ["x", "y", "z", "intensity"]
                .map(|name| FieldDef {
                    name: name.into(),
                    kind: ValueKind::F32,
                    count: 1,
                })
                .to_vec(),
        };
        let mut bytes = Vec::new();
        let mut writer: DynWriter<_> = WriterInit {
            width: 100,
            height: 1,
            viewpoint: Default::default(),
            data_kind: DataKind::BinaryCompressed,
            schema: Some(schema),
            version: None,
        }
        .build_from_writer(Cursor::new(&mut bytes))
        .unwrap();
        for i in 0..100 {
            let v = i as f32;
            let record = DynRecord(vec![
                Field::F32(vec![v]),
                Field::F32(vec![-v]),
                Field::F32(vec![0.5]),
                Field::F32(vec![v / 100.0]),
            ]);
            writer.push(&record).unwrap();
        }
        writer.finish().unwrap();
        let (s, info) = read_pcd(&bytes).unwrap();
        assert_eq!(info.encoding, "binary_compressed");
        assert_eq!(s.len(), 100);
        assert_eq!(s.positions_m[42], [42.0, -42.0, 0.5]);
        assert_eq!(s.intensity.as_ref().unwrap()[42], 0.42);
        // A compressed size past the end, and sizes that disagree with the
        // header, are refused before anything is unpacked.
        let at = bytes
            .windows(12)
            .position(|w| w == b"DATA binary_")
            .unwrap();
        let data = at + bytes[at..].iter().position(|&b| b == b'\n').unwrap() + 1;
        let mut bad = bytes.clone();
        bad[data..data + 4].copy_from_slice(&u32::MAX.to_le_bytes());
        assert!(read_pcd(&bad).unwrap_err().0.contains("truncated"));
        let mut bad = bytes.clone();
        bad[data + 4..data + 8].copy_from_slice(&(1u32 << 30).to_le_bytes());
        assert!(read_pcd(&bad).unwrap_err().0.contains("unpacks to"));
    }

    #[test]
    fn bad_input_gives_one_line() {
        let f = |fields: &str, size: &str, ty: &str, n: usize, data: &str, body: &[u8]| {
            let mut b = header(fields, size, ty, n, data).into_bytes();
            b.extend_from_slice(body);
            read_pcd(&b).unwrap_err().0
        };
        let xyz = ("x y z", "4 4 4", "F F F");
        // Truncated binary, an absurd count, an absurd ASCII count.
        assert!(f(xyz.0, xyz.1, xyz.2, 2, "binary", &[0; 12]).contains("truncated"));
        assert!(f(xyz.0, xyz.1, xyz.2, 1 << 40, "binary", &[]).contains("more than"));
        assert!(f(xyz.0, xyz.1, xyz.2, 1 << 20, "ascii", b"1 2 3\n").contains("truncated"));
        assert!(f(xyz.0, xyz.1, xyz.2, 3, "ascii", b"1 2 3\n").contains("truncated"));
        // Integer coordinates, a missing axis, an infinite coordinate.
        assert!(f(xyz.0, xyz.1, "F F U", 1, "ascii", b"1 2 3\n").contains("expected a float"));
        assert!(f("x y", "4 4", "F F", 1, "ascii", b"1 2\n").contains("no z field"));
        assert!(f(xyz.0, xyz.1, xyz.2, 1, "ascii", b"1 inf 3\n").contains("not finite"));
        // A header that is no PCD.
        assert!(
            read_pcd(b"ply\nformat ascii 1.0\n")
                .unwrap_err()
                .0
                .starts_with("PCD header")
        );
        for e in [
            f(xyz.0, xyz.1, xyz.2, 2, "binary", &[0; 12]),
            read_pcd(b"\xff\xfe").unwrap_err().0,
        ] {
            assert!(!e.contains('\n'), "{e}");
        }
    }
}
