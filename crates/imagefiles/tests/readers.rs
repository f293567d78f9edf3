//! The files read back by the readers they are written for: numpy (`np.load`) and
//! OpenImageIO, from the project's `.venv`.

use std::path::Path;
use std::process::Command;

use strata_imagefiles::{Array, ExrCompression, Plane, write_exr, write_npy, write_npz, write_png};

#[test]
fn numpy_and_openimageio_read_what_is_written() {
    let python = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../.venv/bin/python");
    assert!(python.exists(), "{} is missing: run scripts/bootstrap", python.display());
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let f: Vec<f32> = (0..24).map(|i| i as f32 * 0.5 - 3.0).chain([f32::INFINITY]).take(24).collect();
    write_npy(&d.join("a.npy"), &Array::F32(&f, vec![2, 4, 3])).unwrap();
    let ids: Vec<u32> = (0..8).map(|i| u32::MAX - i).collect();
    let k = [1.5f64, 0.0, 2.0, 0.0, 1.5, 1.0, 0.0, 0.0, 1.0];
    let shape = [2i64, 4];
    write_npz(
        &d.join("b.npz"),
        &[
            ("K", Array::F64(&k, vec![3, 3])),
            ("ids", Array::U32(&ids, vec![8])),
            ("shape", Array::I64(&shape, vec![2])),
        ],
    )
    .unwrap();
    let z: Vec<f32> = (0..8).map(|i| i as f32).collect();
    let a: Vec<f32> = z.iter().map(|v| -v).collect();
    write_exr(&d.join("c.exr"), 4, 2, vec![("Z", Plane::F32(z)), ("A", Plane::F32(a))], ExrCompression::Zip).unwrap();
    write_exr(&d.join("d.exr"), 4, 2, vec![("instance", Plane::U32(ids.clone()))], ExrCompression::None).unwrap();
    write_png(&d.join("e.png"), 4, 2, 3, &(0..24).map(|i| i * 10).collect::<Vec<u8>>()).unwrap();
    let script = r#"
import sys, numpy as np, OpenImageIO as oiio
d = sys.argv[1]
a = np.load(f"{d}/a.npy")
assert a.dtype == np.float32 and a.shape == (2, 4, 3), (a.dtype, a.shape)
assert a[0, 0, 0] == -3.0 and a[1, 3, 2] == 8.5, a
b = dict(np.load(f"{d}/b.npz"))
assert sorted(b) == ["K", "ids", "shape"], sorted(b)
assert b["K"].shape == (3, 3) and b["K"][1, 2] == 1.0
assert b["ids"].dtype == np.uint32 and b["ids"][7] == 2**32 - 8
assert b["shape"].dtype == np.int64 and list(b["shape"]) == [2, 4]
def read(name):
    inp = oiio.ImageInput.open(f"{d}/{name}")
    spec = inp.spec()
    px = inp.read_image(spec.format)
    inp.close()
    return list(spec.channelnames), px, spec
names, px, spec = read("c.exr")
assert sorted(names) == ["A", "Z"] and spec.format == oiio.FLOAT, names
z = px[..., names.index("Z")]
assert z.shape == (2, 4) and z[1, 3] == 7.0 and px[1, 3, names.index("A")] == -7.0, px
names, px, spec = read("d.exr")
assert names == ["instance"] and spec.format == oiio.UINT32, (names, spec.format)
assert int(px.reshape(-1)[7]) == 2**32 - 8
names, px, spec = read("e.png")
assert px.shape == (2, 4, 3) and px[1, 3, 2] == 230, px
print("ok")
"#;
    let out = Command::new(&python).arg("-c").arg(script).arg(d).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(String::from_utf8_lossy(&out.stdout).trim(), "ok");
}
