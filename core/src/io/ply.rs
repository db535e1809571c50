//! PLY read (ASCII, binary little- and big-endian) and write (binary
//! little-endian).
//!
//! The header is parsed by ply-rs (its maintained fork ply-rs-bw). Payloads
//! whose elements up to `vertex` hold only scalar properties, the layout of
//! every LiDAR tool we know of, are decoded by a column loop over the raw
//! bytes: ply-rs's per-property callbacks top out near 15 M points/s, the
//! column loop runs at memory speed. Writing lives in [`super::ply_write`]. Everything else (ASCII, list properties
//! before or in `vertex`) goes through ply-rs's own payload parser.

use std::io::Cursor;

use ply_rs_bw::parser::Parser;
use ply_rs_bw::ply::{
    ElementDef, Encoding, Header, Property, PropertyAccess, PropertyType, ScalarType,
};

use super::property::Known;
use super::{FormatError, one_line};
use crate::scene::{Label, Scene};

/// Most points one scene may hold; indices elsewhere are `u32`.
pub const MAX_POINTS: usize = 1 << 31;

pub use super::ply_write::{Column, ColumnData, write_ply, write_ply_ascii, write_ply_file};

/// What a PLY file held, for `travlab info`.
#[derive(Clone, Debug, PartialEq)]
pub struct PlyInfo {
    /// `ascii`, `binary_little_endian` or `binary_big_endian`.
    pub encoding: &'static str,
    /// Every vertex property with its PLY type, known or not.
    pub properties: Vec<(String, String)>,
    /// Whether the file had a `label` property.
    pub has_labels: bool,
    /// Whether the column fast path decoded the payload.
    pub fast_path: bool,
}

impl Known {
    fn accepts(self, ty: &ScalarType) -> bool {
        let float = matches!(ty, ScalarType::Float | ScalarType::Double);
        match self {
            Known::X | Known::Y | Known::Z | Known::Traversability => float,
            Known::Label | Known::Class => !float,
            Known::Intensity => true,
        }
    }

    fn expected(self) -> &'static str {
        match self {
            Known::X | Known::Y | Known::Z | Known::Traversability => "float or double",
            Known::Label | Known::Class => "an integer type",
            Known::Intensity => "a scalar",
        }
    }
}

fn scalar_name(ty: &ScalarType) -> &'static str {
    match ty {
        ScalarType::Char => "char",
        ScalarType::UChar => "uchar",
        ScalarType::Short => "short",
        ScalarType::UShort => "ushort",
        ScalarType::Int => "int",
        ScalarType::UInt => "uint",
        ScalarType::Float => "float",
        ScalarType::Double => "double",
    }
}

fn scalar_size(ty: &ScalarType) -> usize {
    match ty {
        ScalarType::Char | ScalarType::UChar => 1,
        ScalarType::Short | ScalarType::UShort => 2,
        ScalarType::Int | ScalarType::UInt | ScalarType::Float => 4,
        ScalarType::Double => 8,
    }
}

fn type_name(ty: &PropertyType) -> String {
    match ty {
        PropertyType::Scalar(s) => scalar_name(s).to_string(),
        PropertyType::List(i, s) => format!("list {} {}", scalar_name(i), scalar_name(s)),
    }
}

/// Bytes of one row of `element`, `None` if it has a list property.
fn fixed_row_size(element: &ElementDef) -> Option<usize> {
    element
        .properties
        .values()
        .map(|p| match &p.data_type {
            PropertyType::Scalar(s) => Some(scalar_size(s)),
            PropertyType::List(..) => None,
        })
        .sum()
}

/// The known vertex properties found in the header, by slot of `KNOWN`.
struct Layout {
    /// Scalar type of each known property that is present.
    types: [Option<ScalarType>; 7],
    info: PlyInfo,
}

