//! PLY writing: binary little-endian (the default) and ASCII.

use std::io::Write;

use super::FormatError;
use crate::scene::{Label, Scene};

/// Per-point values of an extra vertex property to write.
#[derive(Clone, Copy, Debug)]
pub enum ColumnData<'a> {
    F32(&'a [f32]),
    U8(&'a [u8]),
    I32(&'a [i32]),
}

/// An extra vertex property (predictions, say) written after the scene's own.
#[derive(Clone, Copy, Debug)]
pub struct Column<'a> {
    pub name: &'a str,
    pub data: ColumnData<'a>,
}

enum Field<'a> {
    Position(usize, bool),
    F32(&'a [f32]),
    U8(&'a [u8]),
    U16(&'a [u16]),
    I32(&'a [i32]),
    Labels(&'a [Label]),
}

impl Field<'_> {
    fn ply_type(&self) -> &'static str {
        match self {
            Field::Position(_, true) => "double",
            Field::Position(_, false) | Field::F32(_) => "float",
            Field::U8(_) | Field::Labels(_) => "uchar",
            Field::U16(_) => "ushort",
            Field::I32(_) => "int",
        }
    }

    fn size(&self) -> usize {
        match self {
            Field::Position(_, true) => 8,
            Field::Position(_, false) | Field::F32(_) | Field::I32(_) => 4,
            Field::U8(_) | Field::Labels(_) => 1,
            Field::U16(_) => 2,
        }
    }
}

fn put<const N: usize>(
    payload: &mut [u8],
    stride: usize,
    off: usize,
    values: impl Iterator<Item = [u8; N]>,
) {
    for (row, v) in payload.chunks_exact_mut(stride).zip(values) {
        row[off..off + N].copy_from_slice(&v);
    }
}

/// The header and the fields of a binary PLY of `scene` plus `extra`.
fn layout<'a>(
    scene: &'a Scene,
    extra: &[Column<'a>],
) -> Result<(String, Vec<Field<'a>>, usize), FormatError> {
    scene.check_lengths()?;
    let n = scene.len();
    let double = scene.origin_m != [0.0; 3];
    let mut fields: Vec<(&str, Field)> = vec![
        ("x", Field::Position(0, double)),
        ("y", Field::Position(1, double)),
        ("z", Field::Position(2, double)),
    ];
    if let Some(v) = &scene.intensity {
        fields.push(("intensity", Field::F32(v)));
    }
    fields.push(("label", Field::Labels(&scene.labels)));
    if let Some(v) = &scene.traversability {
        fields.push(("traversability", Field::F32(v)));
    }
    if let Some(v) = &scene.class_ids {
        fields.push(("class", Field::U16(v)));
    }
    for c in extra {
        let (len, field) = match c.data {
            ColumnData::F32(v) => (v.len(), Field::F32(v)),
            ColumnData::U8(v) => (v.len(), Field::U8(v)),
            ColumnData::I32(v) => (v.len(), Field::I32(v)),
        };
        if len != n {
            return Err(FormatError::new(format!(
                "column '{}' has {len} entries for {n} points",
                c.name
            )));
        }
        fields.push((c.name, field));
    }
    let mut header =
        String::from("ply\nformat binary_little_endian 1.0\ncomment written by travlab\n");
    header.push_str(&format!("element vertex {n}\n"));
    for (name, f) in &fields {
        header.push_str(&format!("property {} {name}\n", f.ply_type()));
    }
    header.push_str("end_header\n");
    let stride = fields.iter().map(|(_, f)| f.size()).sum();
    Ok((header, fields.into_iter().map(|(_, f)| f).collect(), stride))
}

/// Rows per encoded chunk: small enough to stay in cache.
const CHUNK: usize = 1 << 15;

/// Encodes rows `start..` of the chunk into `buf`, a column at a time.
fn encode_chunk(fields: &[Field], scene: &Scene, start: usize, buf: &mut Vec<u8>, stride: usize) {
    let end = (start + CHUNK).min(scene.len());
    buf.resize((end - start) * stride, 0);
    let mut off = 0;
    for f in fields {
        encode_field(f, scene, start..end, buf, stride, off);
        off += f.size();
    }
}

/// Writes `scene` (plus `extra` properties) as binary little-endian PLY.
///
/// Coordinates are written as float, or as double (world coordinates) when
/// the scene has a non-zero origin.
pub fn write_ply<W: Write + ?Sized>(
    scene: &Scene,
    extra: &[Column],
    out: &mut W,
) -> Result<(), FormatError> {
    let (header, fields, stride) = layout(scene, extra)?;
    out.write_all(header.as_bytes()).map_err(FormatError::io)?;
    let mut buf = Vec::with_capacity(CHUNK * stride);
    for start in (0..scene.len()).step_by(CHUNK) {
        encode_chunk(&fields, scene, start, &mut buf, stride);
        out.write_all(&buf).map_err(FormatError::io)?;
    }
    Ok(())
}

/// Writes binary PLY into `file` with every core: each encodes chunks and
/// writes them at their own offset (copying into the page cache is most of
/// a write's cost). Elsewhere than unix, a buffered sequential write.
pub fn write_ply_file(
    scene: &Scene,
    extra: &[Column],
    file: &std::fs::File,
) -> Result<(), FormatError> {
    #[cfg(unix)]
    {
        use rayon::prelude::*;
        use std::os::unix::fs::FileExt;
        let (header, fields, stride) = layout(scene, extra)?;
        let total = header.len() + scene.len() * stride;
        file.set_len(total as u64).map_err(FormatError::io)?;
        file.write_all_at(header.as_bytes(), 0)
            .map_err(FormatError::io)?;
        let starts: Vec<usize> = (0..scene.len()).step_by(CHUNK).collect();
        starts.par_iter().try_for_each_init(
            || Vec::with_capacity(CHUNK * stride),
            |buf, &start| {
                encode_chunk(&fields, scene, start, buf, stride);
                file.write_all_at(buf, (header.len() + start * stride) as u64)
                    .map_err(FormatError::io)
            },
        )
    }
    #[cfg(not(unix))]
    {
        let mut w = std::io::BufWriter::with_capacity(1 << 20, file);
        write_ply(scene, extra, &mut w)?;
        w.flush().map_err(FormatError::io)
    }
}

fn encode_field(
    f: &Field,
    scene: &Scene,
    rows: std::ops::Range<usize>,
    buf: &mut [u8],
    stride: usize,
    off: usize,
) {
    let (start, end) = (rows.start, rows.end);
    match f {
        Field::Position(a, true) => {
            let o = scene.origin_m[*a];
            let p = &scene.positions_m[start..end];
            put(
                buf,
                stride,
                off,
                p.iter().map(|p| (o + p[*a] as f64).to_le_bytes()),
            )
        }
        Field::Position(a, false) => put(
            buf,
            stride,
            off,
            scene.positions_m[start..end]
                .iter()
                .map(|p| p[*a].to_le_bytes()),
        ),
        Field::F32(v) => put(
            buf,
            stride,
            off,
            v[start..end].iter().map(|x| x.to_le_bytes()),
        ),
        Field::U8(v) => put(buf, stride, off, v[start..end].iter().map(|x| [*x])),
        Field::U16(v) => put(
            buf,
            stride,
            off,
            v[start..end].iter().map(|x| x.to_le_bytes()),
        ),
        Field::I32(v) => put(
            buf,
            stride,
            off,
            v[start..end].iter().map(|x| x.to_le_bytes()),
        ),
        Field::Labels(v) => put(buf, stride, off, v[start..end].iter().map(|l| [*l as u8])),
    }
}

/// Writes `scene` as ASCII PLY (small files, tests, hand inspection).
pub fn write_ply_ascii<W: Write + ?Sized>(scene: &Scene, out: &mut W) -> Result<(), FormatError> {
    scene.check_lengths()?;
    let mut text = String::from("ply\nformat ascii 1.0\n");
    text.push_str(&format!("element vertex {}\n", scene.len()));
    text.push_str("property double x\nproperty double y\nproperty double z\n");
    if scene.intensity.is_some() {
        text.push_str("property float intensity\n");
    }
    text.push_str("property uchar label\n");
    if scene.traversability.is_some() {
        text.push_str("property float traversability\n");
    }
    if scene.class_ids.is_some() {
        text.push_str("property ushort class\n");
    }
    text.push_str("end_header\n");
    for i in 0..scene.len() {
        let p = scene.positions_m[i];
        let o = scene.origin_m;
        text.push_str(&format!(
            "{} {} {}",
            o[0] + p[0] as f64,
            o[1] + p[1] as f64,
            o[2] + p[2] as f64
        ));
        if let Some(v) = &scene.intensity {
            text.push_str(&format!(" {}", v[i]));
        }
        text.push_str(&format!(" {}", scene.labels[i] as u8));
        if let Some(v) = &scene.traversability {
            text.push_str(&format!(" {}", v[i]));
        }
        if let Some(v) = &scene.class_ids {
            text.push_str(&format!(" {}", v[i]));
        }
        text.push('\n');
    }
    out.write_all(text.as_bytes()).map_err(FormatError::io)
}
