//! Buffer views and accessors, read with every offset checked.

use ::gltf::accessor::{Accessor, DataType, Dimensions};

/// Most elements an accessor without a buffer view (all zeros plus sparse values) may claim.
/// Such an accessor has no data backing its count, so a corrupt count would otherwise allocate
/// without bound.
const MAX_ELEMENTS_WITHOUT_VIEW: usize = 1 << 20;

/// The bytes of a buffer view, checked against its buffer.
pub(super) fn view_bytes<'b>(
    view: &::gltf::buffer::View<'_>,
    buffers: &'b [Vec<u8>],
) -> std::result::Result<&'b [u8], String> {
    let buffer = buffers
        .get(view.buffer().index())
        .ok_or_else(|| format!("buffer view {} names a missing buffer", view.index()))?;
    let start = view.offset();
    view.offset()
        .checked_add(view.length())
        .and_then(|end| buffer.get(start..end))
        .ok_or_else(|| {
            format!(
                "buffer view {} (bytes {start}..{start}+{}) runs past the end of buffer {} ({} \
                 bytes)",
                view.index(),
                view.length(),
                view.buffer().index(),
                buffer.len()
            )
        })
}

/// Reads one component at the start of `bytes` as `f64`, applying glTF's normalisation rules
/// for normalised integers. `bytes` holds at least the component's size (checked by callers).
fn component(bytes: &[u8], ty: DataType, normalized: bool) -> Option<f64> {
    fn le<const N: usize>(bytes: &[u8]) -> Option<[u8; N]> {
        bytes.get(..N)?.try_into().ok()
    }
    let value = match ty {
        DataType::I8 => {
            let v = f64::from(i8::from_le_bytes(le(bytes)?));
            if normalized { (v / 127.0).max(-1.0) } else { v }
        }
        DataType::U8 => {
            let v = f64::from(u8::from_le_bytes(le(bytes)?));
            if normalized { v / 255.0 } else { v }
        }
        DataType::I16 => {
            let v = f64::from(i16::from_le_bytes(le(bytes)?));
            if normalized {
                (v / 32767.0).max(-1.0)
            } else {
                v
            }
        }
        DataType::U16 => {
            let v = f64::from(u16::from_le_bytes(le(bytes)?));
            if normalized { v / 65535.0 } else { v }
        }
        DataType::U32 => f64::from(u32::from_le_bytes(le(bytes)?)),
        DataType::F32 => f64::from(f32::from_le_bytes(le(bytes)?)),
    };
    Some(value)
}

/// Reads an accessor's elements into a flat `Vec` (`components` values per element),
/// including sparse substitution. Every offset is checked; the error says which accessor
/// broke and how.
pub(super) fn read_accessor(
    accessor: &Accessor<'_>,
    components: usize,
    buffers: &[Vec<u8>],
) -> std::result::Result<Vec<f64>, String> {
    let index = accessor.index();
    let ty = accessor.data_type();
    let normalized = accessor.normalized();
    let component_size = ty.size();
    let element_size = component_size * components;
    let count = accessor.count();
    let read_element = |bytes: &[u8], at: usize, out: &mut Vec<f64>| -> Option<()> {
        for c in 0..components {
            let offset = at.checked_add(c * component_size)?;
            out.push(component(bytes.get(offset..)?, ty, normalized)?);
        }
        Some(())
    };

    let mut values = match accessor.view() {
        Some(view) => {
            let bytes = view_bytes(&view, buffers)?;
            let stride = view.stride().unwrap_or(element_size);
            if stride < element_size {
                return Err(format!(
                    "accessor {index} has elements of {element_size} bytes but its buffer view \
                     {} has a byte stride of only {stride}",
                    view.index()
                ));
            }
            // Check the whole range before allocating, so a corrupt count cannot allocate
            // more than the file holds.
            let end = match count {
                0 => Some(0),
                _ => (count - 1)
                    .checked_mul(stride)
                    .and_then(|v| v.checked_add(accessor.offset()))
                    .and_then(|v| v.checked_add(element_size)),
            };
            if end.is_none_or(|end| end > bytes.len()) {
                return Err(format!(
                    "accessor {index} ({count} elements of {element_size} bytes, stride \
                     {stride}, from byte {}) runs past the end of its buffer view {} ({} bytes)",
                    accessor.offset(),
                    view.index(),
                    bytes.len()
                ));
            }
            let mut values = Vec::with_capacity(count * components);
            for i in 0..count {
                read_element(bytes, accessor.offset() + i * stride, &mut values)
                    .ok_or_else(|| format!("accessor {index} could not be read"))?;
            }
            values
        }
        None => {
            if count > MAX_ELEMENTS_WITHOUT_VIEW {
                return Err(format!(
                    "accessor {index} has no buffer view yet claims {count} elements, more than \
                     the {MAX_ELEMENTS_WITHOUT_VIEW} this importer accepts for one"
                ));
            }
            vec![0.0; count * components]
        }
    };

    if let Some(sparse) = accessor.sparse() {
        let sparse_count = sparse.count();
        let indices = sparse.indices();
        let index_type = match indices.index_type() {
            ::gltf::accessor::sparse::IndexType::U8 => DataType::U8,
            ::gltf::accessor::sparse::IndexType::U16 => DataType::U16,
            ::gltf::accessor::sparse::IndexType::U32 => DataType::U32,
        };
        let index_bytes = view_bytes(&indices.view(), buffers)?;
        let value_bytes = view_bytes(&sparse.values().view(), buffers)?;
        let mut element = Vec::with_capacity(components);
        for k in 0..sparse_count {
            let broken = || format!("the sparse part of accessor {index} runs past its data");
            let at = k
                .checked_mul(index_type.size())
                .and_then(|v| v.checked_add(indices.offset()))
                .ok_or_else(broken)?;
            let target = index_bytes
                .get(at..)
                .and_then(|b| component(b, index_type, false))
                .ok_or_else(broken)? as usize;
            if target >= count {
                return Err(format!(
                    "the sparse part of accessor {index} replaces element {target}, but the \
                     accessor has only {count}"
                ));
            }
            let at = k
                .checked_mul(element_size)
                .and_then(|v| v.checked_add(sparse.values().offset()))
                .ok_or_else(broken)?;
            element.clear();
            read_element(value_bytes, at, &mut element).ok_or_else(broken)?;
            values[target * components..(target + 1) * components].copy_from_slice(&element);
        }
    }
    Ok(values)
}

/// The number of components of an accessor type, for vectors and scalars only.
pub(super) fn components_of(dimensions: Dimensions) -> Option<usize> {
    match dimensions {
        Dimensions::Scalar => Some(1),
        Dimensions::Vec2 => Some(2),
        Dimensions::Vec3 => Some(3),
        Dimensions::Vec4 => Some(4),
        _ => None,
    }
}