fn vertex_layout(header: &Header) -> Result<Layout, FormatError> {
    let vertex = header
        .elements
        .get("vertex")
        .ok_or_else(|| FormatError::new("no 'vertex' element in the PLY header"))?;
    let mut types: [Option<ScalarType>; 7] = Default::default();
    let mut properties = Vec::new();
    for (name, def) in &vertex.properties {
        properties.push((name.clone(), type_name(&def.data_type)));
        let Some(known) = Known::from_name(name) else {
            continue;
        };
        let slot = known as usize;
        if types[slot].is_some() {
            return Err(FormatError::new(format!(
                "vertex property '{}' appears twice (as '{name}')",
                known.name()
            )));
        }
        match &def.data_type {
            PropertyType::Scalar(s) if known.accepts(s) => types[slot] = Some(s.clone()),
            other => {
                return Err(FormatError::new(format!(
                    "wrong property type: vertex property '{name}' is {}, expected {}",
                    type_name(other),
                    known.expected()
                )));
            }
        }
    }
    for axis in [Known::X, Known::Y, Known::Z] {
        if types[axis as usize].is_none() {
            return Err(FormatError::new(format!(
                "vertex has no '{}' property",
                axis.name()
            )));
        }
    }
    let encoding = match header.encoding {
        Encoding::Ascii => "ascii",
        Encoding::BinaryLittleEndian => "binary_little_endian",
        Encoding::BinaryBigEndian => "binary_big_endian",
    };
    let has_labels = types[Known::Label as usize].is_some();
    Ok(Layout {
        types,
        info: PlyInfo {
            encoding,
            properties,
            has_labels,
            fast_path: false,
        },
    })
}

/// A source of vertex values by known property: the raw byte columns or
/// ply-rs's parsed rows.
trait Columns {
    fn for_each<F: FnMut(usize, f64) -> Result<(), FormatError>>(
        &self,
        known: Known,
        f: F,
    ) -> Result<(), FormatError>;
}

/// Vertex rows packed at a fixed stride in a binary payload.
struct ByteColumns<'a> {
    data: &'a [u8],
    rows: usize,
    stride: usize,
    /// Byte offset and type of each known property within a row.
    fields: [Option<(usize, ScalarType)>; 7],
    big_endian: bool,
}

macro_rules! decode_loop {
    ($self:ident, $off:ident, $f:ident, $t:ty, $size:expr) => {{
        let from = if $self.big_endian {
            <$t>::from_be_bytes
        } else {
            <$t>::from_le_bytes
        };
        for (i, row) in $self
            .data
            .chunks_exact($self.stride)
            .take($self.rows)
            .enumerate()
        {
            let bytes: [u8; $size] = row[$off..$off + $size].try_into().expect("size checked");
            $f(i, from(bytes) as f64)?;
        }
    }};
}

impl Columns for ByteColumns<'_> {
    fn for_each<F: FnMut(usize, f64) -> Result<(), FormatError>>(
        &self,
        known: Known,
        mut f: F,
    ) -> Result<(), FormatError> {
        let Some((off, ty)) = &self.fields[known as usize] else {
            return Ok(());
        };
        let off = *off;
        match ty {
            ScalarType::Char => decode_loop!(self, off, f, i8, 1),
            ScalarType::UChar => decode_loop!(self, off, f, u8, 1),
            ScalarType::Short => decode_loop!(self, off, f, i16, 2),
            ScalarType::UShort => decode_loop!(self, off, f, u16, 2),
            ScalarType::Int => decode_loop!(self, off, f, i32, 4),
            ScalarType::UInt => decode_loop!(self, off, f, u32, 4),
            ScalarType::Float => decode_loop!(self, off, f, f32, 4),
            ScalarType::Double => decode_loop!(self, off, f, f64, 8),
        }
        Ok(())
    }
}

/// One vertex as parsed by ply-rs: the known properties, NaN where absent.
struct VertexRow([f64; 7]);

impl PropertyAccess for VertexRow {
    fn new() -> Self {
        VertexRow([f64::NAN; 7])
    }

