//! The NumPy `.npy` format, version 1.0: magic, a Python-literal header padded to 64 bytes,
//! then the data in C order, little-endian.

/// A typed, C-ordered array and its shape.
pub enum Array<'a> {
    F32(&'a [f32], Vec<usize>),
    F64(&'a [f64], Vec<usize>),
    I32(&'a [i32], Vec<usize>),
    I64(&'a [i64], Vec<usize>),
    U8(&'a [u8], Vec<usize>),
    U16(&'a [u16], Vec<usize>),
    U32(&'a [u32], Vec<usize>),
}

impl Array<'_> {
    fn parts(&self) -> (&'static str, &[usize], usize) {
        match self {
            Array::F32(v, s) => ("<f4", s, v.len()),
            Array::F64(v, s) => ("<f8", s, v.len()),
            Array::I32(v, s) => ("<i4", s, v.len()),
            Array::I64(v, s) => ("<i8", s, v.len()),
            Array::U8(v, s) => ("|u1", s, v.len()),
            Array::U16(v, s) => ("<u2", s, v.len()),
            Array::U32(v, s) => ("<u4", s, v.len()),
        }
    }

    fn data(&self, out: &mut Vec<u8>) {
        macro_rules! le {
            ($v:expr) => {
                for x in $v.iter() {
                    out.extend_from_slice(&x.to_le_bytes());
                }
            };
        }
        match self {
            Array::F32(v, _) => le!(v),
            Array::F64(v, _) => le!(v),
            Array::I32(v, _) => le!(v),
            Array::I64(v, _) => le!(v),
            Array::U8(v, _) => out.extend_from_slice(v),
            Array::U16(v, _) => le!(v),
            Array::U32(v, _) => le!(v),
        }
    }
}

/// The whole `.npy` file in memory; an error when the shape does not hold the data.
pub fn npy_bytes(array: &Array<'_>) -> Result<Vec<u8>, String> {
    let (descr, shape, len) = array.parts();
    if shape.iter().product::<usize>() != len {
        return Err(format!("{len} values for shape {shape:?}"));
    }
    let dims: Vec<String> = shape.iter().map(|d| d.to_string()).collect();
    // A 1-tuple needs its comma: (5,).
    let tuple = if dims.len() == 1 { format!("({},)", dims[0]) } else { format!("({})", dims.join(", ")) };
    let mut header = format!("{{'descr': '{descr}', 'fortran_order': False, 'shape': {tuple}, }}");
    // Magic (6) + version (2) + length (2) + header + newline: a multiple of 64.
    let unpadded = 10 + header.len() + 1;
    header.push_str(&" ".repeat(unpadded.next_multiple_of(64) - unpadded));
    header.push('\n');
    let mut out = Vec::with_capacity(10 + header.len() + len * 8);
    out.extend_from_slice(b"\x93NUMPY\x01\x00");
    out.extend_from_slice(&(header.len() as u16).to_le_bytes());
    out.extend_from_slice(header.as_bytes());
    array.data(&mut out);
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn header_is_aligned_and_literal() {
        let bytes = npy_bytes(&Array::I32(&[1, -2, 3, 4, 5, 6], vec![2, 3])).unwrap();
        let len = u16::from_le_bytes([bytes[8], bytes[9]]) as usize;
        assert_eq!((10 + len) % 64, 0);
        let header = std::str::from_utf8(&bytes[10..10 + len]).unwrap();
        assert!(header.starts_with("{'descr': '<i4', 'fortran_order': False, 'shape': (2, 3), }"), "{header}");
        assert!(header.ends_with('\n'));
        assert_eq!(&bytes[10 + len + 4..10 + len + 8], &(-2i32).to_le_bytes());
        let one = npy_bytes(&Array::U8(&[1, 2], vec![2])).unwrap();
        assert!(std::str::from_utf8(&one[10..74]).unwrap().contains("'shape': (2,)"));
        assert!(npy_bytes(&Array::F32(&[0.0; 5], vec![2, 3])).is_err());
    }
}