    fn set_property(&mut self, name: &str, property: Property) {
        let Some(known) = Known::from_name(name) else {
            return;
        };
        let value = match property {
            Property::Char(v) => v as f64,
            Property::UChar(v) => v as f64,
            Property::Short(v) => v as f64,
            Property::UShort(v) => v as f64,
            Property::Int(v) => v as f64,
            Property::UInt(v) => v as f64,
            Property::Float(v) => v as f64,
            Property::Double(v) => v,
            _ => return,
        };
        self.0[known as usize] = value;
    }
}

struct RowColumns {
    rows: Vec<VertexRow>,
}

impl Columns for RowColumns {
    fn for_each<F: FnMut(usize, f64) -> Result<(), FormatError>>(
        &self,
        known: Known,
        mut f: F,
    ) -> Result<(), FormatError> {
        for (i, row) in self.rows.iter().enumerate() {
            f(i, row.0[known as usize])?;
        }
        Ok(())
    }
}

/// Refuses a header that declares a property name twice in one element:
/// ply-rs keeps one of them, so the rows would be read with the wrong width.
fn check_unique_properties(header: &[u8]) -> Result<(), FormatError> {
    let text = String::from_utf8_lossy(header);
    let mut element = String::new();
    let mut seen: Vec<String> = Vec::new();
    for line in text.lines() {
        let words: Vec<&str> = line.split_whitespace().collect();
        match words.as_slice() {
            ["element", name, ..] => {
                element = name.to_string();
                seen.clear();
            }
            ["property", .., name] => {
                if seen.iter().any(|s| s == name) {
                    return Err(FormatError::new(format!(
                        "bad PLY header: element '{element}' declares property '{name}' twice"
                    )));
                }
                seen.push(name.to_string());
            }
            _ => {}
        }
    }
    Ok(())
}

/// Reads a PLY file held in memory.
pub fn read_ply(bytes: &[u8]) -> Result<(Scene, PlyInfo), FormatError> {
    read_ply_with(bytes, true)
}

/// Reads a PLY file through ply-rs's payload parser alone (for benchmarks
/// and as the reference in tests of the fast path).
pub fn read_ply_generic(bytes: &[u8]) -> Result<(Scene, PlyInfo), FormatError> {
    read_ply_with(bytes, false)
}

fn read_ply_with(bytes: &[u8], allow_fast: bool) -> Result<(Scene, PlyInfo), FormatError> {
    let mut cursor = Cursor::new(bytes);
    let parser = Parser::<VertexRow>::new();
    let header = parser
        .read_header(&mut cursor)
        .map_err(|e| FormatError::new(format!("bad PLY header: {}", one_line(&e.to_string()))))?;
    let payload_start = cursor.position() as usize;
    check_unique_properties(&bytes[..payload_start])?;
    let mut layout = vertex_layout(&header)?;
    let payload = &bytes[payload_start..];
    let vertex = &header.elements["vertex"];
    let rows = vertex.count;
    if rows == 0 {
        return Err(FormatError::new(
            "empty scene: the PLY header declares 0 vertices",
        ));
    }
    if rows > MAX_POINTS {
        return Err(FormatError::new(format!(
            "header declares {rows} vertices, more than the {MAX_POINTS} a scene may hold"
        )));
    }
    let binary = header.encoding != Encoding::Ascii;
    // Refuse counts the file cannot hold before anything is allocated: the
    // vertices', and every other element's (ply-rs reserves their rows too).
    let min_row_bytes = |element: &ElementDef| {
        let bytes = if binary {
            element
                .properties
                .values()
                .map(|p| match &p.data_type {
                    PropertyType::Scalar(s) => scalar_size(s),
                    PropertyType::List(i, _) => scalar_size(i),
                })
                .sum::<usize>()
        } else {
            2 * element.properties.len()
        };
        // Rows of no properties count a byte, so their count is bounded too.
        bytes.max(1)
    };
    let needed = rows.saturating_mul(min_row_bytes(vertex));
    if needed > payload.len() {
        return Err(FormatError::new(format!(
            "truncated: the header declares {rows} vertices, which need at least {needed} bytes, but only {} follow the header",
            payload.len()
        )));
    }
    for (name, element) in &header.elements {
        let needed = element.count.saturating_mul(min_row_bytes(element));
        if needed > payload.len() {
            return Err(FormatError::new(format!(
                "truncated: the header declares {} rows of '{name}', which need at least {needed} bytes, but only {} follow the header",
                element.count,
                payload.len()
            )));
        }
    }

    // Byte offset of the vertex rows, if every element before them has fixed-size rows.
    let mut vertex_offset = Some(0usize);
    for (name, element) in &header.elements {
        if name == "vertex" {
            break;
        }
        vertex_offset = match (vertex_offset, fixed_row_size(element)) {
            (Some(off), Some(size)) => off.checked_add(size.saturating_mul(element.count)),
            _ => None,
        };
    }
    let fast = allow_fast && binary;
    if let (true, Some(offset), Some(stride)) = (fast, vertex_offset, fixed_row_size(vertex)) {
        let end = offset.checked_add(rows * stride);
        if end.is_none_or(|end| end > payload.len()) {
            return Err(FormatError::new(format!(
                "truncated: {rows} vertices of {stride} bytes do not fit in the {} bytes after the header",
                payload.len()
            )));
        }
        let mut fields: [Option<(usize, ScalarType)>; 7] = Default::default();
        let mut at = 0;
        for (name, def) in &vertex.properties {
            let PropertyType::Scalar(s) = &def.data_type else {
                unreachable!("fixed_row_size refused lists")
            };
            if let Some(k) = Known::from_name(name) {
                fields[k as usize] = Some((at, s.clone()));
            }
            at += scalar_size(s);
        }
        let columns = ByteColumns {
            data: &payload[offset..],
            rows,
            stride,
            fields,
            big_endian: header.encoding == Encoding::BinaryBigEndian,
        };
        layout.info.fast_path = true;
        let scene = decode_rows(&columns, &layout)?;
        return Ok((scene, layout.info));
    }

    if let (true, false, Some(skip), Some(_)) = (
        allow_fast,
        binary,
        ascii_lines_before(&header),
        fixed_row_size(vertex),
    ) {
        let columns = RowColumns {
            rows: ascii_rows(payload, skip, vertex)?,
        };
        layout.info.fast_path = true;
        let scene = build_scene(&columns, rows, &layout)?;
        return Ok((scene, layout.info));
    }

    let mut reader = Cursor::new(payload);
    let mut vertex_rows = None;
    for (name, element) in &header.elements {
        let parsed = parser
            .read_payload_for_element(&mut reader, element, &header)
            .map_err(|e| {
                FormatError::new(format!("element '{name}': {}", one_line(&e.to_string())))
            })?;
        if name == "vertex" {
            vertex_rows = Some(parsed);
            break;
        }
    }
    let rows_parsed = vertex_rows.expect("vertex element exists");
    let columns = RowColumns { rows: rows_parsed };
    let scene = build_scene(&columns, rows, &layout)?;
    Ok((scene, layout.info))
}

/// A scalar type as a `Copy` value for the row loop.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Ty {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    F32,
    F64,
}

impl From<&ScalarType> for Ty {
    fn from(t: &ScalarType) -> Ty {
        match t {
            ScalarType::Char => Ty::I8,
            ScalarType::UChar => Ty::U8,
            ScalarType::Short => Ty::I16,
            ScalarType::UShort => Ty::U16,
            ScalarType::Int => Ty::I32,
            ScalarType::UInt => Ty::U32,
            ScalarType::Float => Ty::F32,
            ScalarType::Double => Ty::F64,
        }
    }
}

#[inline(always)]
fn get<const BIG: bool>(row: &[u8], (off, ty): (usize, Ty)) -> f64 {
    macro_rules! rd {
        ($t:ty, $n:expr) => {{
            let b: [u8; $n] = row[off..off + $n].try_into().expect("row size checked");
            if BIG {
                <$t>::from_be_bytes(b) as f64
            } else {
                <$t>::from_le_bytes(b) as f64
            }
        }};
    }
    match ty {
        Ty::I8 => rd!(i8, 1),
        Ty::U8 => rd!(u8, 1),
        Ty::I16 => rd!(i16, 2),
        Ty::U16 => rd!(u16, 2),
        Ty::I32 => rd!(i32, 4),
        Ty::U32 => rd!(u32, 4),
        Ty::F32 => rd!(f32, 4),
        Ty::F64 => rd!(f64, 8),
    }
}

/// Where the known properties sit in a binary row.
struct RowFields {
    axes: [(usize, Ty); 3],
    origin: [f64; 3],
    intensity: Option<(usize, Ty)>,
    label: Option<(usize, Ty)>,
    traversability: Option<(usize, Ty)>,
    class: Option<(usize, Ty)>,
}

/// One chunk's slices of the output columns.
struct RowOut<'a> {
    pos: &'a mut [[f32; 3]],
    lab: &'a mut [Label],
    int: Option<&'a mut [f32]>,
    trav: Option<&'a mut [f32]>,
    class: Option<&'a mut [u16]>,
}

#[inline(always)]
fn coord<const BIG: bool, const F32: bool>(row: &[u8], off: usize) -> f64 {
    if F32 {
        let b: [u8; 4] = row[off..off + 4].try_into().expect("row size checked");
        (if BIG {
            f32::from_be_bytes(b)
        } else {
            f32::from_le_bytes(b)
        }) as f64
    } else {
        let b: [u8; 8] = row[off..off + 8].try_into().expect("row size checked");
        if BIG {
            f64::from_be_bytes(b)
        } else {
            f64::from_le_bytes(b)
        }
    }
}

/// Decodes the rows of one chunk; false if any value is invalid.
fn fill_rows<const BIG: bool, const F32: bool>(
    bytes: &[u8],
    stride: usize,
    f: &RowFields,
    mut out: RowOut,
) -> bool {
    let mut ok = true;
    let [(ox, _), (oy, _), (oz, _)] = f.axes;
    for (i, row) in bytes.chunks_exact(stride).enumerate() {
        let x = (coord::<BIG, F32>(row, ox) - f.origin[0]) as f32;
        let y = (coord::<BIG, F32>(row, oy) - f.origin[1]) as f32;
        let z = (coord::<BIG, F32>(row, oz) - f.origin[2]) as f32;
        ok &= x.is_finite() & y.is_finite() & z.is_finite();
        out.pos[i] = [x, y, z];
        if let (Some(field), Some(o)) = (f.intensity, out.int.as_deref_mut()) {
            let v = get::<BIG>(row, field) as f32;
            ok &= v.is_finite();
            o[i] = v;
        }
        if let Some(field) = f.label {
            let v = get::<BIG>(row, field);
            ok &= (0.0..=2.0).contains(&v);
            out.lab[i] = match v as u8 {
                1 => Label::Positive,
                2 => Label::Negative,
                _ => Label::Unlabeled,
            };
        }
        if let (Some(field), Some(o)) = (f.traversability, out.trav.as_deref_mut()) {
            let v = get::<BIG>(row, field) as f32;
            ok &= v.is_nan() | (0.0..=1.0).contains(&v);
            o[i] = v;
        }
        if let (Some(field), Some(o)) = (f.class, out.class.as_deref_mut()) {
            let v = get::<BIG>(row, field);
            ok &= (0.0..=65535.0).contains(&v);
            o[i] = v as u16;
        }
    }
    ok
}

/// Decodes binary rows in one pass over the bytes, in parallel chunks.
/// Validity is tracked as one flag; when it trips, the column builder runs
/// to name the first fault.
fn decode_rows(c: &ByteColumns, layout: &Layout) -> Result<Scene, FormatError> {
    use rayon::prelude::*;
    const CHUNK: usize = 1 << 16;
    let n = c.rows;
    let field = |k: Known| {
        c.fields[k as usize]
            .as_ref()
            .map(|(o, t)| (*o, Ty::from(t)))
    };
    let axes = [Known::X, Known::Y, Known::Z].map(|k| field(k).expect("xyz checked"));
    let f32_xyz = axes.iter().all(|a| a.1 == Ty::F32);
    if !f32_xyz && !axes.iter().all(|a| a.1 == Ty::F64) {
        // Float and double axes in one row (found by fuzzing): the
        // monomorphised loops read all three alike, so decode value by value.
        return build_scene(c, n, layout);
    }
    let big = c.big_endian;
    let first = &c.data[..c.stride];
    let origin = axes.map(|f| match (f.1, big) {
        (Ty::F64, false) => get::<false>(first, f).round(),
        (Ty::F64, true) => get::<true>(first, f).round(),
        _ => 0.0,
    });
    let fields = RowFields {
        axes,
        origin,
        intensity: field(Known::Intensity),
        label: field(Known::Label),
        traversability: field(Known::Traversability),
        class: field(Known::Class),
    };
    // Zeroed allocations come straight from the OS; the pages are touched
    // (and faulted in) by the threads that fill them.
    let mut positions = vec![[0.0f32; 3]; n];
    let mut intensity = fields.intensity.map(|_| vec![0.0f32; n]);
    let mut labels = vec![Label::Unlabeled; n];
    let mut traversability = fields.traversability.map(|_| vec![0.0f32; n]);
    let mut class_ids = fields.class.map(|_| vec![0u16; n]);
    fn split<T>(v: &mut Option<Vec<T>>, n: usize) -> Vec<Option<&mut [T]>> {
        match v {
            Some(v) => v.chunks_mut(CHUNK).map(Some).collect(),
            None => (0..n.div_ceil(CHUNK)).map(|_| None).collect(),
        }
    }
    let jobs: Vec<_> = c.data[..n * c.stride]
        .chunks(CHUNK * c.stride)
        .zip(positions.chunks_mut(CHUNK))
        .zip(labels.chunks_mut(CHUNK))
        .zip(split(&mut intensity, n))
        .zip(split(&mut traversability, n))
        .zip(split(&mut class_ids, n))
        .map(|(((((bytes, pos), lab), int), trav), class)| {
            (
                bytes,
                RowOut {
                    pos,
                    lab,
                    int,
                    trav,
                    class,
                },
            )
        })
        .collect();
    // Monomorphised by byte order and coordinate type: the hot layouts run
    // without a dispatch per coordinate.
    let ok = jobs
        .into_par_iter()
        .all(|(bytes, out)| match (big, f32_xyz) {
            (false, true) => fill_rows::<false, true>(bytes, c.stride, &fields, out),
            (false, false) => fill_rows::<false, false>(bytes, c.stride, &fields, out),
            (true, true) => fill_rows::<true, true>(bytes, c.stride, &fields, out),
            (true, false) => fill_rows::<true, false>(bytes, c.stride, &fields, out),
        });
    if !ok {
        return build_scene(c, n, layout);
    }
    Ok(Scene {
        origin_m: origin,
        positions_m: positions,
        intensity,
        labels,
        traversability,
        class_ids,
    })
}

/// Lines of ASCII payload before the vertex rows (one per element row).
fn ascii_lines_before(header: &Header) -> Option<usize> {
    let mut lines = 0usize;
    for (name, element) in &header.elements {
        if name == "vertex" {
            return Some(lines);
        }
        lines = lines.checked_add(element.count)?;
    }
    None
}

/// Parses ASCII vertex rows of scalar properties. Rust's float parser takes
/// `nan` and `inf`, which ply-rs's grammar refuses; NaN marks unknown
/// traversability.
fn ascii_rows(
    payload: &[u8],
    skip: usize,
    vertex: &ElementDef,
) -> Result<Vec<VertexRow>, FormatError> {
    let text = std::str::from_utf8(payload)
        .map_err(|e| FormatError::new(format!("ASCII payload is not text: {e}")))?;
    let slots: Vec<Option<Known>> = vertex
        .properties
        .keys()
        .map(|n| Known::from_name(n))
        .collect();
    let mut lines = text.lines().filter(|l| !l.trim().is_empty()).skip(skip);
    let mut rows = Vec::with_capacity(vertex.count.min(payload.len() / 2));
    for i in 0..vertex.count {
        let line = lines.next().ok_or_else(|| {
            FormatError::new(format!(
                "truncated: {} vertices declared, {i} found",
                vertex.count
            ))
        })?;
        let mut row = VertexRow::new();
        let mut values = line.split_ascii_whitespace();
        for (slot, name) in slots.iter().zip(vertex.properties.keys()) {
            let token = values
                .next()
                .ok_or_else(|| FormatError::new(format!("vertex {i}: no value for '{name}'")))?;
            let v: f64 = token.parse().map_err(|_| {
                FormatError::new(format!(
                    "vertex {i}: '{token}' for '{name}' is not a number"
                ))
            })?;
            if let Some(k) = slot {
                row.0[*k as usize] = v;
            }
        }
        rows.push(row);
    }
    Ok(rows)
}

fn build_scene<C: Columns>(
    columns: &C,
    rows: usize,
    layout: &Layout,
) -> Result<Scene, FormatError> {
    let present = |k: Known| layout.types[k as usize].is_some();
    let mut scene = Scene::from_positions(vec![[0.0; 3]; rows]);
    for (axis, known) in [Known::X, Known::Y, Known::Z].into_iter().enumerate() {
        // Double coordinates are often georeferenced: keep them relative to
        // the first point, rounded, so f32 keeps their precision.
        let double = layout.types[known as usize] == Some(ScalarType::Double);
        let mut origin = 0.0f64;
        let positions = &mut scene.positions_m;
        columns.for_each(known, |i, v| {
            if !v.is_finite() {
                return Err(FormatError::new(format!(
                    "vertex {i}: coordinate {} is {v}",
                    known.name()
                )));
            }
            if i == 0 && double {
                origin = v.round();
            }
            let local = (v - origin) as f32;
            if !local.is_finite() {
                return Err(FormatError::new(format!(
                    "vertex {i}: coordinate {} {v:e} is too far from the scene origin {origin:e} for f32",
                    known.name()
                )));
            }
            positions[i][axis] = local;
            Ok(())
        })?;
        scene.origin_m[axis] = origin;
    }
    if present(Known::Intensity) {
        let mut out = vec![0.0f32; rows];
        columns.for_each(Known::Intensity, |i, v| {
            if !v.is_finite() {
                return Err(FormatError::new(format!("vertex {i}: intensity is {v}")));
            }
            out[i] = v as f32;
            Ok(())
        })?;
        scene.intensity = Some(out);
    }
    if present(Known::Label) {
        let labels = &mut scene.labels;
        columns.for_each(Known::Label, |i, v| {
            let label = (0.0..=255.0)
                .contains(&v)
                .then(|| Label::from_u8(v as u8))
                .flatten();
            labels[i] = label.ok_or_else(|| {
                FormatError::new(format!(
                    "vertex {i}: unknown label value {v} (0 unlabeled, 1 positive, 2 negative)"
                ))
            })?;
            Ok(())
        })?;
    }
    if present(Known::Traversability) {
        let mut out = vec![0.0f32; rows];
        columns.for_each(Known::Traversability, |i, v| {
            if v.is_infinite() || !(v.is_nan() || (0.0..=1.0).contains(&v)) {
                return Err(FormatError::new(format!(
                    "vertex {i}: traversability {v} is outside [0, 1] (NaN marks unknown)"
                )));
            }
            out[i] = v as f32;
            Ok(())
        })?;
        scene.traversability = Some(out);
    }
    if present(Known::Class) {
        let mut out = vec![0u16; rows];
        columns.for_each(Known::Class, |i, v| {
            if !(0.0..=65535.0).contains(&v) {
                return Err(FormatError::new(format!(
                    "vertex {i}: class id {v} is outside 0..=65535"
                )));
            }
            out[i] = v as u16;
            Ok(())
        })?;
        scene.class_ids = Some(out);
    }
    Ok(scene)
}
